//! Property tests of the algorithms against their definitions: Jacobians
//! against finite differences of forward kinematics, the mass matrix
//! symmetric positive definite, RNEA at rest equal to gravity, forward and
//! inverse dynamics inverse to each other, exp/log round trips near π.

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};
use proptest::prelude::*;
use telehand_kinematics::prelude::*;
use telehand_kinematics::spatial::{exp_so3, log_so3};
use telehand_kinematics::update_frame_placements;

fn model(name: &str) -> Model {
    Model::from_urdf_file(format!("{}/../../urdf/{name}.urdf", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// A configuration strictly inside the limits from unit samples.
fn config(model: &Model, u: &[f64]) -> Vec<f64> {
    model.joints[1..]
        .iter()
        .zip(u)
        .map(|(j, &u)| {
            let (l, h) = (j.limits.lower, j.limits.upper);
            l + (h - l) * (0.05 + 0.9 * u)
        })
        .collect()
}

fn check_jacobians(model: &Model, q: &[f64]) {
    let mut data = Data::new(model);
    let h = 1e-6;
    frames_forward_kinematics(model, &mut data, q).unwrap();
    for (fid, frame) in model.frames.iter().enumerate() {
        let mut j = DMatrix::zeros(6, model.nv);
        frame_jacobian(model, &data, fid, ReferenceFrame::LocalWorldAligned, j.as_view_mut()).unwrap();
        let mut jl = DMatrix::zeros(6, model.nv);
        frame_jacobian(model, &data, fid, ReferenceFrame::Local, jl.as_view_mut()).unwrap();
        let mut jw = DMatrix::zeros(6, model.nv);
        frame_jacobian(model, &data, fid, ReferenceFrame::World, jw.as_view_mut()).unwrap();
        let base = data.omf[fid];
        for k in 0..model.nv {
            let mut qp = q.to_vec();
            qp[k] += h;
            let mut qm = q.to_vec();
            qm[k] -= h;
            let mut dp = Data::new(model);
            frames_forward_kinematics(model, &mut dp, &qp).unwrap();
            let mut dm = Data::new(model);
            frames_forward_kinematics(model, &mut dm, &qm).unwrap();
            let (p, m) = (dp.omf[fid], dm.omf[fid]);
            let dv = (p.translation - m.translation) / (2.0 * h);
            let dw = log_so3(&(p.rotation * m.rotation.transpose())) / (2.0 * h);
            let col = j.column(k);
            assert!((col.fixed_rows::<3>(0) - dv).amax() < 1e-7, "{} frame {} col {k}: linear", model.name, frame.name);
            assert!(
                (col.fixed_rows::<3>(3) - dw).amax() < 1e-7,
                "{} frame {} col {k}: angular",
                model.name,
                frame.name
            );
            // Local = rotate LWA into the frame's axes.
            let rt = base.rotation.transpose();
            assert!((jl.column(k).fixed_rows::<3>(0) - rt * dv).amax() < 1e-7);
            assert!((jl.column(k).fixed_rows::<3>(3) - rt * dw).amax() < 1e-7);
            // World linear part = velocity of the point at the world origin.
            let v_origin = dv - dw.cross(&base.translation);
            assert!((jw.column(k).fixed_rows::<3>(0) - v_origin).amax() < 1e-7);
        }
        // The chain Jacobian is the full one restricted to the chain.
        let support = model.chain_indices(fid);
        let mut jc = DMatrix::zeros(6, support.len());
        telehand_kinematics::frame_chain_jacobian(
            model,
            &data,
            fid,
            ReferenceFrame::LocalWorldAligned,
            jc.as_view_mut(),
        )
        .unwrap();
        for (c, &k) in support.iter().enumerate() {
            assert_eq!(jc.column(c), j.column(k));
        }
        for k in 0..model.nv {
            if !support.contains(&k) {
                assert!(j.column(k).iter().all(|&x| x == 0.0));
            }
        }
    }
}

fn check_dynamics(model: &Model, q: &[f64], v: &[f64], a: &[f64]) {
    let mut data = Data::new(model);
    let n = model.nv;
    let m = crba(model, &mut data, q).unwrap().clone();
    assert!((&m - m.transpose()).amax() < 1e-15, "M not symmetric");
    let eig = m.clone().symmetric_eigenvalues();
    assert!(eig.iter().all(|&e| e > 0.0), "M not positive definite: {eig}");
    // RNEA(q, 0, 0) = g(q), RNEA(q, v, 0) = nle, RNEA(q, 0, a) = M a + g.
    let zero = vec![0.0; n];
    let g = compute_generalized_gravity(model, &mut data, q).unwrap().clone();
    assert_eq!(rnea(model, &mut data, q, &zero, &zero).unwrap(), &g);
    let nle = nonlinear_effects(model, &mut data, q, v).unwrap().clone();
    assert_eq!(rnea(model, &mut data, q, v, &zero).unwrap(), &nle);
    let ma = &m * DVector::from_column_slice(a) + &g;
    assert!((rnea(model, &mut data, q, &zero, a).unwrap() - &ma).amax() < 1e-12);
    // Forward dynamics inverts inverse dynamics.
    let tau = rnea(model, &mut data, q, v, a).unwrap().clone();
    let ddq = forward_dynamics(model, &mut data, q, v, tau.as_slice()).unwrap();
    let scale = a.iter().fold(1.0f64, |s, x| s.max(x.abs()));
    assert!((ddq - DVector::from_column_slice(a)).amax() < 1e-8 * scale);
    // Kinetic energy ½ vᵀ M v equals the sum over bodies of ½ vᵢ·Iᵢvᵢ.
    rnea(model, &mut data, q, v, &zero).unwrap();
    let e_bodies: f64 =
        (1..model.njoints()).map(|i| 0.5 * data.v[i].dot(&model.inertias[i].mul_motion(&data.v[i]))).sum();
    let vv = DVector::from_column_slice(v);
    let e_m = 0.5 * (vv.transpose() * &m * &vv)[0];
    assert!((e_bodies - e_m).abs() < 1e-12 * (1.0 + e_m.abs()), "{e_bodies} vs {e_m}");
    update_frame_placements(model, &mut data);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn allegro_jacobians_are_derivatives_of_fk(u in proptest::collection::vec(0.0..1.0f64, 16)) {
        let m = model("allegro_hand_right");
        check_jacobians(&m, &config(&m, &u));
    }

    #[test]
    fn glove_jacobians_are_derivatives_of_fk(u in proptest::collection::vec(0.0..1.0f64, 11)) {
        let m = model("dexmo_glove_left");
        check_jacobians(&m, &config(&m, &u));
    }

    #[test]
    fn allegro_dynamics_identities(
        u in proptest::collection::vec(0.0..1.0f64, 16),
        v in proptest::collection::vec(-3.0..3.0f64, 16),
        a in proptest::collection::vec(-10.0..10.0f64, 16),
    ) {
        let m = model("allegro_hand_right");
        check_dynamics(&m, &config(&m, &u), &v, &a);
    }

    #[test]
    fn glove_dynamics_identities(
        u in proptest::collection::vec(0.0..1.0f64, 11),
        v in proptest::collection::vec(-3.0..3.0f64, 11),
        a in proptest::collection::vec(-10.0..10.0f64, 11),
    ) {
        let m = model("dexmo_glove_left");
        check_dynamics(&m, &config(&m, &u), &v, &a);
    }

    #[test]
    fn exp_log_round_trip_including_near_pi(
        axis in proptest::array::uniform3(-1.0..1.0f64),
        angle in prop_oneof![0.0..1e-6f64, 0.0..std::f64::consts::PI, (std::f64::consts::PI - 1e-6)..std::f64::consts::PI],
    ) {
        let a = Vector3::from(axis);
        prop_assume!(a.norm() > 1e-3);
        let w = a.normalize() * angle;
        let r = exp_so3(&w);
        // Agrees with nalgebra's own axis-angle rotation.
        let reference = Rotation3::from_axis_angle(&Unit::new_normalize(a), angle);
        prop_assert!((r - reference.matrix()).amax() < 1e-12);
        let back = exp_so3(&log_so3(&r));
        prop_assert!((back - r).amax() < 1e-9, "{} vs {}", back, r);
        prop_assert!((r.transpose() * r - Matrix3::identity()).amax() < 1e-12);
    }
}
