//! Per-prediction time (push one sample + predict one lookahead) of every
//! predictor, batch 1, one thread. The learned models run their full
//! forward pass on each call (every push invalidates the cached output).
//! The attention-CNN runs once per kernel this CPU has (`AttentionCnn::
//! kernel`): the default (the widest), then each narrower one, in one run.
//!
//! `three_axes`: what the daemon's master does per glove sample, push θ of
//! the three axes and predict all three: the shipped three-channel models
//! (one forward pass) against the per-axis models of `models/per-axis/` in
//! `AxisPredictors` (three passes), in the same run.
//!
//!     cargo bench -p telehand-predictor --bench predict
//!
//! PyTorch eager on the same models: `python -m telehand_train.bench_torch`.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use telehand_predictor::{
    AttentionCnn, AxisPredictors, ConstantVelocity, Hold, IntentPredictor, Kalman, Lstm, Predictor,
    load_intent_predictor,
};

fn three_axes(c: &mut Criterion) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut all: Vec<(String, Box<dyn IntentPredictor>)> = Vec::new();
    for kernel in ["default", "avx2-fma-shipped-shape", "generic"] {
        let one = AttentionCnn::from_file(dir.join("attention_cnn.safetensors")).unwrap();
        let per_axis = AttentionCnn::from_file(dir.join("per-axis/attention_cnn.safetensors")).unwrap();
        let (mut a, mut b) = (one, per_axis);
        if kernel != "default" && !(a.use_kernel(kernel) && b.use_kernel(kernel)) {
            continue;
        }
        let k = a.kernel();
        if all.iter().any(|(l, _)| l.starts_with(&format!("attention-cnn/{k}/"))) {
            continue; // the default is one of the named kernels
        }
        all.push((format!("attention-cnn/{k}/one-pass-3-channels"), Box::new(a)));
        all.push((format!("attention-cnn/{k}/three-passes-per-axis"), Box::new(AxisPredictors::replicate(b))));
    }
    for (label, file) in [("lstm/one-pass-3-channels", "lstm"), ("lstm/three-passes-per-axis", "per-axis/lstm")] {
        all.push((label.into(), load_intent_predictor(dir.join(format!("{file}.safetensors"))).unwrap()));
    }
    let mut g = c.benchmark_group("three_axes");
    for (label, mut p) in all {
        let at = |i: u64| {
            let t = i as f64 * 0.05;
            [t.sin(), 0.5 * t.cos(), 0.01 * t]
        };
        for i in 0..64u64 {
            p.push(i, at(i)).unwrap();
        }
        let mut i = 64u64;
        g.bench_function(label, |b| {
            b.iter(|| {
                i += 1;
                p.push(i, black_box(at(i))).unwrap();
                black_box(p.predict(black_box(10)))
            })
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/per-axis");
    let all: Vec<Box<dyn Predictor>> = vec![
        Box::new(AttentionCnn::from_file(dir.join("attention_cnn.safetensors")).unwrap()),
        Box::new(Lstm::from_file(dir.join("lstm.safetensors")).unwrap()),
        Box::new(ConstantVelocity::new(2, 20).unwrap()),
        Box::new(Kalman::default()),
        Box::new(Hold::default()),
    ];
    let mut g = c.benchmark_group("push_predict");
    for kernel in ["avx2-fma-shipped-shape", "generic"] {
        let mut m = AttentionCnn::from_file(dir.join("attention_cnn.safetensors")).unwrap();
        if !m.use_kernel(kernel) {
            continue;
        }
        for i in 0..64u64 {
            Predictor::push(&mut m, i, (i as f64 * 0.05).sin()).unwrap();
        }
        let mut i = 64u64;
        g.bench_function(format!("attention-cnn/{kernel}"), |b| {
            b.iter(|| {
                i += 1;
                Predictor::push(&mut m, i, black_box((i as f64 * 0.05).sin())).unwrap();
                black_box(Predictor::predict(&mut m, black_box(10)))
            })
        });
    }
    for mut p in all {
        for i in 0..64u64 {
            p.push(i, (i as f64 * 0.05).sin()).unwrap();
        }
        let mut i = 64u64;
        g.bench_function(p.name(), |b| {
            b.iter(|| {
                i += 1;
                p.push(i, black_box((i as f64 * 0.05).sin())).unwrap();
                black_box(p.predict(black_box(10)))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, three_axes);
criterion_main!(benches);
