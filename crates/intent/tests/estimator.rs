//! The estimator: rotations, integration, timing, bad input.
//!
//! The paper estimator's twists, and the glove rates that drive the tests,
//! come from an independent reference: `tests/fixtures/paper_estimator.json`,
//! written by `scripts/gen_intent_fixtures.py` with Pinocchio's fingertip
//! Jacobians and numpy's least squares from the URDFs and the binding TOML
//! (re-checked by python/tests/test_intent_fixtures.py).

use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;
use serde_json::Value;
use telehand_intent::*;
use telehand_msgs::{GloveSample, Header};

fn sample(seq: u64, stamp_ns: u64, q: [f64; 11]) -> GloveSample {
    GloveSample { header: Header { seq, stamp_ns }, encoders: q, ..Default::default() }
}

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/paper_estimator.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats<const N: usize>(v: &Value) -> [f64; N] {
    let a: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    a.try_into().unwrap()
}

/// Glove rates (min norm, from the Pinocchio reference) that give object
/// rotation rate `w` (rad/s), for the rates the fixture holds.
fn rates_for(w: Vector3<f64>) -> [f64; 11] {
    let f = fixture();
    let entry = f["target_rates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| (Vector3::from(floats::<3>(&e["omega"])) - w).norm() < 1e-15)
        .unwrap_or_else(|| panic!("no glove rates for {w:?} in the fixture: add it to TARGET_RATES"));
    floats(&entry["glove_rates"])
}

/// The paper estimator's contacts, centre and object twists equal the
/// Pinocchio reference's for random glove rates.
#[test]
fn paper_estimator_matches_the_pinocchio_reference() {
    let f = fixture();
    assert_eq!(floats::<16>(&f["hand_reference"]), ALLEGRO_REFERENCE, "the fixture's reference grasp");
    let config = EstimatorConfig { contacts: ContactModel::Paper, rotation_only: false, ..Default::default() };
    let mut est = IntentEstimator::dexmo_allegro(config.clone()).unwrap();
    let contacts = f["contacts"].as_array().unwrap();
    assert_eq!(est.contacts().len(), contacts.len());
    for (c, (mine, theirs)) in est.contacts().iter().zip(contacts).enumerate() {
        let theirs = Vector3::from(floats::<3>(theirs));
        assert!((mine - theirs).norm() < 1e-12, "contact {c} ({}): {mine:?} vs Pinocchio {theirs:?}", f["tips"][c]);
    }
    assert!((est.object_centre() - Vector3::from(floats::<3>(&f["centre"]))).norm() < 1e-12);
    let cases = f["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 20);
    for (n, case) in cases.iter().enumerate() {
        let rates: [f64; 11] = floats(&case["glove_rates"]);
        let twist: [f64; 6] = floats(&case["twist"]);
        est.reset();
        let dt = 0.01;
        let q0 = GLOVE_NEUTRAL;
        let mut q1 = q0;
        for i in 0..11 {
            q1[i] += rates[i] * dt;
        }
        est.step(&sample(0, 0, q0)).unwrap();
        let e = est.step(&sample(1, 10_000_000, q1)).unwrap();
        let (v, w) = (Vector3::new(twist[0], twist[1], twist[2]), Vector3::new(twist[3], twist[4], twist[5]));
        // The encoder difference over dt recovers the rates to rounding.
        let scale = 1e-9 * (1.0 + w.norm() + v.norm());
        assert!((e.omega - w).norm() < scale, "case {n}: ω {:?} vs Pinocchio {w:?}", e.omega);
        assert!((e.velocity - v).norm() < scale, "case {n}: v {:?} vs Pinocchio {v:?}", e.velocity);
    }
}

proptest! {
    #[test]
    fn rodrigues_and_log_agree_with_nalgebra(x in -2.0..2.0f64, y in -2.0..2.0f64, z in -2.0..2.0f64) {
        let th = Vector3::new(x, y, z);
        prop_assume!(th.norm() < 3.0);
        let r = rodrigues(&th);
        let n = Rotation3::from_scaled_axis(th);
        prop_assert!((r - n.matrix()).norm() < 1e-12);
        prop_assert!((rotation_vector(&r) - n.scaled_axis()).norm() < 1e-9);
        let q = quaternion_xyzw(&r);
        let nq = nalgebra::UnitQuaternion::from_scaled_axis(th);
        let s = if q[3] * nq.w < 0.0 { -1.0 } else { 1.0 };
        prop_assert!((q[0] - s * nq.i).abs() + (q[3] - s * nq.w).abs() < 1e-12);
    }
}

#[test]
fn rodrigues_is_exact_near_zero() {
    let th = Vector3::new(1e-10, -2e-10, 0.0);
    assert!((rodrigues(&th) - Rotation3::from_scaled_axis(th).matrix()).norm() < 1e-18);
}

fn run(est: &mut IntentEstimator, w: Vector3<f64>, seconds: f64, jitter: bool, drop_every: usize) -> Vector3<f64> {
    let rates = rates_for(w);
    let q0 = GLOVE_NEUTRAL;
    let mut t = 0.0f64;
    let mut k = 0u64;
    let mut last_t = 0.0;
    while t <= seconds + 1e-12 {
        let mut q = q0;
        for i in 0..11 {
            q[i] += rates[i] * t;
        }
        if drop_every == 0 || k % drop_every as u64 != 3 {
            est.step(&sample(k, (t * 1e9).round() as u64, q)).unwrap();
            last_t = t;
        }
        k += 1;
        // 10 ms nominal, ±3 ms deterministic jitter.
        let j = if jitter { 0.003 * ((k as f64 * 1.7).sin()) } else { 0.0 };
        t += 0.01 + j;
    }
    let _ = last_t;
    est.estimate().theta
}

#[test]
fn a_pure_rotation_of_known_rate_is_integrated() {
    for integration in [Integration::Paper, Integration::So3] {
        for w in [Vector3::new(0.4, 0.0, 0.0), Vector3::new(0.0, -0.5, 0.0), Vector3::new(0.0, 0.0, 0.3)] {
            let mut est =
                IntentEstimator::dexmo_allegro(EstimatorConfig { integration, ..Default::default() }).unwrap();
            // Rates are exactly representable: the estimated ω is w.
            let rates = rates_for(w);
            assert!(rates.iter().all(|r| r.abs() < 2.0), "{rates:?}");
            let mut q = GLOVE_NEUTRAL;
            est.step(&sample(0, 0, q)).unwrap();
            for i in 0..11 {
                q[i] += rates[i] * 0.01;
            }
            let e = est.step(&sample(1, 10_000_000, q)).unwrap();
            assert!((e.omega - w).norm() < 1e-9, "{integration:?}: ω {:?} vs {w:?}", e.omega);
        }
    }
}

#[test]
fn dt_jitter_and_dropped_samples_are_handled() {
    let w = Vector3::new(0.04, 0.15, -0.02);
    let seconds = 1.0;
    for integration in [Integration::Paper, Integration::So3] {
        let cfg = EstimatorConfig { integration, ..Default::default() };
        let mut a = IntentEstimator::dexmo_allegro(cfg.clone()).unwrap();
        let ideal = run(&mut a, w, seconds, false, 0);
        let mut b = IntentEstimator::dexmo_allegro(cfg.clone()).unwrap();
        let jittered = run(&mut b, w, seconds, true, 0);
        let mut c = IntentEstimator::dexmo_allegro(cfg).unwrap();
        let dropped = run(&mut c, w, seconds, true, 5);
        // The samples end at slightly different times: compare θ / t.
        let t_a = a.estimate().stamp_ns as f64 * 1e-9;
        let t_b = b.estimate().stamp_ns as f64 * 1e-9;
        let t_c = c.estimate().stamp_ns as f64 * 1e-9;
        assert!((ideal / t_a - w).norm() < 1e-6, "{integration:?} ideal {ideal:?}");
        assert!((jittered / t_b - w).norm() < 1e-6, "{integration:?} jitter {jittered:?}");
        assert!((dropped / t_c - w).norm() < 1e-6, "{integration:?} dropped {dropped:?}");
        assert_eq!(c.counts().gaps, 0);
    }
}

#[test]
fn long_gaps_re_anchor_and_are_counted() {
    let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let mut q = GLOVE_NEUTRAL;
    est.step(&sample(0, 0, q)).unwrap();
    q[1] += 0.3; // a big jump after a 2 s silence
    let e = est.step(&sample(1, 2_000_000_000, q)).unwrap();
    assert_eq!(e.theta, Vector3::zeros());
    assert_eq!(est.counts().gaps, 1);
    q[1] += 0.01;
    let e = est.step(&sample(2, 2_010_000_000, q)).unwrap();
    assert!(e.theta.norm() > 0.0);
}

#[test]
fn rezero_and_reset() {
    let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let mut q = GLOVE_NEUTRAL;
    for k in 0..20u64 {
        q[1] += 0.01;
        est.step(&sample(k, k * 10_000_000, q)).unwrap();
    }
    assert!(est.estimate().theta.norm() > 0.0);
    est.rezero();
    assert_eq!(est.estimate().theta, Vector3::zeros());
    assert_eq!(est.counts().accepted, 20);
    // After re-zero even an older time stamp anchors afresh.
    est.step(&sample(0, 0, q)).unwrap();
    est.reset();
    assert_eq!(est.counts(), RejectCounts::default());
}

#[test]
fn nan_and_inf_are_rejected_and_counted() {
    let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let mut q = GLOVE_NEUTRAL;
    q[4] = f64::NAN;
    let e = est.step(&sample(0, 0, q)).unwrap_err();
    assert!(matches!(e, IntentError::NonFinite { encoder: 4, .. }), "{e}");
    q[4] = f64::INFINITY;
    assert!(est.step(&sample(1, 1, q)).is_err());
    assert_eq!(est.counts().non_finite, 2);
    assert_eq!(est.counts().accepted, 0);
    assert!(e.to_string().contains("encoder 4"));
}

#[test]
fn out_of_range_encoders_are_rejected_and_counted() {
    let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let mut q = GLOVE_NEUTRAL;
    q[1] = 1.57 + 0.049; // inside the 0.05 margin
    est.step(&sample(0, 0, q)).unwrap();
    q[1] = 1.57 + 0.06;
    let e = est.step(&sample(1, 10, q)).unwrap_err();
    assert!(matches!(e, IntentError::OutOfRange { encoder: 1, .. }), "{e}");
    q[1] = 0.7;
    q[8] = -3.0;
    assert!(est.step(&sample(2, 20, q)).is_err());
    assert_eq!(est.counts().out_of_range, 2);
    assert_eq!(est.counts().accepted, 1);
}

#[test]
fn time_going_backwards_or_standing_still_is_rejected_and_counted() {
    let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let q = GLOVE_NEUTRAL;
    est.step(&sample(0, 1_000, q)).unwrap();
    let e = est.step(&sample(1, 999, q)).unwrap_err();
    assert!(matches!(e, IntentError::TimeNotIncreasing { stamp_ns: 999, last_ns: 1_000, .. }), "{e}");
    assert!(est.step(&sample(2, 1_000, q)).is_err());
    assert_eq!(est.counts().time_not_increasing, 2);
    // A rejected sample changes nothing.
    let before = *est.estimate();
    est.step(&sample(3, 2_000, q)).unwrap();
    assert_eq!(est.estimate().theta, before.theta);
    assert_eq!(est.counts().rejected(), 2);
}

#[test]
fn rotation_only_keeps_d_zero_and_full_mode_integrates_v() {
    let mut a = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let mut b = IntentEstimator::dexmo_allegro(EstimatorConfig { rotation_only: false, ..Default::default() }).unwrap();
    let mut q = GLOVE_NEUTRAL;
    for k in 0..30u64 {
        q[1] += 0.01;
        q[3] += 0.01;
        a.step(&sample(k, k * 10_000_000, q)).unwrap();
        b.step(&sample(k, k * 10_000_000, q)).unwrap();
    }
    assert_eq!(a.estimate().displacement, Vector3::zeros());
    assert!(b.estimate().displacement.norm() > 1e-4);
    // Contacts are centred on p_o: ω is the same with and without v.
    assert!((a.estimate().theta - b.estimate().theta).norm() < 1e-12);
}

#[test]
fn intent_message_carries_the_estimate() {
    let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let mut q = GLOVE_NEUTRAL;
    for k in 0..10u64 {
        q[9] += 0.01;
        est.step(&sample(k + 100, k * 10_000_000, q)).unwrap();
    }
    let e = *est.estimate();
    let m = e.to_intent(5);
    assert_eq!(m.header.seq, 5);
    assert_eq!(m.glove_seq, 109);
    assert_eq!(m.theta, <[f64; 3]>::from(e.theta));
    let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        m.estimated.orientation[3],
        m.estimated.orientation[0],
        m.estimated.orientation[1],
        m.estimated.orientation[2],
    ));
    assert!((r.to_rotation_matrix().matrix() - e.rotation).norm() < 1e-12);
}

#[test]
fn reference_grasp_surrounds_an_object_in_front_of_the_palm() {
    let est = IntentEstimator::dexmo_allegro(EstimatorConfig::default()).unwrap();
    let c = est.object_centre();
    assert!(c.x > 0.02, "{c:?}");
    let s = telehand_kinematics::linalg::singular_values(est.object_jacobian());
    assert!(s[5] > 1e-3, "J_o has full rank: {s:?}");
}

/// θ after `still_s` of a still glove and then `turn_s` of a turn at `w`
/// (samples every 10 ms, 6 mrad of white noise on every encoder when
/// `noise`), through the daemon's jitter filter with `settle_s`.
fn still_then_turn(settle_s: f64, w: Vector3<f64>, still_s: f64, turn_s: f64, noise: Option<u64>) -> Vector3<f64> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let jitter = JitterConfig { settle_s, ..JitterConfig::TELEOPD };
    let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig { jitter, ..Default::default() }).unwrap();
    let rates = if w == Vector3::zeros() { [0.0; 11] } else { rates_for(w) };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(noise.unwrap_or(0));
    let n = ((still_s + turn_s) / 0.01).round() as u64;
    for k in 0..=n {
        let t = k as f64 * 0.01;
        let turned = (t - still_s).max(0.0);
        let q: [f64; 11] = std::array::from_fn(|i| {
            let z: f64 = StandardNormal.sample(&mut rng);
            GLOVE_NEUTRAL[i] + rates[i] * turned + if noise.is_some() { 0.006 * z } else { 0.0 }
        });
        est.step(&sample(k, k * 10_000_000, q)).unwrap();
    }
    est.estimate().theta
}

/// A still glove with 6 mrad of noise on every encoder: the jitter filter
/// starts at the first sample, noise and all, and settles onto the rest
/// pose; integrated, that settling is a turn the operator never made, and
/// it stays in θ. Held while the filter settles, θ after 1.5 s still is
/// zero (the truth) to under 0.4 of its RMS without (16 seeds).
#[test]
fn a_noisy_still_gloves_first_sample_leaves_no_offset_in_theta() {
    let rms = |settle_s: f64| {
        let sum: f64 =
            (0..16).map(|seed| still_then_turn(settle_s, Vector3::zeros(), 1.5, 0.0, Some(seed)).norm_squared()).sum();
        (sum / 16.0).sqrt()
    };
    let (plain, settled) = (rms(0.0), rms(JitterConfig::TELEOPD.settle_s));
    eprintln!("θ after 1.5 s still: RMS {plain:.4} rad without the settling, {settled:.4} with");
    assert!(settled < 0.4 * plain, "RMS {settled:.4} rad with the settling, {plain:.4} without");
}

/// A turn that begins while the filter settles (0.25 s in, 0.3 rad/s
/// about z, noiseless) ends the settling at once: θ after 0.75 s of it is
/// within 2 mrad of θ without the settling, and the turn is there (within
/// 10 % of 0.225 rad; the filter's lag is the rest).
#[test]
fn a_turn_during_the_filters_settling_ends_it_at_once() {
    let w = Vector3::new(0.0, 0.0, 0.3);
    let plain = still_then_turn(0.0, w, 0.25, 0.75, None);
    let settled = still_then_turn(JitterConfig::TELEOPD.settle_s, w, 0.25, 0.75, None);
    assert!((settled - plain).norm() < 0.002, "θ {settled:?} with the settling, {plain:?} without");
    assert!((settled - w * 0.75).norm() < 0.1 * 0.225, "θ {settled:?} after 0.75 s at {w:?}");
}

/// After a gap the filter restarts and settles again: θ is held where the
/// turn before the gap left it (not at zero), and a turn after the gap
/// goes on from there.
#[test]
fn after_a_gap_theta_is_held_where_it_was_while_the_filter_settles() {
    let w = Vector3::new(0.0, 0.0, 0.3);
    let rates = rates_for(w);
    let mut est =
        IntentEstimator::dexmo_allegro(EstimatorConfig { jitter: JitterConfig::TELEOPD, ..Default::default() })
            .unwrap();
    let at = |turned: f64| -> [f64; 11] { std::array::from_fn(|i| GLOVE_NEUTRAL[i] + rates[i] * turned) };
    // Still 0.25 s, then 0.5 s of the turn.
    for k in 0..=75u64 {
        let t = k as f64 * 0.01;
        est.step(&sample(k, k * 10_000_000, at((t - 0.25).max(0.0)))).unwrap();
    }
    let before = est.estimate().theta;
    assert!(before.z > 0.1, "θ after the turn {before:?}");
    // A 1 s gap, the hand where it was, for 0.3 s: held.
    for k in 0..30u64 {
        let e = est.step(&sample(76 + k, 1_750_000_000 + k * 10_000_000, at(0.5))).unwrap();
        assert_eq!(e.theta, before, "after the gap, sample {k}");
    }
    assert_eq!(est.counts().gaps, 1);
    // Then the turn goes on for 0.5 s more, from there.
    for k in 0..=50u64 {
        est.step(&sample(106 + k, 2_050_000_000 + k * 10_000_000, at(0.5 + k as f64 * 0.01))).unwrap();
    }
    let after = est.estimate().theta;
    assert!((after.z - before.z - 0.15).abs() < 0.03, "θ {after:?} after 0.5 s more of the turn from {before:?}");
}
