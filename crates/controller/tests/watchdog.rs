mod common;

use nalgebra::Vector3;
use telehand_controller::{
    ControllerConfig, HandController, HandPlant, PlantConfig, Watchdog, WatchdogConfig, WatchdogState,
};
use telehand_kinematics::spatial::{Se3, so3::exp_so3};

#[test]
fn watchdog_holds_eases_and_resumes_with_injected_clock() {
    let cfg = WatchdogConfig { timeout: 0.1, safe_grip: 0.4, ramp_time: 0.5 };
    let mut wd = Watchdog::new(cfg).unwrap();
    assert_eq!(wd.step(0.0), WatchdogState::WaitingForGoal);
    assert!(wd.goal_received(0.0));
    assert_eq!(wd.step(0.05), WatchdogState::Tracking);
    assert_eq!(wd.grip(), 1.0);
    assert_eq!(wd.step(0.11), WatchdogState::Holding);
    // Ramps at (1 − 0.4)/0.5 = 1.2 per second from the last step before
    // the goal went stale (t = 0.05).
    wd.step(0.36);
    assert!((wd.grip() - (1.0 - 1.2 * 0.31)).abs() < 1e-12, "{}", wd.grip());
    wd.step(2.0);
    assert_eq!(wd.grip(), 0.4);
    assert!(!wd.goal_received(-1.0), "an older goal is ignored");
    assert_eq!(wd.step(2.01), WatchdogState::Holding);
    assert!(wd.goal_received(2.0));
    assert_eq!(wd.step(2.05), WatchdogState::Tracking);
    assert!(wd.goal_received(2.25));
    wd.step(2.3);
    assert!((wd.grip() - (0.4 + 1.2 * 0.29)).abs() < 1e-12, "{}", wd.grip());
    assert!(wd.goal_received(2.95));
    wd.step(3.0);
    assert_eq!(wd.grip(), 1.0);
}

/// In closed loop: goals stop, the hand holds q_des and the object stays put
/// while the grip eases; goals return, tracking resumes and reaches them.
#[test]
fn controller_holds_on_stale_goal_and_resumes() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let mut plant = HandPlant::with_grasp(model.clone(), &grasp, PlantConfig::default()).unwrap();
    let mut ctrl = HandController::new(model, grasp.clone(), ControllerConfig::default()).unwrap();
    let start = plant.object_pose().unwrap();
    let goal = Se3::new(exp_so3(&Vector3::new(0.0, 0.0, 0.2)) * start.rotation, start.translation);
    let angle = |p: &Se3| telehand_kinematics::spatial::so3::log_so3(&(start.rotation.transpose() * p.rotation)).norm();
    let mut q_des_at_stale = None;
    let mut angle_at_stale = 0.0;
    for n in 0..3000 {
        let t = n as f64 * 1e-3;
        let fresh = !(0.3..1.5).contains(&t);
        if fresh {
            ctrl.set_goal(&goal, t);
        }
        let pose = plant.object_pose().unwrap();
        let tau = ctrl.step(t, plant.q(), plant.v(), &pose).unwrap().to_vec();
        plant.step(&tau, 1e-3).unwrap();
        if (0.45..1.5).contains(&t) {
            assert_eq!(ctrl.watchdog_state(), WatchdogState::Holding, "t {t}");
            let qd = ctrl.resolved_rate_output().q_des.clone();
            match &q_des_at_stale {
                None => {
                    q_des_at_stale = Some(qd);
                    angle_at_stale = angle(&plant.object_pose().unwrap());
                }
                Some(q0) => assert_eq!(q0, &qd, "q_des moved while holding"),
            }
        }
        if (1.4..1.5).contains(&t) {
            assert!(ctrl.grip() < 0.51, "grip {}", ctrl.grip());
            assert!((angle(&plant.object_pose().unwrap()) - angle_at_stale).abs() < 0.02);
        }
    }
    assert_eq!(ctrl.watchdog_state(), WatchdogState::Tracking);
    assert!(angle_at_stale < 0.19, "should have stopped short of the goal: {angle_at_stale}");
    let err = ctrl.resolved_rate_output().orientation_error_body.norm();
    assert!(err < 0.02, "did not resume: {err}");
    assert!(ctrl.grip() > 0.99);
}
