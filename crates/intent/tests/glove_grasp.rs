//! The glove-grasp estimator against the synthetic operator's truth: for
//! every object of the catalogue (shapes and sizes the estimator is not
//! told) and every axis, the operator turns the object +0.3 rad, back, −0.3
//! rad and back, and the raw (uncalibrated) estimate must follow the true
//! rotation, mirrored into the hand frame, with gain near one and little
//! rotation about the other axes.

use nalgebra::Vector3;
use telehand_glove::{Axis, ObjectSpec, Operator, OperatorProfile, TaskSpec};
use telehand_intent::{Binding, ContactModel, EstimatorConfig, IntentEstimator};

#[test]
fn the_glove_grasp_recovers_the_operators_rotation_on_every_object_and_axis() {
    let binding = Binding::dexmo_to_allegro();
    let mut profile = OperatorProfile::by_name("steady").unwrap();
    // Noise and tremor off: this checks the geometry, not the filtering.
    profile.noise_std = 0.0;
    profile.tremor_amp = 0.0;
    let prompts = [(0.5, 0.3), (3.0, 0.0), (5.5, -0.3), (8.0, 0.0)];
    let mut failures = Vec::new();
    for object in ObjectSpec::catalogue() {
        for axis in Axis::ALL {
            let task = TaskSpec::new(axis).with_duration(10.5);
            let mut op = Operator::scripted(profile.clone(), object, task, 7, &prompts).unwrap();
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
            // Least-squares gain of the estimate on the truth.
            let k = et / tt;
            if !(0.95..=1.1).contains(&k) || leak > 0.05 {
                failures.push(format!("{} about {}: gain {k:.3}, leak {leak:.3} rad", object.name(), axis.name()));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
