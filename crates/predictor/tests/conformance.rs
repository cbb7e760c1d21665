//! The conformance suite, written once and run against every `Predictor`
//! (the learned ones: the one-channel models of `models/per-axis/`; the
//! three-axis models have theirs in `tests/intent.rs`).
//!
//! Tolerances: the analytic predictors (constant velocity, Kalman) must be
//! exact (1e-9 rad; Kalman after it has converged, 300 samples) on constant
//! and ramp signals. The learned models are approximations: on a constant
//! signal they must stay within 0.01 rad of it; on a ramp of 0.002
//! rad/sample (0.2 rad/s at 100 Hz, a typical move) their error at m must
//! be under half of hold's (0.002 m rad, what repeating the last sample
//! costs), so a model that learned nothing but to repeat its input fails
//! (`the_learned_ramp_tolerance_rejects_hold`). Hold is exempt from the
//! ramp test.

use std::path::PathBuf;

use telehand_predictor::{AttentionCnn, ConstantVelocity, Hold, Kalman, KalmanConfig, Lstm, Predictor, PredictorError};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/per-axis")
}

const DT: u64 = 10_000_000;

fn lookaheads(p: &dyn Predictor) -> std::ops::RangeInclusive<usize> {
    1..=p.max_lookahead().min(20)
}

fn feed(p: &mut dyn Predictor, n: usize, f: impl Fn(usize) -> f64) {
    for i in 0..n {
        p.push(i as u64 * DT, f(i)).unwrap();
    }
}

/// `(ramp tolerance at m, constant tolerance)`; `None`: skip the ramp check.
struct Tol {
    constant: f64,
    ramp: Option<fn(usize) -> f64>,
    warmup: usize,
}

fn suite(mut p: Box<dyn Predictor>, tol: Tol) {
    let name = p.name();
    // nothing before min_samples; m = 0 and m > max are None
    assert!(p.min_samples() >= 1);
    assert_eq!(p.predict(1), None, "{name}: prediction before any sample");
    let n = p.min_samples() - 1;
    feed(&mut *p, n, |_| 0.3);
    assert_eq!(p.predict(1), None, "{name}: prediction before min_samples");
    p.push(0, 0.3).unwrap();
    assert!(p.predict(1).is_some(), "{name}: no prediction after min_samples");
    assert_eq!(p.predict(0), None, "{name}: m = 0");
    let over = p.max_lookahead() + 1;
    assert_eq!(p.predict(over), None, "{name}: m > max");

    // constant signal predicted constant, wherever it sits
    for level in [-2.5, 0.0, 0.7] {
        p.reset();
        feed(&mut *p, tol.warmup, |_| level);
        for m in lookaheads(&*p) {
            let y = p.predict(m).unwrap();
            assert!((y - level).abs() <= tol.constant, "{name}: constant {level} at m={m} gave {y}");
        }
    }

    // a ramp
    if let Some(rt) = tol.ramp {
        for (start, slope) in [(-1.0, RAMP_SLOPE), (0.5, -RAMP_SLOPE)] {
            p.reset();
            let f = |i: usize| start + slope * i as f64;
            feed(&mut *p, tol.warmup, f);
            for m in lookaheads(&*p) {
                let y = p.predict(m).unwrap();
                let truth = f(tol.warmup - 1 + m);
                assert!((y - truth).abs() <= rt(m), "{name}: ramp m={m}: {y} vs {truth}");
            }
        }
    }

    // reset clears everything
    p.reset();
    assert_eq!(p.predict(1), None, "{name}: prediction after reset");

    // finite output for finite (noisy, jumpy) input; repeated predict is stable
    let mut s = 0x2545_f491_4f6c_dd1du64;
    for i in 0..500 {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let x = (s % 10_000) as f64 / 1000.0 - 5.0;
        p.push(i * DT, x).unwrap();
        for m in lookaheads(&*p) {
            if let Some(y) = p.predict(m) {
                assert!(y.is_finite(), "{name}: non-finite prediction");
                assert_eq!(p.predict(m).map(f64::to_bits), Some(y.to_bits()), "{name}: predict not idempotent");
            }
        }
    }

    // NaN and infinities are refused and leave the state as it was
    let before: Vec<_> = lookaheads(&*p).map(|m| p.predict(m).map(f64::to_bits)).collect();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match p.push(0, bad) {
            Err(PredictorError::NonFiniteInput { .. }) => {}
            other => panic!("{name}: non-finite input gave {other:?}"),
        }
    }
    let after: Vec<_> = lookaheads(&*p).map(|m| p.predict(m).map(f64::to_bits)).collect();
    assert_eq!(before, after, "{name}: refused sample changed the state");

    // determinism: a second instance fed the same gives the same bits
    p.reset();
    feed(&mut *p, 100, |i| (i as f64 * 0.05).sin());
    let a: Vec<_> = lookaheads(&*p).map(|m| p.predict(m).unwrap().to_bits()).collect();
    p.reset();
    feed(&mut *p, 100, |i| (i as f64 * 0.05).sin());
    let b: Vec<_> = lookaheads(&*p).map(|m| p.predict(m).unwrap().to_bits()).collect();
    assert_eq!(a, b, "{name}: not deterministic across reset");

    // clone_boxed copies the state, and from then on each copy keeps its own
    let mut c = p.clone_boxed();
    assert_eq!(c.name(), name);
    let copied: Vec<_> = lookaheads(&*c).map(|m| c.predict(m).unwrap().to_bits()).collect();
    assert_eq!(copied, a, "{name}: the clone does not start from the original's state");
    c.push(100 * DT, 2.0).unwrap();
    let kept: Vec<_> = lookaheads(&*p).map(|m| p.predict(m).unwrap().to_bits()).collect();
    assert_eq!(kept, a, "{name}: pushing into the clone changed the original");
    p.push(100 * DT, 2.0).unwrap();
    let both = |q: &mut dyn Predictor| lookaheads(&*q).map(|m| q.predict(m).unwrap().to_bits()).collect::<Vec<_>>();
    assert_eq!(both(&mut *c), both(&mut *p), "{name}: the clone and the original diverged on the same input");
    c.reset();
    assert!(p.predict(1).is_some(), "{name}: resetting the clone reset the original");
}

const EXACT: f64 = 1e-9;

/// The ramps' slope (rad per sample).
const RAMP_SLOPE: f64 = 0.002;

/// A learned model's ramp tolerance at m: half of hold's error there.
fn learned_ramp_tolerance(m: usize) -> f64 {
    0.5 * RAMP_SLOPE * m as f64
}

/// The learned models' ramp tolerance is one a model that repeats its last
/// sample cannot meet, at any lookahead.
#[test]
fn the_learned_ramp_tolerance_rejects_hold() {
    let mut hold = Hold::default();
    let f = |i: usize| -1.0 + RAMP_SLOPE * i as f64;
    feed(&mut hold, 30, f);
    for m in lookaheads(&hold) {
        let err = (hold.predict(m).unwrap() - f(29 + m)).abs();
        assert!(err > learned_ramp_tolerance(m), "m={m}: hold's error {err} is within the learned tolerance");
    }
}

#[test]
fn hold() {
    suite(Box::new(Hold::default()), Tol { constant: 0.0, ramp: None, warmup: 30 });
}

#[test]
fn constant_velocity() {
    for k in [2, 5] {
        let p = ConstantVelocity::new(k, 20).unwrap();
        suite(Box::new(p), Tol { constant: EXACT, ramp: Some(|_| EXACT), warmup: 30 });
    }
}

#[test]
fn kalman() {
    let p = Kalman::new(KalmanConfig { process_noise: 1e-6, ..KalmanConfig::default() }).unwrap();
    suite(Box::new(p), Tol { constant: EXACT, ramp: Some(|_| 1e-6), warmup: 300 });
}

#[test]
fn attention_cnn() {
    let p = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    suite(Box::new(p), Tol { constant: 0.01, ramp: Some(learned_ramp_tolerance), warmup: 30 });
}

#[test]
fn lstm() {
    let p = Lstm::from_file(models().join("lstm.safetensors")).unwrap();
    suite(Box::new(p), Tol { constant: 0.01, ramp: Some(learned_ramp_tolerance), warmup: 30 });
}

#[test]
fn load_predictor_dispatches() {
    for (f, name) in [("attention_cnn.safetensors", "attention-cnn"), ("lstm.safetensors", "lstm")] {
        let p = telehand_predictor::load_predictor(models().join(f)).unwrap();
        assert_eq!(p.name(), name);
        assert_eq!(p.max_lookahead(), 20);
    }
}

#[test]
fn offset_invariance_of_learned_models() {
    // adding a constant to the window adds it to every prediction
    let mut a = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    let mut l = Lstm::from_file(models().join("lstm.safetensors")).unwrap();
    let w: Vec<f64> = (0..20).map(|i| (i as f64 * 0.2).sin() * 0.1).collect();
    for p in [&mut a as &mut dyn Predictor, &mut l] {
        let mut base = Vec::new();
        for off in [0.0, 1.5, -3.0] {
            p.reset();
            for (i, x) in w.iter().enumerate() {
                p.push(i as u64, x + off).unwrap();
            }
            let y: Vec<f64> = (1..=20).map(|m| p.predict(m).unwrap() - off).collect();
            if base.is_empty() {
                base = y;
            } else {
                for (u, v) in y.iter().zip(&base) {
                    assert!((u - v).abs() < 1e-6, "{}: offset changed a prediction", p.name());
                }
            }
        }
    }
}

#[test]
fn axis_predictors_keep_axes_in_step() {
    use telehand_predictor::AxisPredictors;
    let mut ax = AxisPredictors::replicate(ConstantVelocity::default());
    ax.push(0, [0.0, 1.0, 2.0]).unwrap();
    ax.push(DT, [0.1, 1.0, 1.9]).unwrap();
    assert!(ax.push(2 * DT, [0.2, f64::NAN, 1.8]).is_err());
    let p = ax.predict(2).unwrap();
    assert!((p[0] - 0.3).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12 && (p[2] - 1.7).abs() < 1e-12);
    ax.reset();
    assert_eq!(ax.predict(1), None);
}
