mod common;

use telehand_controller::{ControllerConfig, HandController};

/// A start from a measured pose away from the grasp: the reference begins
/// at the measured joints, passes the midpoint at half the ramp (a
/// smoothstep is symmetric), and is the controller's own reference at the
/// end, moving toward it the whole way.
#[test]
fn the_reference_ramps_from_the_measured_pose_to_the_grasp() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let q_grasp = grasp.q_ref.clone();
    let object = grasp.reference_pose;
    let mut ctrl = HandController::new(model, grasp, ControllerConfig::default()).unwrap();
    let measured: Vec<f64> = q_grasp.iter().enumerate().map(|(i, q)| q + 0.5 * ((i % 3) as f64 - 1.0)).collect();
    let (t0, ramp) = (2.0, 0.8);
    ctrl.ramp_from(&measured, t0, ramp).unwrap();
    assert!(ctrl.is_ramping());
    assert_eq!(ctrl.q_des(), &measured[..], "the first reference is the measured pose");
    let mut last_gap = f64::INFINITY;
    for k in 0..=1000 {
        let t = t0 + k as f64 * 1e-3;
        ctrl.step(t, &measured, &[0.0; 16], &object).unwrap();
        let gap: f64 = ctrl.q_des().iter().zip(&q_grasp).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap <= last_gap + 1e-12, "the reference moved away from the grasp at t = {t}");
        last_gap = gap;
        if k == 400 {
            for i in 0..16 {
                let mid = 0.5 * (measured[i] + q_grasp[i]);
                assert!((ctrl.q_des()[i] - mid).abs() < 1e-9, "joint {i} at half the ramp");
            }
        }
    }
    assert!(!ctrl.is_ramping());
    for (i, (got, want)) in ctrl.q_des().iter().zip(&q_grasp).enumerate() {
        assert!((got - want).abs() < 1e-12, "joint {i} after the ramp");
    }
    assert!(ctrl.ramp_from(&measured[..15], t0, ramp).is_err());
    assert!(ctrl.ramp_from(&measured, t0, 0.0).is_err());
}
