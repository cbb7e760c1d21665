mod common;

use nalgebra::{Vector3, Vector6};
use telehand_controller::{
    ContactState, FingerChain, Grasp, GraspForceConfig, GraspForceMethod, GraspForceSolver, GraspForceStatus,
    ObjectModel, ObjectShape, min_norm_contact_forces,
};
use telehand_kinematics::spatial::so3::skew;
use telehand_kinematics::{Data, Model, frames_forward_kinematics};

fn contacts(model: &Model, grasp: &Grasp) -> Vec<ContactState> {
    let mut data = Data::new(model);
    frames_forward_kinematics(model, &mut data, &grasp.q_ref).unwrap();
    let mut buf = nalgebra::DMatrix::zeros(6, 4);
    grasp
        .contacts
        .iter()
        .map(|c| {
            let chain = FingerChain::new(model, c.finger).unwrap();
            ContactState {
                finger: c.finger,
                point: grasp.reference_pose.transform_point(&c.point),
                normal: grasp.reference_pose.rotation * c.normal,
                jacobian: chain.tip_jacobian(model, &data, &mut buf).unwrap(),
                torque_limit: chain.effort.map(|e| 0.5 * e),
            }
        })
        .collect()
}

/// The objects the solver tests grasp, and their (μ, mass kg).
const SHAPES: [ObjectShape; 3] = [
    ObjectShape::Cube { side: 0.05 },
    ObjectShape::Cylinder { radius: 0.03, height: 0.08 },
    ObjectShape::Sphere { radius: 0.025 },
];
const FRICTION_MASS: [(f64, f64); 3] = [(0.4, 0.1), (0.9, 0.05), (0.6, 0.2)];

fn weight(grasp: &Grasp) -> Vector6<f64> {
    let z = Vector3::zeros();
    grasp.object.external_wrench(&Vector3::new(0.0, 0.0, -9.81), &grasp.reference_pose.rotation, &z, &z, &z)
}

fn check(grasp: &Grasp, cs: &[ContactState], f: &[Vector3<f64>], w: &Vector6<f64>, mu: f64, fmin: f64) {
    let o = grasp.reference_pose.translation;
    let mut gf = Vector6::zeros();
    for (c, fi) in cs.iter().zip(f) {
        let m = skew(&(c.point - o)) * fi;
        gf += Vector6::new(fi.x, fi.y, fi.z, m.x, m.y, m.z);
        let n_in = -c.normal;
        let fn_ = fi.dot(&n_in);
        let ft = (fi - n_in * fn_).norm();
        assert!(ft <= mu * fn_ + 1e-6, "cone: {ft} > {mu} * {fn_}");
        assert!(fn_ >= fmin - 1e-6, "normal {fn_} < {fmin}");
        let tau = c.jacobian.transpose() * fi;
        for j in 0..4 {
            assert!(tau[j].abs() <= c.torque_limit[j] + 1e-6, "torque {} > {}", tau[j], c.torque_limit[j]);
        }
    }
    assert!((gf + w).norm() < 1e-6, "G f + W = {:?}", gf + w);
}

#[test]
fn socp_satisfies_wrench_and_cones_for_every_shape() {
    let model = common::model();
    for shape in SHAPES {
        for (mu, mass) in FRICTION_MASS {
            let grasp = Grasp::tripod(&model, ObjectModel::new(shape, mass, mu)).unwrap();
            let cs = contacts(&model, &grasp);
            let fingers: Vec<_> = grasp.fingers().collect();
            let mut solver = GraspForceSolver::new(&fingers, GraspForceConfig::default()).unwrap();
            for extra in [Vector6::zeros(), Vector6::new(0.1, -0.2, 0.0, 0.002, 0.0, -0.003)] {
                let w = weight(&grasp) + extra;
                let out = solver.solve(&grasp.reference_pose.translation, &cs, mu, 0.5, &w).clone();
                assert!(out.status.is_ok(), "{shape:?} mu {mu}: {:?}", out.status);
                check(&grasp, &cs, &out.forces, &w, mu, 0.5);
                // Decomposition: f = pinv(G)(−W) + internal, G · internal = 0.
                let mut eq = vec![Vector3::zeros(); cs.len()];
                let pts: Vec<_> = cs.iter().map(|c| c.point).collect();
                min_norm_contact_forces(&grasp.reference_pose.translation, &pts, &w, &mut eq);
                let o = grasp.reference_pose.translation;
                let mut g_int = Vector6::zeros();
                for i in 0..cs.len() {
                    assert!((out.equilibrium[i] - eq[i]).norm() < 1e-9);
                    assert!((out.equilibrium[i] + out.internal[i] - out.forces[i]).norm() < 1e-12);
                    let m = skew(&(cs[i].point - o)) * out.internal[i];
                    g_int += Vector6::new(out.internal[i].x, out.internal[i].y, out.internal[i].z, m.x, m.y, m.z);
                }
                assert!(g_int.norm() < 1e-6, "internal forces are not in N(G): {g_int:?}");
            }
        }
    }
}

/// clarabel at the default tolerance (1e-6, no iterative refinement, no
/// equilibration) lands on the optimum a tight solve (1e-10) finds: same
/// forces to 1e-4 N, same objective to 1e-5 N².
#[test]
fn default_tolerance_matches_a_tight_solve() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let cs = contacts(&model, &grasp);
    let fingers: Vec<_> = grasp.fingers().collect();
    let clarabel = GraspForceConfig { method: GraspForceMethod::Clarabel, ..Default::default() };
    let mut fast = GraspForceSolver::new(&fingers, clarabel.clone()).unwrap();
    let mut tight =
        GraspForceSolver::new(&fingers, GraspForceConfig { tolerance: 1e-10, max_iterations: 200, ..clarabel })
            .unwrap();
    for k in 0..5 {
        let w = weight(&grasp) + Vector6::new(0.0, 0.04 * k as f64, 0.0, -0.001 * k as f64, 0.0, 0.0005 * k as f64);
        let a = fast.solve(&grasp.reference_pose.translation, &cs, 0.6, 0.5, &w).clone();
        let b = tight.solve(&grasp.reference_pose.translation, &cs, 0.6, 0.5, &w).clone();
        assert!(a.status.is_ok() && b.status.is_ok());
        let obj = |f: &[Vector3<f64>]| f.iter().map(|x| x.norm_squared()).sum::<f64>();
        assert!((obj(&a.forces) - obj(&b.forces)).abs() < 1e-5);
        for (x, y) in a.forces.iter().zip(&b.forces) {
            assert!((x - y).norm() < 1e-4, "{x:?} vs {y:?}");
        }
        check(&grasp, &cs, &a.forces, &w, 0.6, 0.5);
    }
}

/// The barrier fast path (three contacts, null space of G) finds clarabel's
/// optimum: over every shape, friction, mass and a sequence of drifting
/// contacts and wrenches (the warm start carried from solve to solve), the
/// forces agree with a tight clarabel solve to 1e-4 N and satisfy every
/// constraint; it falls back to clarabel only where it must.
#[test]
fn barrier_matches_clarabel() {
    let model = common::model();
    let clarabel = |tol| GraspForceConfig {
        method: GraspForceMethod::Clarabel,
        tolerance: tol,
        max_iterations: 200,
        ..Default::default()
    };
    let mut used_barrier = 0;
    let mut solves = 0;
    for shape in SHAPES {
        for (mu, mass) in FRICTION_MASS {
            let grasp = Grasp::tripod(&model, ObjectModel::new(shape, mass, mu)).unwrap();
            let base = contacts(&model, &grasp);
            let fingers: Vec<_> = grasp.fingers().collect();
            let mut fast = GraspForceSolver::new(&fingers, GraspForceConfig::default()).unwrap();
            let mut reference = GraspForceSolver::new(&fingers, clarabel(1e-10)).unwrap();
            for k in 0..12 {
                let s = k as f64;
                let mut cs = base.clone();
                for (i, c) in cs.iter_mut().enumerate() {
                    // contacts drift a few millimetres and their normals tilt, as the object turns
                    c.point +=
                        Vector3::new(0.001 * (s * 0.7 + i as f64).sin(), 0.002 * (s * 0.3).cos(), -0.001 * s * 0.1);
                    c.normal =
                        (c.normal + Vector3::new(0.02 * (s + i as f64).sin(), 0.0, 0.02 * (s * 0.5).cos())).normalize();
                }
                let w = weight(&grasp)
                    + Vector6::new(0.02 * s.sin(), -0.03 * s.cos(), 0.01 * s, 0.001 * s.cos(), 0.0, -0.0005 * s);
                let o = grasp.reference_pose.translation;
                let a = fast.solve(&o, &cs, mu, 0.5, &w).clone();
                let b = reference.solve(&o, &cs, mu, 0.5, &w).clone();
                assert_eq!(a.status.is_ok(), b.status.is_ok(), "{shape:?} {k}: {:?} vs {:?}", a.status, b.status);
                if !b.status.is_ok() {
                    continue;
                }
                solves += 1;
                used_barrier += (a.method == GraspForceMethod::Barrier) as u32;
                check(&grasp, &cs, &a.forces, &w, mu, 0.5);
                for (x, y) in a.forces.iter().zip(&b.forces) {
                    assert!((x - y).norm() < 1e-4, "{shape:?} mu {mu} step {k}: {x:?} vs {y:?} ({:?})", a.method);
                }
            }
        }
    }
    assert!(solves > 50, "{solves}");
    assert!(used_barrier as f64 > 0.9 * solves as f64, "barrier {used_barrier} of {solves}");
}

#[test]
fn rebuilding_and_updating_agree() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let cs = contacts(&model, &grasp);
    let fingers: Vec<_> = grasp.fingers().collect();
    let clarabel = GraspForceConfig { method: GraspForceMethod::Clarabel, ..Default::default() };
    let mut upd = GraspForceSolver::new(&fingers, clarabel.clone()).unwrap();
    let mut reb = GraspForceSolver::new(&fingers, GraspForceConfig { rebuild_each_solve: true, ..clarabel }).unwrap();
    for k in 0..5 {
        let w = weight(&grasp) + Vector6::new(0.05 * k as f64, 0.0, -0.02 * k as f64, 0.0, 0.001 * k as f64, 0.0);
        let a = upd.solve(&grasp.reference_pose.translation, &cs, 0.6, 0.3 + 0.1 * k as f64, &w).forces.clone();
        let b = reb.solve(&grasp.reference_pose.translation, &cs, 0.6, 0.3 + 0.1 * k as f64, &w).forces.clone();
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).norm() < 1e-5, "{x:?} vs {y:?}");
        }
    }
}

#[test]
fn infeasible_grasp_keeps_last_feasible_solution() {
    let model = common::model();
    let grasp = common::sphere_grasp(&model);
    let cs = contacts(&model, &grasp);
    let fingers: Vec<_> = grasp.fingers().collect();
    let mut solver = GraspForceSolver::new(&fingers, GraspForceConfig::default()).unwrap();
    let o = grasp.reference_pose.translation;
    let w = weight(&grasp);
    let good = solver.solve(&o, &cs, 0.6, 0.5, &w).clone();
    assert!(good.status.is_ok());
    // μ tiny: friction cannot carry the weight.
    let bad = solver.solve(&o, &cs, 1e-4, 0.5, &w).clone();
    assert_eq!(bad.status, GraspForceStatus::Infeasible);
    assert!(bad.stale);
    assert_eq!(bad.forces, good.forces);
    assert!(bad.forces.iter().all(|f| f.iter().all(|x| x.is_finite())));
    // A huge wrench: beyond the torque limits.
    let huge = w + Vector6::new(0.0, 0.0, -500.0, 0.0, 0.0, 0.0);
    let bad = solver.solve(&o, &cs, 0.6, 0.5, &huge).clone();
    assert_eq!(bad.status, GraspForceStatus::Infeasible);
    assert_eq!(bad.forces, good.forces);
    // NaN input: a clear status, nothing changes, no NaN.
    let nan = Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
    let bad = solver.solve(&o, &cs, 0.6, 0.5, &nan).clone();
    assert_eq!(bad.status, GraspForceStatus::SolverError);
    assert_eq!(bad.forces, good.forces);
    // Recovers on a feasible problem.
    assert!(solver.solve(&o, &cs, 0.6, 0.5, &w).status.is_ok());
    // Infeasible before any feasible solve: zeros.
    let mut fresh = GraspForceSolver::new(&fingers, GraspForceConfig::default()).unwrap();
    let out = fresh.solve(&o, &cs, 1e-4, 0.5, &w);
    assert_eq!(out.status, GraspForceStatus::Infeasible);
    assert!(out.forces.iter().all(|f| *f == Vector3::zeros()));
}
