//! The glove-grasp estimator against the synthetic operator's truth: for
//! every object of the catalogue (shapes and sizes the estimator is not
//! told) and every axis, the operator turns the object +0.3 rad, back, −0.3
//! rad and back, and the raw (uncalibrated) estimate must follow the true
//! rotation, mirrored into the hand frame, with gain near one and little
//! rotation about the other axes.

use nalgebra::Vector3;
use telehand_glove::{Axis, ObjectSpec, Operator, OperatorProfile, TaskSpec};
use telehand_intent::{Binding, ContactModel, EstimatorConfig, IntentEstimator};

/// The noise- and tremor-free steady operator turns `object` about `axis`
/// through `(t, angle)` prompts; returns the raw glove-grasp estimate's
/// least-squares gain on the truth (mirrored into the hand frame) and its
/// largest rotation about the other two axes (rad).
fn raw_gain_and_leak(object: ObjectSpec, axis: Axis, prompts: &[(f64, f64)]) -> (f64, f64) {
    let binding = Binding::dexmo_to_allegro();
    let mut profile = OperatorProfile::by_name("steady").unwrap();
    // Noise and tremor off: this checks the geometry, not the filtering.
    profile.noise_std = 0.0;
    profile.tremor_amp = 0.0;
    let task = TaskSpec::new(axis).with_duration(10.5);
    let mut op = Operator::scripted(profile, object, task, 7, prompts).unwrap();
    let config = EstimatorConfig { contacts: ContactModel::Glove, ..Default::default() };
    let mut est = IntentEstimator::dexmo_allegro(config).unwrap();
    let i = axis.index();
    let (mut et, mut tt, mut leak) = (0.0, 0.0, 0.0f64);
    while let Some(s) = op.step().unwrap() {
        let e = est.step(&s).unwrap().theta;
        let t = binding.mirror_rotation(&Vector3::from(s.truth_rotation));
        et += e[i] * t[i];
        tt += t[i] * t[i];
        for j in (0..3).filter(|&j| j != i) {
            leak = leak.max(e[j].abs());
        }
    }
    (et / tt, leak)
}

#[test]
fn the_glove_grasp_recovers_the_operators_rotation_on_every_object_and_axis() {
    let prompts = [(0.5, 0.3), (3.0, 0.0), (5.5, -0.3), (8.0, 0.0)];
    let mut failures = Vec::new();
    for object in ObjectSpec::catalogue() {
        for axis in Axis::ALL {
            let (k, leak) = raw_gain_and_leak(object, axis, &prompts);
            if !(0.95..=1.1).contains(&k) || leak > 0.05 {
                failures.push(format!("{} about {}: gain {k:.3}, leak {leak:.3} rad", object.name(), axis.name()));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Turned far (±0.6 rad, twice the test above), the contacts leave the
/// sphere a 2-DoF Dexmo finger keeps its tip on (split and bend meet at the
/// knuckle), so the tip crosses it slower or faster than the contact moves:
/// read as a rigid motion of the tips, the estimate's gain drifted with the
/// angle (0.90-1.26 on this catalogue, 14 of 36 pairs outside 0.95-1.05).
/// The glove grasp scales each finger by the ratio of the distances from
/// its knuckle of its tip and of its held contact, and takes the contact on
/// the tip's ray at the held contact's distance. Scored as above, every
/// pair (the 85 mm sphere about x missed at 0.93 while the synthetic
/// thumb chattered on its stops, before the operator's IK kept a joint on
/// its stop and damped its steps: crates/glove/tests/operator.rs).
#[test]
fn the_glove_grasp_keeps_its_gain_on_large_turns() {
    let prompts = [(0.5, 0.6), (3.0, 0.0), (5.5, -0.6), (8.0, 0.0)];
    let mut failures = Vec::new();
    let mut pairs = 0;
    for object in ObjectSpec::catalogue() {
        for axis in Axis::ALL {
            let (k, _) = raw_gain_and_leak(object, axis, &prompts);
            pairs += 1;
            if !(0.95..=1.05).contains(&k) {
                failures.push(format!("{} about {}: gain {k:.3}", object.name(), axis.name()));
            }
        }
    }
    assert!(failures.is_empty(), "{} of {pairs} pairs off: {failures:#?}", failures.len());
}

/// Encoder noise on a still-and-moving hand: the noisy operator's encoders
/// read three times the usual noise (6 mrad). Unfiltered, the glove grasp's
/// configuration-dependent map rectifies it into drift about the axes the
/// operator never turns; the jitter filter cuts that by more than half and
/// below issue 14's 10 % of the motion's range. Scored against the operator's truth (zero about
/// the other axes), RMS over 20 s of move-and-wait, pooled over objects.
#[test]
fn the_jitter_filter_keeps_noise_from_drifting_the_other_axes() {
    use telehand_intent::JitterConfig;
    let objects = [ObjectSpec::catalogue()[0], ObjectSpec::catalogue()[4], ObjectSpec::catalogue()[8]];
    let off_axis_rms = |noise_std: f64, jitter: JitterConfig| {
        let mut profile = OperatorProfile::by_name("noisy").unwrap();
        profile.noise_std = noise_std;
        let (mut sum2, mut n) = (0.0, 0usize);
        for (j, object) in objects.iter().enumerate() {
            for axis in Axis::ALL {
                let task = TaskSpec::new(axis).with_duration(20.0);
                let mut op =
                    Operator::new(profile.clone(), *object, task, 40 + 3 * j as u64 + axis.index() as u64).unwrap();
                let config = EstimatorConfig { contacts: ContactModel::Glove, jitter, ..Default::default() };
                let mut est = IntentEstimator::dexmo_allegro(config).unwrap();
                while let Some(s) = op.step().unwrap() {
                    let e = est.step(&s).unwrap().theta;
                    for b in (0..3).filter(|&b| b != axis.index()) {
                        sum2 += e[b] * e[b];
                        n += 1;
                    }
                }
            }
        }
        (sum2 / n as f64).sqrt()
    };
    let filter = JitterConfig::TELEOPD;
    let clean = off_axis_rms(0.0, JitterConfig::OFF);
    let raw = off_axis_rms(0.006, JitterConfig::OFF);
    let filtered = off_axis_rms(0.006, filter);
    eprintln!("off-axis RMS: noise-free {clean:.4}, noisy {raw:.4}, noisy filtered {filtered:.4} rad");
    assert!(raw > 2.0 * clean, "the noise should drift the raw estimate: {raw:.4} vs {clean:.4} rad");
    assert!(filtered < 0.5 * raw, "filtered {filtered:.4} rad, unfiltered {raw:.4} rad");
    // Issue 14's bound on leakage: 10 % of the motion's range (the
    // operator's targets span ±amplitude).
    let range = 2.0 * OperatorProfile::by_name("noisy").unwrap().amplitude;
    assert!(filtered < 0.1 * range, "filtered {filtered:.4} rad, 10 % of the range {:.4} rad", 0.1 * range);
}
