//! One in-process pipeline step, glove sample to joint command: the
//! master's tick (synthetic glove sample, intent estimation, prediction on
//! three axes) and the slave applying the intent and running its 1 kHz tick
//! (controller and 1 ms of the Rust plant). No link, no processes. The
//! 20 Hz resolved-rate step (with its grasp-force SOCP) runs every 50th
//! tick, so the mean includes it amortised; the breakdown is separate.
//! Once with the default predictor (attention-CNN, one per axis), once
//! with constant velocity.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use teleopd::config::Config;
use teleopd::pipeline::{GloveInput, MasterStage, SlaveStage};

fn bench(c: &mut Criterion) {
    run(c, "attention-cnn");
    run(c, "constant-velocity");
}

fn run(c: &mut Criterion, predictor: &str) {
    // The default configuration (attention-CNN predictor), with the
    // lookahead fixed at the 5g figure: "auto" would predict nothing until
    // hand states come back, and none do in this bench.
    let mut config = Config::default();
    config.master.lookahead = toml::Value::Integer(8);
    config.master.predictor = predictor.into();
    let mut master = MasterStage::new(&config, GloveInput::Synthetic).unwrap();
    let mut slave = SlaveStage::new(&config).unwrap();
    let mut now: u64 = 1_000_000_000;
    // Warm up past the predictor's window.
    for _ in 0..100 {
        now += 10_000_000;
        if let Some((_, Some(i))) = master.tick(now).unwrap() {
            slave.on_intent(&i, now);
        }
        slave.tick(now).unwrap();
    }
    let mut g = c.benchmark_group(format!("pipeline/{predictor}"));
    g.bench_function("master_tick", |b| {
        b.iter(|| {
            now += 10_000_000;
            black_box(master.tick(now).unwrap())
        })
    });
    g.bench_function("glove_to_command", |b| {
        b.iter(|| {
            now += 1_000_000;
            if let Some((_, Some(i))) = master.tick(now).unwrap() {
                slave.on_intent(&i, now);
            }
            black_box(slave.tick(now).unwrap())
        })
    });
    g.bench_function("slave_tick", |b| {
        b.iter(|| {
            now += 1_000_000;
            black_box(slave.tick(now).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
