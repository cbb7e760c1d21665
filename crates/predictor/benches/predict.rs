//! Per-prediction time (push one sample + predict one lookahead) of every
//! predictor, batch 1, one thread. The learned models run their full
//! forward pass on each call (every push invalidates the cached output).
//! The attention-CNN runs once per kernel this CPU has (`AttentionCnn::
//! kernel`): the default (the widest), then each narrower one, in one run.
//!
//!     cargo bench -p telehand-predictor --bench predict
//!
//! PyTorch eager on the same models: `python -m telehand_train.bench_torch`.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use telehand_predictor::{AttentionCnn, ConstantVelocity, Hold, Kalman, Lstm, Predictor};

fn bench(c: &mut Criterion) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models");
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
            m.push(i, (i as f64 * 0.05).sin()).unwrap();
        }
        let mut i = 64u64;
        g.bench_function(format!("attention-cnn/{kernel}"), |b| {
            b.iter(|| {
                i += 1;
                m.push(i, black_box((i as f64 * 0.05).sin())).unwrap();
                black_box(m.predict(black_box(10)))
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

criterion_group!(benches, bench);
criterion_main!(benches);
