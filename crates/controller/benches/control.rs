//! One step of each loop for the 16-joint Allegro hand holding a sphere.
//!
//! `cargo bench -p telehand-controller --bench control`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, Vector3};
use telehand_controller::{
    ContactState, ControllerConfig, FingerChain, Grasp, GraspForceConfig, GraspForceMethod, GraspForceSolver,
    HandController, HandPlant, Impedance, ImpedanceConfig, ObjectModel, ObjectShape, PlantConfig, ResolvedRate,
    ResolvedRateConfig, min_norm_contact_forces,
};
use telehand_kinematics::spatial::{Se3, so3::exp_so3};
use telehand_kinematics::{Data, Model, frames_forward_kinematics};

fn setup() -> (Model, Grasp) {
    let model =
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf")).unwrap();
    let grasp = Grasp::tripod(&model, ObjectModel::new(ObjectShape::Sphere { radius: 0.035 }, 0.1, 0.6)).unwrap();
    (model, grasp)
}

fn bench(c: &mut Criterion) {
    let (model, grasp) = setup();
    let object = grasp.reference_pose;
    let goal = Se3::new(exp_so3(&Vector3::new(0.0, 0.0, 0.3)) * object.rotation, object.translation);
    let q = grasp.q_ref.clone();
    let zeros = vec![0.0; model.nv];

    let mut rr = ResolvedRate::new(&model, &grasp, ResolvedRateConfig::default()).unwrap();
    c.bench_function("resolved_rate_step", |b| {
        b.iter(|| {
            rr.reset(&q).unwrap();
            black_box(rr.step(&model, black_box(&q), &object, &goal, 0.05).unwrap().qd_des[0])
        })
    });

    let mut imp = Impedance::new(&model, ImpedanceConfig::default()).unwrap();
    let mut q_des = q.clone();
    q_des[1] += 0.01;
    let forces: Vec<_> = grasp.fingers().map(|f| (f, Vector3::new(0.1, 0.2, -0.5))).collect();
    c.bench_function("impedance_step", |b| {
        b.iter(|| black_box(imp.step(&model, &q, &zeros, &q_des, &zeros, &zeros, &forces).unwrap()[0]))
    });

    // Grasp-force inputs at the reference grasp.
    let mut data = Data::new(&model);
    frames_forward_kinematics(&model, &mut data, &q).unwrap();
    let mut buf = DMatrix::zeros(6, 4);
    let cs: Vec<ContactState> = grasp
        .contacts
        .iter()
        .map(|ct| {
            let chain = FingerChain::new(&model, ct.finger).unwrap();
            ContactState {
                finger: ct.finger,
                point: object.transform_point(&ct.point),
                normal: object.rotation * ct.normal,
                jacobian: chain.tip_jacobian(&model, &data, &mut buf).unwrap(),
                torque_limit: chain.effort.map(|e| 0.5 * e),
            }
        })
        .collect();
    let z = Vector3::zeros();
    let w = grasp.object.external_wrench(&model.gravity, &object.rotation, &z, &z, &z);
    let fingers: Vec<_> = grasp.fingers().collect();
    // the default: the tripod barrier solver (warm-started from the last solve)
    let mut barrier = GraspForceSolver::new(&fingers, GraspForceConfig::default()).unwrap();
    barrier.solve(&object.translation, &cs, 0.6, 0.5, &w);
    assert_eq!(barrier.forces().method, GraspForceMethod::Barrier);
    c.bench_function("socp_solve_barrier", |b| {
        b.iter(|| black_box(barrier.solve(&object.translation, &cs, 0.6, 0.5, &w).forces[0]))
    });
    // the wrench changing every call (a 0.05 N, 2 mN·m swing), as the object accelerates
    let w2 = w + nalgebra::Vector6::new(0.05, -0.05, 0.0, 0.002, 0.0, -0.002);
    let mut flip = false;
    c.bench_function("socp_solve_barrier_changing_wrench", |b| {
        b.iter(|| {
            flip = !flip;
            black_box(barrier.solve(&object.translation, &cs, 0.6, 0.5, if flip { &w2 } else { &w }).forces[0])
        })
    });
    let clarabel = GraspForceConfig { method: GraspForceMethod::Clarabel, ..Default::default() };
    let mut socp = GraspForceSolver::new(&fingers, clarabel.clone()).unwrap();
    socp.solve(&object.translation, &cs, 0.6, 0.5, &w);
    c.bench_function("socp_solve_update", |b| {
        b.iter(|| black_box(socp.solve(&object.translation, &cs, 0.6, 0.5, &w).forces[0]))
    });
    let mut socp_rebuild =
        GraspForceSolver::new(&fingers, GraspForceConfig { rebuild_each_solve: true, ..clarabel }).unwrap();
    c.bench_function("socp_solve_rebuild", |b| {
        b.iter(|| black_box(socp_rebuild.solve(&object.translation, &cs, 0.6, 0.5, &w).forces[0]))
    });
    let points: Vec<_> = cs.iter().map(|c| c.point).collect();
    let mut out = vec![Vector3::zeros(); points.len()];
    c.bench_function("pinv_g_w", |b| {
        b.iter(|| {
            min_norm_contact_forces(&object.translation, black_box(&points), &w, &mut out);
            black_box(out[0])
        })
    });

    let mut plant = HandPlant::with_grasp(model.clone(), &grasp, PlantConfig::default()).unwrap();
    let tau = imp.step(&model, &q, &zeros, &q, &zeros, &zeros, &[]).unwrap().to_vec();
    c.bench_function("plant_1ms", |b| {
        b.iter(|| {
            plant.set_state(&q, &zeros).unwrap();
            plant.step(black_box(&tau), 1e-3).unwrap();
            black_box(plant.q()[0])
        })
    });

    // The whole controller tick as the daemon runs it (RR + SOCP + impedance).
    let mut ctrl = HandController::new(model.clone(), grasp.clone(), ControllerConfig::default()).unwrap();
    let mut t = 0.0;
    c.bench_function("controller_rr_tick_with_socp", |b| {
        b.iter(|| {
            t += 0.05;
            ctrl.set_goal(&goal, t);
            black_box(ctrl.resolved_rate_step(t, &q, &object).unwrap().qd_des[0])
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
