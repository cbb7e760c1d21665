mod common;

use nalgebra::{DMatrix, Vector3};
use proptest::prelude::*;
use telehand_controller::{Finger, FingerChain, Grasp, ResolvedRate, ResolvedRateConfig};
use telehand_kinematics::linalg::{damped_pseudo_inverse, singular_values};
use telehand_kinematics::spatial::{Se3, so3::exp_so3, so3::log_so3};
use telehand_kinematics::{Data, Model, ReferenceFrame, frame_jacobian, frames_forward_kinematics};

fn rr_error(axis: Vector3<f64>, angle: f64, base: Vector3<f64>) -> Vector3<f64> {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let mut rr = ResolvedRate::new(&model, &grasp, ResolvedRateConfig::default()).unwrap();
    let r = exp_so3(&base);
    let object = Se3::new(r, grasp.reference_pose.translation);
    let goal = Se3::new(r * exp_so3(&(axis * angle)), object.translation);
    rr.step(&model, &grasp.q_ref, &object, &goal, 0.05).unwrap().orientation_error_body
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The controller's error log(Rᵀ R_o) recovers the body rotation that
    /// separates goal from object, up to and near π.
    #[test]
    fn so3_log_round_trip_through_the_controller(
        ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
        angle in 0.0f64..(std::f64::consts::PI - 1e-7),
        bx in -2.0f64..2.0, by in -2.0f64..2.0, bz in -2.0f64..2.0,
    ) {
        let axis = Vector3::new(ax, ay, az);
        prop_assume!(axis.norm() > 0.1);
        let axis = axis.normalize();
        let e = rr_error(axis, angle, Vector3::new(bx, by, bz));
        prop_assert!((e - axis * angle).norm() < 1e-6, "{e:?} vs {:?}", axis * angle);
    }
}

#[test]
fn so3_log_near_pi() {
    for eps in [1e-3, 1e-6, 1e-9, 0.0] {
        let angle = std::f64::consts::PI - eps;
        for axis in [Vector3::x(), Vector3::new(1.0, 2.0, -0.5).normalize(), Vector3::new(0.0, -1.0, 1.0).normalize()] {
            let e = rr_error(axis, angle, Vector3::new(0.3, -0.2, 0.1));
            // At exactly π the axis sign is ambiguous; the rotation is not.
            assert!((e.norm() - angle).abs() < 1e-6, "{eps}: {}", e.norm());
            assert!((exp_so3(&e) - exp_so3(&(axis * angle))).norm() < 1e-6);
            let r = exp_so3(&(axis * angle));
            assert!((exp_so3(&log_so3(&r)) - r).norm() < 1e-9);
        }
    }
}

/// At fully extended fingers (q = 0) every finger Jacobian is rank 1 (all
/// flexion axes parallel, the tip on the abduction axis): the damped
/// pseudo-inverse stays bounded by 1/(2λ_max) and the controller's joint
/// rates stay finite and within the velocity limits.
#[test]
fn damped_pinv_bounded_at_singular_configuration() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let q = vec![0.0; model.nv];
    let mut data = Data::new(&model);
    frames_forward_kinematics(&model, &mut data, &q).unwrap();
    let cfg = ResolvedRateConfig::default();
    for finger in [Finger::Index, Finger::Middle, Finger::Ring] {
        let chain = FingerChain::new(&model, finger).unwrap();
        let mut j = DMatrix::zeros(6, model.nv);
        frame_jacobian(&model, &data, chain.tip, ReferenceFrame::LocalWorldAligned, j.as_view_mut()).unwrap();
        let jp = j.rows(0, 3).into_owned();
        let s = singular_values(&jp);
        assert!(s[2] < 1e-9, "{finger:?}: not singular: {s:?}");
        let p = damped_pseudo_inverse(&jp, cfg.lambda_max);
        assert!(singular_values(&p)[0] <= 1.0 / (2.0 * cfg.lambda_max) + 1e-9);
    }
    // The controller at q = 0 with a large error.
    let mut rr = ResolvedRate::new(&model, &grasp, cfg.clone()).unwrap();
    rr.reset(&q).unwrap();
    let object = grasp.reference_pose;
    let goal = Se3::new(exp_so3(&Vector3::new(0.0, 1.5, 0.0)) * object.rotation, object.translation);
    let out = rr.step(&model, &q, &object, &goal, 0.05).unwrap();
    assert!(out.min_singular_value < 1e-9);
    for (i, v) in out.qd_des.iter().enumerate() {
        assert!(v.is_finite() && v.abs() <= model.joints[i + 1].limits.velocity + 1e-9, "joint {i}: {v}");
    }
    // Each finger's rate is bounded by |v_tip| / (2 λ) with v_tip ≤ v + ω r.
    let vmax = cfg.max_linear_speed + cfg.max_angular_speed * 0.2;
    let bound = vmax / (2.0 * cfg.lambda_max);
    for finger in Finger::ALL {
        let chain = FingerChain::new(&model, finger).unwrap();
        let n: f64 = chain.idx.iter().map(|&i| out.qd_des[i].powi(2)).sum::<f64>().sqrt();
        assert!(n <= bound, "{finger:?}: {n} > {bound}");
    }
}

/// No damping, unit gain, speed caps out of the way: the plain
/// pseudo-inverse, to compare with the kinematics' own.
fn undamped() -> ResolvedRateConfig {
    ResolvedRateConfig {
        singular_epsilon: 1e-9,
        eta: 1.0,
        max_angular_speed: 10.0,
        max_linear_speed: 10.0,
        ..Default::default()
    }
}

/// The block-diagonal per-finger solve equals the whole-hand damped
/// pseudo-inverse of the stacked 3k x 16 Jacobian when the damping is zero
/// (away from singularities).
#[test]
fn per_finger_solve_matches_stacked_pinv() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let cfg = undamped();
    let mut rr = ResolvedRate::new(&model, &grasp, cfg).unwrap();
    let object = grasp.reference_pose;
    let w = Vector3::new(0.02, -0.03, 0.05);
    let goal = Se3::new(exp_so3(&w) * object.rotation, object.translation);
    let q0 = rr.output().q_des.clone();
    let out = rr.step(&model, &grasp.q_ref, &object, &goal, 1.0).unwrap().clone();
    let mut data = Data::new(&model);
    frames_forward_kinematics(&model, &mut data, &grasp.q_ref).unwrap();
    let k = grasp.contacts.len();
    let mut jrh = DMatrix::zeros(3 * k, model.nv);
    let mut srh = nalgebra::DVector::zeros(3 * k);
    let wv = out.orientation_error_world;
    for (i, c) in grasp.contacts.iter().enumerate() {
        let chain = FingerChain::new(&model, c.finger).unwrap();
        let mut j = DMatrix::zeros(6, model.nv);
        frame_jacobian(&model, &data, chain.tip, ReferenceFrame::LocalWorldAligned, j.as_view_mut()).unwrap();
        jrh.rows_mut(3 * i, 3).copy_from(&j.rows(0, 3));
        let p = data.omf[chain.tip].translation;
        srh.rows_mut(3 * i, 3).copy_from(&wv.cross(&(p - object.translation)));
    }
    let qd = telehand_kinematics::linalg::pseudo_inverse(&jrh, 1e-12) * srh;
    for i in 0..model.nv {
        assert!((out.q_des[i] - q0[i] - qd[i]).abs() < 1e-6, "joint {i}: {} vs {}", out.q_des[i] - q0[i], qd[i]);
    }
}

/// A joint on its limit leaves the solve (active set): the finger's three
/// other joints deliver the tip's rigid-body velocity `ω × (p − p_o)`
/// exactly (the reference: the tip's Jacobian from the kinematics, times the
/// commanded joint step), and the joint stays inside its limit. Before,
/// the whole hand stopped.
#[test]
fn a_joint_on_its_limit_leaves_the_solve_and_the_finger_still_follows() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let cfg = undamped();
    let index = FingerChain::new(&model, Finger::Index).unwrap();
    let distal = index.idx[3];
    let bound = model.lower_limits()[distal] + cfg.position_margin;
    let mut q = grasp.q_ref.clone();
    q[distal] = bound;
    let mut data = Data::new(&model);
    frames_forward_kinematics(&model, &mut data, &q).unwrap();
    let mut j = DMatrix::zeros(6, model.nv);
    frame_jacobian(&model, &data, index.tip, ReferenceFrame::LocalWorldAligned, j.as_view_mut()).unwrap();
    let lin = j.rows(0, 3).columns(0, model.nv).clone_owned();
    let object = grasp.reference_pose;
    let p = data.omf[index.tip].translation;
    let mut checked = 0;
    for w in [Vector3::new(0.0, 0.02, 0.0), Vector3::new(0.0, -0.02, 0.0), Vector3::new(0.02, 0.0, 0.01)] {
        for sign in [1.0, -1.0] {
            let w = w * sign;
            // Only the directions in which the unconstrained finger would
            // drive the distal joint past its limit.
            let jf = lin.columns(index.idx[0], 4).clone_owned();
            let v = w.cross(&(p - object.translation));
            let free = telehand_kinematics::linalg::pseudo_inverse(&jf, 1e-12) * v;
            if free[3] >= 0.0 {
                continue;
            }
            let mut rr = ResolvedRate::new(&model, &grasp, cfg.clone()).unwrap();
            rr.reset(&q).unwrap();
            let goal = Se3::new(exp_so3(&w) * object.rotation, object.translation);
            let out = rr.step(&model, &q, &object, &goal, 1.0).unwrap().clone();
            assert!(out.q_des[distal] >= bound - 1e-12, "distal joint left its limit: {}", out.q_des[distal]);
            let dq = nalgebra::DVector::from_iterator(model.nv, (0..model.nv).map(|i| out.q_des[i] - q[i]));
            let tip: Vector3<f64> = Vector3::from_iterator((&lin * dq).iter().copied());
            assert!((tip - v).norm() < 1e-9, "tip moved {tip:?}, wanted {v:?}");
            checked += 1;
        }
    }
    assert!(checked > 0, "no direction pushed the distal joint onto its limit");
}

/// With `rolling_contacts`, each finger moves its contact point with the
/// object: the finger-fixed point where its tip sphere touches the ball
/// (the grasp's own contact, placed by the grasp builder, carried through
/// the finger's forward kinematics) moves by `ω × (c − p_o)`, the object's
/// rigid motion there. Without it, the tip centre does, and the contact
/// point moves otherwise.
#[test]
fn rolling_contacts_move_each_contact_point_with_the_object() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let object = grasp.reference_pose;
    let w = Vector3::new(0.02, -0.03, 0.05);
    let goal = Se3::new(exp_so3(&w) * object.rotation, object.translation);
    let mut data = Data::new(&model);
    frames_forward_kinematics(&model, &mut data, &grasp.q_ref).unwrap();
    for rolling in [true, false] {
        let cfg = ResolvedRateConfig { rolling_contacts: rolling, ..undamped() };
        let mut rr = ResolvedRate::new(&model, &grasp, cfg).unwrap();
        let q0 = rr.output().q_des.clone();
        let out = rr.step(&model, &grasp.q_ref, &object, &goal, 1.0).unwrap().clone();
        let wv = out.orientation_error_world;
        // The joint step per unit time (η = 1, dt = 1), applied a little.
        let s = 1e-5;
        let q1: Vec<f64> = (0..model.nv).map(|i| grasp.q_ref[i] + s * (out.q_des[i] - q0[i])).collect();
        let mut moved = Data::new(&model);
        frames_forward_kinematics(&model, &mut moved, &q1).unwrap();
        let mut worst: f64 = 0.0;
        for c in &grasp.contacts {
            let chain = FingerChain::new(&model, c.finger).unwrap();
            let contact = object.transform_point(&c.point);
            let on_finger = data.omf[chain.tip].inverse().transform_point(&contact);
            let velocity = (moved.omf[chain.tip].transform_point(&on_finger) - contact) / s;
            let rigid = wv.cross(&(contact - object.translation));
            worst = worst.max((velocity - rigid).norm() / rigid.norm());
        }
        if rolling {
            assert!(worst < 1e-3, "contact point off the object's motion by {worst} (relative)");
        } else {
            assert!(worst > 0.05, "the tip-centre model should not move the contact point rigidly ({worst})");
        }
    }
}

/// What [`follow_a_ramp_that_slips`] saw.
struct SlippingRamp {
    /// The goal less the object about z at the end (rad).
    error: f64,
    /// The fastest object twist commanded (rad/s).
    fastest: f64,
    /// The slip compensation's shares at the end.
    realised_share: Vector3<f64>,
}

/// `steps` resolved-rate steps of `dt` toward a goal turning about z at
/// `omega` from the grasp's reference pose, its rate fed forward, on an
/// object that turns by `share` of each commanded rotation.
fn follow_a_ramp_that_slips(
    model: &Model,
    grasp: &Grasp,
    cfg: ResolvedRateConfig,
    share: f64,
    omega: f64,
    dt: f64,
    steps: usize,
) -> SlippingRamp {
    let mut rr = ResolvedRate::new(model, grasp, cfg).unwrap();
    let start = grasp.reference_pose;
    let mut object = start;
    let rate = Vector3::new(0.0, 0.0, omega);
    let goal_at = |k: usize| Se3::new(exp_so3(&(rate * (k as f64 * dt))) * start.rotation, start.translation);
    let mut fastest: f64 = 0.0;
    for k in 0..steps {
        let out = rr.step_with_rate(model, &grasp.q_ref, &object, &goal_at(k), &rate, dt).unwrap();
        let w = Vector3::new(out.object_twist[3], out.object_twist[4], out.object_twist[5]);
        fastest = fastest.max(w.norm());
        object.rotation = exp_so3(&(w * share * dt)) * object.rotation;
    }
    let error = log_so3(&(object.rotation.transpose() * goal_at(steps).rotation)).z;
    SlippingRamp { error, fastest, realised_share: rr.output().realised_share }
}

/// A hand whose object turns by only half of the commanded rotation (soft
/// fingertips that slip) trails a goal turning at ω by the analytic
/// `(1 − r) ω / (r η)` with the feedforward alone; with slip compensation
/// the loop measures r and the object follows the ramp with almost no
/// error.
#[test]
fn slip_compensation_cancels_the_lag_of_an_object_that_slips() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let (share, omega, eta, dt) = (0.5, 0.3, 4.0, 0.01);
    let analytic = (1.0 - share) * omega / (share * eta);
    let mut errors = vec![];
    for slip in [0.0, 1.0] {
        let cfg = ResolvedRateConfig {
            eta,
            feed_forward: true,
            max_angular_speed: 3.0,
            slip_compensation_s: slip,
            ..Default::default()
        };
        let run = follow_a_ramp_that_slips(&model, &grasp, cfg, share, omega, dt, 400);
        errors.push(run.error);
        if slip > 0.0 {
            assert!((run.realised_share.z - share).abs() < 0.02, "{:?}", run.realised_share);
        }
    }
    assert!((errors[0] - analytic).abs() < 0.05 * analytic, "trails {} rad, analytic {analytic}", errors[0]);
    assert!(errors[1].abs() < 0.05 * analytic, "with slip compensation trails {} rad", errors[1]);
}

/// The speed cap bounds what the object is to realise, not what the
/// fingers are sent: an object that realises half of every command follows
/// a goal turning at 0.6 of the cap once the fingers may move 1.5 times as
/// fast as the cap (they need 1.2), and never faster than that. Without
/// the headroom the fingers stop at the cap, the object turns at half of
/// it, and the error grows by the 0.1 rad/s it falls short. A sphere's
/// headroom is its own: with `slip_speed_headroom` 1.5 and
/// `sphere_slip_speed_headroom` 1, the cube follows and the sphere falls
/// short as without it.
#[test]
fn the_speed_cap_bounds_the_objects_speed_and_slip_compensation_gets_headroom() {
    let model = common::model();
    let (cube, sphere) = (common::cube_grasp(&model), common::sphere_grasp(&model));
    let (share, cap, omega, eta, dt, steps) = (0.5, 1.0, 0.6, 4.0, 0.01, 500);
    // (grasp, slip_speed_headroom, sphere_slip_speed_headroom, the
    // headroom that applies)
    let cases = [(&cube, 1.0, 1.5, 1.0), (&cube, 1.5, 1.0, 1.5), (&sphere, 1.5, 1.0, 1.0), (&sphere, 1.0, 1.5, 1.5)];
    let mut errors = vec![];
    for (grasp, headroom, sphere_headroom, applies) in cases {
        let cfg = ResolvedRateConfig {
            eta,
            feed_forward: true,
            max_angular_speed: cap,
            slip_compensation_s: 1.0,
            slip_speed_headroom: headroom,
            sphere_slip_speed_headroom: sphere_headroom,
            ..Default::default()
        };
        let run = follow_a_ramp_that_slips(&model, grasp, cfg, share, omega, dt, steps);
        assert!(run.fastest <= applies * cap + 1e-9, "headroom {applies}: sent {} rad/s", run.fastest);
        errors.push(run.error);
    }
    // Capped at the command: at least (ω − r·cap)·T short (0.5 rad).
    let short = (omega - share * cap) * steps as f64 * dt;
    for e in [errors[0], errors[2]] {
        assert!(e > short - 1e-6 && e < short + 0.02, "without headroom trails {e} rad");
    }
    // With it: the ramp followed once the share is measured.
    for e in [errors[1], errors[3]] {
        assert!(e.abs() < 0.01, "with headroom trails {e} rad");
    }
}

/// A sphere has its own speed cap: with `max_angular_speed` 2 rad/s and
/// `sphere_max_angular_speed` 1, a goal turning at 1.5 rad/s is followed by
/// the cube and by a sphere whose own cap is unset (0), while the capped
/// sphere is sent no faster than 1 rad/s and falls short by the analytic
/// `(ω − cap) T` (an object that realises every command, so no headroom
/// enters).
#[test]
fn a_sphere_is_turned_no_faster_than_its_own_cap() {
    let model = common::model();
    let (cube, sphere) = (common::cube_grasp(&model), common::sphere_grasp(&model));
    let (cap, sphere_cap, omega, dt, steps) = (2.0, 1.0, 1.5, 0.01, 40);
    // (grasp, sphere_max_angular_speed, the cap that applies)
    let cases = [(&cube, sphere_cap, cap), (&sphere, 0.0, cap), (&sphere, sphere_cap, sphere_cap)];
    for (grasp, own, applies) in cases {
        let cfg = ResolvedRateConfig {
            eta: 4.0,
            feed_forward: true,
            max_angular_speed: cap,
            sphere_max_angular_speed: own,
            ..Default::default()
        };
        let run = follow_a_ramp_that_slips(&model, grasp, cfg, 1.0, omega, dt, steps);
        assert!(run.fastest <= applies + 1e-9, "cap {applies}: sent {} rad/s", run.fastest);
        let short = (omega - applies).max(0.0) * steps as f64 * dt;
        assert!((run.error - short).abs() < 0.01, "cap {applies}: trails {} rad, analytic {short}", run.error);
    }
}

/// A goal that turns at ω and stops, whose rate arrives `d` late (the
/// windowed estimate's, or a predicted trajectory that runs on past the
/// stop): fed forward whole, it carries an object that realises every
/// command past the stop by the analytic `(ω/η)(1 − e^(−η d))`; with
/// `feed_forward_lead_rad = b` the object may lead by at most the balance
/// `ω/(η + ω/b)` of the rate's share against the error feedback. On the
/// ramp itself (the object trailing) nothing changes.
#[test]
fn a_late_rate_does_not_carry_the_object_past_the_goals_stop() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let (omega, eta, late, dt, band) = (1.0, 24.0, 0.05, 0.0005, 0.005);
    let stop = 0.2;
    let mut peaks = vec![];
    let mut trailing = vec![];
    for lead in [0.0, band] {
        let cfg = ResolvedRateConfig {
            eta,
            feed_forward: true,
            feed_forward_lead_rad: lead,
            max_angular_speed: 4.0,
            ..Default::default()
        };
        let mut rr = ResolvedRate::new(&model, &grasp, cfg).unwrap();
        let start = grasp.reference_pose;
        let mut object = start;
        let (mut peak, mut at_stop) = (0.0f64, 0.0);
        for k in 0..(0.5 / dt) as usize {
            let t = k as f64 * dt;
            let angle = omega * t.min(stop);
            let goal = Se3::new(exp_so3(&(Vector3::z() * angle)) * start.rotation, start.translation);
            let rate = if t < stop + late { Vector3::z() * omega } else { Vector3::zeros() };
            let out = rr.step_with_rate(&model, &grasp.q_ref, &object, &goal, &rate, dt).unwrap();
            let w = Vector3::new(out.object_twist[3], out.object_twist[4], out.object_twist[5]);
            object.rotation = exp_so3(&(w * dt)) * object.rotation;
            let turned = log_so3(&(object.rotation * start.rotation.transpose())).z;
            if (t - stop).abs() < dt / 2.0 {
                at_stop = angle - turned;
            }
            peak = peak.max(turned - omega * stop);
        }
        peaks.push(peak);
        trailing.push(at_stop);
    }
    let analytic = omega / eta * (1.0 - (-eta * late).exp());
    assert!((peaks[0] - analytic).abs() < 0.05 * analytic, "overshoot {} rad, analytic {analytic}", peaks[0]);
    let balance = omega / (eta + omega / band);
    assert!(
        peaks[1] < 1.05 * balance,
        "with the lead band the object passes the stop by {} rad (balance {balance})",
        peaks[1]
    );
    assert!((trailing[0] - trailing[1]).abs() < 1e-9, "the ramp is followed differently: {trailing:?}");
}
