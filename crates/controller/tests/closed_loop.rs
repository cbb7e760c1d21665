mod common;

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use telehand_controller::{
    ControllerConfig, Grasp, HandController, HandPlant, Impedance, ImpedanceConfig, ObjectModel, ObjectShape,
    PlantConfig, RotationTrial,
};
use telehand_kinematics::spatial::{Se3, so3::exp_so3};

#[test]
fn closed_loop_reaches_a_z_rotation_of_0_2_rad() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let mut trial = RotationTrial::new(Vector3::z(), 0.2);
    trial.duration = 2.0;
    let r = trial.run(&model, &grasp).unwrap();
    assert!(r.final_error < 0.02, "{r:?}");
    assert!(r.settling_time.is_some());
    assert!(!r.limits_violated);
    assert!(r.peak_torque_ratio <= 1.0 + 1e-12);
}

#[test]
fn impedance_defaults_are_stable_at_333_hz_and_1_khz() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    for rate in [333.0, 1000.0] {
        let mut trial = RotationTrial::new(Vector3::new(1.0, 1.0, 0.0), 0.2);
        trial.duration = 2.0;
        trial.controller.impedance = ImpedanceConfig { rate_hz: rate, ..Default::default() };
        let r = trial.run(&model, &grasp).unwrap();
        assert!(r.final_error < 0.02, "{rate} Hz: {r:?}");
    }
}

/// Random goals, many beyond reach, random disturbance torques, long run:
/// what the controller commands stays inside the URDF's limits (the
/// resolved rate's q_des and the impedance reference within the position
/// limits, q̇_des within the velocity limits, the torque within the effort
/// limits, nothing NaN). The plant clamps q itself, so its q proves nothing;
/// the commands are what a real hand would be sent. The goals drive joints
/// onto their limits (counted), so a controller that stopped clamping would
/// be caught.
#[test]
fn joint_limits_never_violated_over_a_long_randomised_run() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut plant = HandPlant::with_grasp(model.clone(), &grasp, PlantConfig::default()).unwrap();
    let mut ctrl = HandController::new(model.clone(), grasp.clone(), ControllerConfig::default()).unwrap();
    let lo = model.lower_limits();
    let up = model.upper_limits();
    let effort: Vec<f64> = model.joints[1..].iter().map(|j| j.limits.effort).collect();
    let velocity: Vec<f64> = model.joints[1..].iter().map(|j| j.limits.velocity).collect();
    let mut at_a_limit = 0usize;
    let start = grasp.reference_pose;
    let mut goal = start;
    for n in 0..20_000 {
        let t = n as f64 * 1e-3;
        if n % 700 == 0 {
            // Large random goals, some far beyond reach.
            let w = Vector3::new(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5));
            let d = Vector3::new(
                rng.random_range(-0.03..0.03),
                rng.random_range(-0.03..0.03),
                rng.random_range(-0.03..0.03),
            );
            goal = Se3::new(exp_so3(&w) * start.rotation, start.translation + d);
        }
        if rng.random_bool(0.9) {
            ctrl.set_goal(&goal, t);
        }
        let pose = plant.object_pose().unwrap();
        let mut tau = ctrl.step(t, plant.q(), plant.v(), &pose).unwrap().to_vec();
        for (i, x) in tau.iter().enumerate() {
            assert!(x.is_finite() && x.abs() <= effort[i] + 1e-12);
        }
        for (i, x) in tau.iter_mut().enumerate() {
            *x += rng.random_range(-0.5..0.5) * effort[i]; // disturbance; the plant clamps
        }
        plant.step(&tau, 1e-3).unwrap();
        let rr = ctrl.resolved_rate_output();
        for i in 0..model.nv {
            let (q_rr, q_ref, v_des) = (rr.q_des[i], ctrl.q_des()[i], rr.qd_des[i]);
            let inside = |x: f64| x.is_finite() && x >= lo[i] && x <= up[i];
            assert!(inside(q_rr), "t {t}: resolved-rate q_des[{i}] = {q_rr} outside [{}, {}]", lo[i], up[i]);
            assert!(inside(q_ref), "t {t}: impedance reference q_des[{i}] = {q_ref} outside [{}, {}]", lo[i], up[i]);
            assert!(v_des.is_finite() && v_des.abs() <= velocity[i] + 1e-12, "t {t}: q̇_des[{i}] = {v_des}");
            assert!(plant.v()[i].is_finite());
            let margin = ctrl.config().resolved_rate.position_margin;
            if q_rr - lo[i] <= margin + 1e-3 || up[i] - q_rr <= margin + 1e-3 {
                at_a_limit += 1;
            }
        }
    }
    assert!(at_a_limit > 1000, "the goals drove commanded joints onto their limits only {at_a_limit} times");
}

#[test]
fn plant_is_deterministic_bit_for_bit() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let run = || {
        let mut trial = RotationTrial::new(Vector3::y(), 0.2);
        trial.duration = 0.5;
        trial.run(&model, &grasp).unwrap().trace.iter().map(|(_, e)| e.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn rigid_fit_recovers_a_transform() {
    let a: Vec<Vector3<f64>> =
        vec![Vector3::new(0.01, 0.02, 0.0), Vector3::new(-0.03, 0.0, 0.01), Vector3::new(0.0, -0.02, -0.02)];
    let t = Se3::new(exp_so3(&Vector3::new(0.3, -1.0, 2.5)), Vector3::new(0.1, 0.0, -0.05));
    let b: Vec<_> = a.iter().map(|p| t.transform_point(p)).collect();
    let fit = telehand_controller::rigid_fit(&a, &b);
    assert!((fit.rotation - t.rotation).norm() < 1e-9);
    assert!((fit.translation - t.translation).norm() < 1e-9);
}

#[test]
fn config_round_trips_through_toml_and_rejects_unknown_keys() {
    let c = ControllerConfig::default();
    let text = c.to_toml_string();
    assert_eq!(ControllerConfig::from_toml_str(&text).unwrap(), c);
    assert!(ControllerConfig::from_toml_str("[impedance]\nbogus = 1\n").is_err());
    let c2 = ControllerConfig::from_toml_str("[impedance]\nrate_hz = 1000.0\n").unwrap();
    assert_eq!(c2.impedance.rate_hz, 1000.0);
}

/// A joint that follows a ramp reference on the plant (which applies the
/// URDF's viscous damping b and Coulomb friction f_c) trails it by the
/// spring error that overcomes them, `(b·v + f_c) / K` (analytic: at a
/// steady ramp q̇ = q̇_des, so the damping term and the feed-forward's
/// inertia vanish). With the friction feed-forward the error is a small
/// share of that; with half of it, about half.
#[test]
fn friction_feed_forward_cancels_the_ramp_error_of_joint_friction() {
    let model = common::model();
    let (lo, up) = (model.lower_limits(), model.upper_limits());
    let q0: Vec<f64> = lo.iter().zip(&up).map(|(a, b)| 0.5 * (a + b)).collect();
    let (joint, speed) = (1, 0.4); // the index finger's proximal joint, rad/s
    let dynamics = &model.joints[joint + 1].dynamics;
    let config = ImpedanceConfig { rate_hz: 1000.0, ..Default::default() };
    let stiffness = config.stiffness[joint];
    let expected = (dynamics.damping * speed + dynamics.friction) / stiffness;
    assert!(expected > 1e-3, "the URDF models joint friction: {dynamics:?}");
    let ramp_error = |compensation: f64| {
        let config = ImpedanceConfig { friction_compensation: compensation, ..config.clone() };
        let mut imp = Impedance::new(&model, config).unwrap();
        let mut plant = HandPlant::new(model.clone(), &q0, PlantConfig::default()).unwrap();
        let (mut q_des, mut qd_des, zero) = (q0.clone(), vec![0.0; model.nv], vec![0.0; model.nv]);
        qd_des[joint] = speed;
        for n in 0..600 {
            q_des[joint] = q0[joint] + speed * n as f64 * 1e-3;
            let tau = imp.step(&model, plant.q(), plant.v(), &q_des, &qd_des, &zero, &[]).unwrap().to_vec();
            plant.step(&tau, 1e-3).unwrap();
        }
        q_des[joint] - plant.q()[joint]
    };
    let (none, half, full) = (ramp_error(0.0), ramp_error(0.5), ramp_error(1.0));
    assert!((none - expected).abs() < 0.2 * expected, "uncompensated {none} vs (b v + f_c)/K = {expected}");
    assert!((half - 0.5 * expected).abs() < 0.2 * expected, "half compensated {half} vs {}", 0.5 * expected);
    assert!(full.abs() < 0.1 * expected, "compensated {full} vs uncompensated {expected}");
}

/// The reference tripod's workspace: with the daemon's resolved rate
/// (config/teleopd.toml: 100 Hz, η = 24, the goal's rate fed forward,
/// ≤ 4 rad/s, damping 0.015 m; friction fed forward), the plant turns
/// cubes, spheres and cylinders of 44-70 mm 0.7 rad either way about each
/// palm axis and holds them there: within 0.02 rad of the goal, the centre
/// within 3 mm of where it was. From the first centre (0.105 m from the
/// palm) 18 of these 42 turns missed, 15 of them about y, where index and
/// middle stretch to a singularity: a 60 mm cube ended 0.37 rad short.
#[test]
fn the_tripod_turns_its_objects_0_7_rad_about_every_axis() {
    let model = common::model();
    let mut controller = ControllerConfig::default();
    let rr = &mut controller.resolved_rate;
    (rr.rate_hz, rr.eta, rr.feed_forward, rr.max_angular_speed) = (100.0, 24.0, true, 4.0);
    (rr.null_space_gain, rr.lambda_max, rr.singular_epsilon) = (2.0, 0.015, 0.015);
    controller.impedance.friction_compensation = 1.0;
    let objects = [
        ObjectShape::Cube { side: 0.045 },
        ObjectShape::Cube { side: 0.06 },
        ObjectShape::Cube { side: 0.07 },
        ObjectShape::Sphere { radius: 0.03 },
        ObjectShape::Sphere { radius: 0.035 },
        ObjectShape::Cylinder { radius: 0.022, height: 0.044 },
        ObjectShape::Cylinder { radius: 0.035, height: 0.07 },
    ];
    let mut misses = Vec::new();
    for shape in objects {
        let grasp = Grasp::tripod(&model, ObjectModel::new(shape, 0.05, 0.5)).unwrap();
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            for angle in [-0.7, 0.7] {
                let mut trial = RotationTrial::new(axis, angle);
                trial.duration = 2.0;
                trial.controller = controller.clone();
                let r = trial.run(&model, &grasp).unwrap();
                if r.final_error > 0.02 || r.final_position_error > 0.003 || r.limits_violated {
                    misses.push(format!(
                        "{} about {axis:?} by {angle}: {:.3} rad, {:.1} mm",
                        shape.label(),
                        r.final_error,
                        r.final_position_error * 1e3
                    ));
                }
            }
        }
    }
    assert!(misses.is_empty(), "{misses:#?}");
}
