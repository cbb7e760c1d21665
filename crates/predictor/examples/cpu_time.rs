//! CPU time per prediction (push + predict), for machines whose cores are
//! shared: run under `perf stat -e task-clock` and divide by the count, or
//! read the printed wall figure on a quiet machine. Criterion
//! (`benches/predict.rs`) is the primary benchmark; this complements it.
//! One axis: the one-channel models of `models/per-axis/` (the shipped
//! three-axis models are timed by the bench's `three_axes` group).
//!
//!     perf stat -e task-clock cargo run -q -p telehand-predictor --release --example cpu_time -- attention-cnn 200000

use std::hint::black_box;
use std::time::Instant;

use telehand_predictor::{AttentionCnn, ConstantVelocity, Hold, Kalman, Lstm, Predictor};

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_else(|| "attention-cnn".into());
    let n: u64 = args.next().map_or(100_000, |s| s.parse().expect("a count"));
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/per-axis");
    if which == "attention-cnn-generic" {
        // The shape-generic kernels on the shipped model (what other shapes
        // and CPUs run): a sliding window through `forward_generic`.
        let mut m = AttentionCnn::from_file(dir.join("attention_cnn.safetensors")).unwrap();
        let mut window: Vec<f64> = (0..20).map(|i| (i as f64 * 0.05).sin()).collect();
        let mut out = vec![0.0; 20];
        let t0 = Instant::now();
        let mut acc = 0.0;
        for i in 64..64 + n {
            window.rotate_left(1);
            window[19] = black_box((i as f64 * 0.05).sin());
            m.forward_generic(&window, &mut out);
            acc += out[9];
        }
        let dt = t0.elapsed().as_secs_f64();
        println!("{which}: {n} predictions, wall {:.3} us/prediction (checksum {acc:.3})", dt / n as f64 * 1e6);
        return;
    }
    let mut p: Box<dyn Predictor> = match which.as_str() {
        "attention-cnn" => Box::new(AttentionCnn::from_file(dir.join("attention_cnn.safetensors")).unwrap()),
        "lstm" => Box::new(Lstm::from_file(dir.join("lstm.safetensors")).unwrap()),
        "constant-velocity" => Box::new(ConstantVelocity::new(8, 20).unwrap()),
        "kalman-ca" => Box::new(Kalman::default()),
        "hold" => Box::new(Hold::default()),
        other => panic!("unknown predictor {other}"),
    };
    for i in 0..64u64 {
        p.push(i, (i as f64 * 0.05).sin()).unwrap();
    }
    let t0 = Instant::now();
    let mut acc = 0.0;
    for i in 64..64 + n {
        p.push(i, black_box((i as f64 * 0.05).sin())).unwrap();
        acc += p.predict(black_box(10)).unwrap();
    }
    let dt = t0.elapsed().as_secs_f64();
    println!("{which}: {n} predictions, wall {:.3} us/prediction (checksum {acc:.3})", dt / n as f64 * 1e6);
}
