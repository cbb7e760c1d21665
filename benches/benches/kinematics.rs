//! Kinematics and dynamics of the 16-joint Allegro hand, the calls the
//! control loops make. Compare with Pinocchio through
//! `scripts/bench_pinocchio.sh` on the same machine (BENCHMARKS.md).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use std::hint::black_box;
use telehand_kinematics::forward_kinematics;
use telehand_kinematics::prelude::*;

fn allegro() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../urdf/allegro_hand_right.urdf")).unwrap()
}

fn bench(c: &mut Criterion) {
    let model = allegro();
    let mut data = Data::new(&model);
    let q = model.neutral_mid_range();
    let v: Vec<f64> = (0..model.nv).map(|i| 0.1 * i as f64 - 0.5).collect();
    let a: Vec<f64> = (0..model.nv).map(|i| 0.3 - 0.05 * i as f64).collect();
    let tips: Vec<FrameId> =
        ["index_tip", "middle_tip", "ring_tip", "thumb_tip"].iter().map(|t| model.frame_id(t).unwrap()).collect();
    let mut j = DMatrix::zeros(24, model.nv);

    let mut g = c.benchmark_group("allegro");
    g.bench_function("fk_all_frames", |b| {
        b.iter(|| frames_forward_kinematics(&model, &mut data, black_box(&q)).unwrap())
    });
    g.bench_function("fk_joints", |b| b.iter(|| forward_kinematics(&model, &mut data, black_box(&q)).unwrap()));
    g.bench_function("fk_plus_4_tip_jacobians", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut data, black_box(&q)).unwrap();
            for (k, &tip) in tips.iter().enumerate() {
                frame_jacobian(&model, &data, tip, ReferenceFrame::LocalWorldAligned, j.rows_mut(6 * k, 6)).unwrap();
            }
        })
    });
    g.bench_function("rnea", |b| b.iter(|| rnea(&model, &mut data, black_box(&q), &v, &a).unwrap()[0]));
    g.bench_function("crba", |b| b.iter(|| crba(&model, &mut data, black_box(&q)).unwrap()[(0, 0)]));
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| forward_dynamics(&model, &mut data, black_box(&q), &v, &a).unwrap()[0])
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
