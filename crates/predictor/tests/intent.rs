//! The three-axis predictors (`IntentPredictor`): the shipped three-channel
//! models (`models/`, one forward pass for θx, θy, θz) and per-axis ones in
//! `AxisPredictors` (a baseline, or the one-channel models of
//! `models/per-axis/`, which `load_intent_predictor` still loads).
//!
//! The contract of `Predictor` per sample of three values; the learned
//! models' tolerances those of `tests/conformance.rs` (a constant within
//! 0.01 rad; a ramp of 0.002 rad/sample within 0.01 + 0.002 m rad), on every
//! axis while the other two hold still or move.

use std::path::PathBuf;

use telehand_predictor::{
    AttentionCnn, AxisPredictors, ConstantVelocity, IntentPredictor, Lstm, Predictor, PredictorError,
    load_intent_predictor, load_predictor,
};

const DT: u64 = 10_000_000;

fn dir(d: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(d)
}

/// Every way the shipped three-channel files run: the attention-CNN on each
/// kernel this CPU has, and the LSTM.
fn shipped() -> Vec<(String, Box<dyn IntentPredictor>)> {
    let mut out: Vec<(String, Box<dyn IntentPredictor>)> = Vec::new();
    for kernel in ["avx512-shipped-shape", "avx2-fma-shipped-shape", "generic"] {
        let mut m = AttentionCnn::from_file(dir("models").join("attention_cnn.safetensors")).unwrap();
        assert_eq!(m.channels(), 3);
        if m.use_kernel(kernel) {
            out.push((format!("attention-cnn/{kernel}"), Box::new(m)));
        }
    }
    let l = Lstm::from_file(dir("models").join("lstm.safetensors")).unwrap();
    assert_eq!(l.channels(), 3);
    out.push(("lstm".into(), Box::new(l)));
    out
}

#[test]
fn contract_of_the_three_axis_models() {
    for (name, mut p) in shipped() {
        let (r, max) = (p.min_samples(), p.max_lookahead());
        assert_eq!((r, max), (20, 40), "{name}");
        assert_eq!(p.predict(1), None);
        for i in 0..r {
            assert_eq!(p.predict(1), None, "{name}: a prediction before {r} samples");
            p.push(i as u64 * DT, [0.1, -0.2, 0.3]).unwrap();
        }
        let y = p.predict(max).unwrap();
        assert!(y.iter().all(|v| v.is_finite()));
        assert_eq!(p.predict(0), None);
        assert_eq!(p.predict(max + 1), None);
        // a non-finite component: refused, nothing recorded, predictions unchanged
        let before: Vec<[f64; 3]> = (1..=max).map(|m| p.predict(m).unwrap()).collect();
        for bad in [[f64::NAN, 0.0, 0.0], [0.0, f64::INFINITY, 0.0], [0.0, 0.0, f64::NEG_INFINITY]] {
            assert!(matches!(p.push(99, bad), Err(PredictorError::NonFiniteInput { .. })), "{name}");
        }
        let after: Vec<[f64; 3]> = (1..=max).map(|m| p.predict(m).unwrap()).collect();
        assert_eq!(before, after, "{name}: a refused sample changed the state");
        p.reset();
        assert_eq!(p.predict(1), None, "{name}: reset");
    }
}

/// Constants and ramps on each axis (the others still, or moving the other
/// way): tolerances of the one-channel models' conformance suite up to its
/// horizon m = 20 (0.01 rad, plus 0.002 rad per sample of lookahead on a
/// ramp); beyond it the constant part grows by 0.5 mrad per sample to 0.02
/// rad at m = 40 (every tuned attention-CNN seed of issue 18 predicts a still
/// hand 10-12.5 mrad off at m = 40, against an RMS test error of about 70 mrad
/// there).
#[test]
fn three_axis_models_follow_constants_and_ramps() {
    for (name, mut p) in shipped() {
        for axis in 0..3 {
            for (kind, slope, others) in [("constant", 0.0, 0.0), ("ramp", 0.002, 0.0), ("ramp", 0.002, -0.001)] {
                p.reset();
                let at = |i: usize| -> [f64; 3] {
                    std::array::from_fn(|a| if a == axis { 0.4 + slope * i as f64 } else { -0.7 + others * i as f64 })
                };
                let n = 30;
                for i in 0..n {
                    p.push(i as u64 * DT, at(i)).unwrap();
                }
                for m in 1..=p.max_lookahead() {
                    let y = p.predict(m).unwrap();
                    let truth = at(n - 1 + m);
                    let tol = 0.01_f64.max(0.0005 * m as f64) + if slope == 0.0 { 0.0 } else { 0.002 * m as f64 };
                    for a in 0..3 {
                        let e = (y[a] - truth[a]).abs();
                        assert!(e < tol, "{name}: {kind} on axis {axis}, m = {m}, axis {a}: error {e} > {tol}");
                    }
                }
            }
        }
    }
}

/// Adding a constant to each axis adds it to that axis's predictions.
#[test]
fn three_axis_models_are_offset_invariant_per_axis() {
    for (name, mut p) in shipped() {
        let w = |i: usize| [(i as f64 * 0.2).sin() * 0.1, (i as f64 * 0.13).cos() * 0.05, 0.01 * i as f64];
        let mut base: Vec<[f64; 3]> = Vec::new();
        for off in [[0.0, 0.0, 0.0], [1.5, -2.0, 0.25], [-3.0, 0.5, 2.0]] {
            p.reset();
            for i in 0..20 {
                let x = w(i);
                p.push(i as u64, std::array::from_fn(|a| x[a] + off[a])).unwrap();
            }
            let y: Vec<[f64; 3]> = (1..=40)
                .map(|m| {
                    let v = p.predict(m).unwrap();
                    std::array::from_fn(|a| v[a] - off[a])
                })
                .collect();
            if base.is_empty() {
                base = y;
            } else {
                for (u, v) in y.iter().zip(&base) {
                    for a in 0..3 {
                        assert!((u[a] - v[a]).abs() < 1e-5, "{name}: offset changed a prediction");
                    }
                }
            }
        }
    }
}

/// The loader picks by the file: a three-channel model as itself (one
/// pass), a one-channel model as three copies - exactly what three
/// separately loaded per-axis models predict.
#[test]
fn load_intent_predictor_runs_old_per_axis_files_per_axis() {
    for (file, name) in [("attention_cnn.safetensors", "attention-cnn"), ("lstm.safetensors", "lstm")] {
        let p = load_intent_predictor(dir("models").join(file)).unwrap();
        assert_eq!((p.name(), p.max_lookahead()), (name, 40));
        let mut three = load_intent_predictor(dir("models/per-axis").join(file)).unwrap();
        assert_eq!((three.name(), three.max_lookahead()), (name, 20));
        let mut axes: Vec<_> = (0..3).map(|_| load_predictor(dir("models/per-axis").join(file)).unwrap()).collect();
        for i in 0..60usize {
            let x = [(i as f64 * 0.05).sin(), 0.3 * (i as f64 * 0.02).cos(), 0.004 * i as f64];
            three.push(i as u64 * DT, x).unwrap();
            for (p, v) in axes.iter_mut().zip(x) {
                p.push(i as u64 * DT, v).unwrap();
            }
            for m in [1, 7, 20] {
                let want: Option<Vec<f64>> = axes.iter_mut().map(|p| p.predict(m)).collect();
                assert_eq!(three.predict(m).map(|v| v.to_vec()), want, "{file} sample {i} m {m}");
            }
        }
    }
}

/// Fed wrongly, each kind says so, naming the file and what to use.
#[test]
fn channel_mismatches_are_clear_errors() {
    for file in ["attention_cnn.safetensors", "lstm.safetensors"] {
        let three = dir("models").join(file);
        let e = load_predictor(&three).err().expect("a 3-channel file is not a one-axis Predictor");
        let text = e.to_string();
        assert!(matches!(e, PredictorError::Channels { found: 3, expected: 1, .. }), "{text}");
        assert!(text.contains(&three.display().to_string()) && text.contains("load_intent_predictor"), "{text}");
        let mut a = AttentionCnn::from_file(dir("models").join("attention_cnn.safetensors")).unwrap();
        assert!(matches!(Predictor::push(&mut a, 0, 0.1), Err(PredictorError::Channels { found: 3, .. })));
        assert_eq!(Predictor::predict(&mut a, 1), None);
        let mut one = Lstm::from_file(dir("models/per-axis").join("lstm.safetensors")).unwrap();
        let e = IntentPredictor::push(&mut one, 0, [0.0; 3]).err().unwrap();
        assert!(matches!(e, PredictorError::Channels { found: 1, expected: 3, .. }), "{e}");
        assert!(e.to_string().contains("AxisPredictors"), "{e}");
    }
}

/// A baseline per axis through the trait: each axis its own constant velocity.
#[test]
fn axis_predictors_are_intent_predictors() {
    let mut p: Box<dyn IntentPredictor> = Box::new(AxisPredictors::replicate(ConstantVelocity::new(2, 40).unwrap()));
    assert_eq!((p.name(), p.max_lookahead(), p.min_samples()), ("constant-velocity", 40, 2));
    for i in 0..3 {
        p.push(i * DT, [0.1 * i as f64, 1.0, -0.05 * i as f64]).unwrap();
    }
    let y = p.predict(40).unwrap();
    assert!((y[0] - 4.2).abs() < 1e-12 && (y[1] - 1.0).abs() < 1e-12 && (y[2] + 2.1).abs() < 1e-12, "{y:?}");
}
