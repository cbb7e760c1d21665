//! Rust inference equals PyTorch's forward pass on the golden vectors
//! (`models/golden_*.json`, written by `python -m telehand_train.export`).

use std::path::PathBuf;

use telehand_predictor::{AttentionCnn, Lstm, Predictor};

const TOL: f64 = 1e-5;

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

struct Golden {
    windows: Vec<Vec<f64>>,
    predictions: Vec<Vec<f64>>,
}

fn golden(name: &str) -> Golden {
    let text = std::fs::read_to_string(models().join(name)).expect("golden file");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let rows = |k: &str| -> Vec<Vec<f64>> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
            .collect()
    };
    Golden { windows: rows("windows"), predictions: rows("predictions") }
}

fn check(forward: &mut dyn FnMut(&[f64], &mut [f64]), g: &Golden) -> f64 {
    let mut worst = 0.0f64;
    for (w, p) in g.windows.iter().zip(&g.predictions) {
        let mut out = vec![0.0; p.len()];
        forward(w, &mut out);
        for (a, b) in out.iter().zip(p) {
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

/// The hand-vectorised kernels, widest first.
const FIXED_KERNELS: [&str; 2] = ["avx512-shipped-shape", "avx2-fma-shipped-shape"];

/// The shipped model with `kernel` selected, or `None` where this CPU lacks it.
fn shipped_with(kernel: &str) -> Option<AttentionCnn> {
    let mut m = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    m.use_kernel(kernel).then_some(m)
}

#[test]
fn attention_cnn_matches_pytorch() {
    let g = golden("golden_attention_cnn.json");
    assert!(g.windows.len() >= 8);
    for kernel in FIXED_KERNELS.into_iter().chain(["generic"]) {
        let Some(mut m) = shipped_with(kernel) else {
            println!("{kernel}: not on this CPU");
            continue;
        };
        assert_eq!(m.kernel(), kernel);
        let worst = check(&mut |w, o| m.forward(w, o), &g);
        println!("{kernel}: max |rust - torch| = {worst:e}");
        assert!(worst < TOL, "{kernel}: max |rust - torch| = {worst:e}");
    }
}

/// The shipped model runs the widest hand-vectorised pass the CPU has (so
/// the default is what the test above checked), and every such pass agrees
/// with the generic code to float rounding on windows far from the golden ones.
#[test]
fn attention_cnn_shipped_kernels_match_generic() {
    let m = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    #[cfg(target_arch = "x86_64")]
    {
        let expected = if std::arch::is_x86_feature_detected!("avx512f") {
            "avx512-shipped-shape"
        } else if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            "avx2-fma-shipped-shape"
        } else {
            "generic"
        };
        assert_eq!(m.kernel(), expected);
    }
    for kernel in FIXED_KERNELS {
        let Some(mut m) = shipped_with(kernel) else { continue };
        let (mut a, mut b) = (vec![0.0; 20], vec![0.0; 20]);
        let mut worst = 0.0f64;
        for case in 0..200u32 {
            let amp = [0.01, 0.3, 2.0, 40.0][case as usize % 4];
            let w: Vec<f64> = (0..20)
                .map(|i| {
                    1.7 * case as f64
                        + amp * ((i as f64 * (0.13 + 0.01 * case as f64)).sin() + 0.3 * ((i * i) as f64).cos())
                })
                .collect();
            m.forward(&w, &mut a);
            m.forward_generic(&w, &mut b);
            for (x, y) in a.iter().zip(&b) {
                worst = worst.max((x - y).abs() / (1.0 + y.abs()));
            }
        }
        println!("{kernel}: max |shipped - generic| / (1 + |generic|) = {worst:e}");
        assert!(worst < 1e-5, "{kernel}: max |shipped - generic| / (1 + |generic|) = {worst:e}");
    }
}

/// Clones share the hand-vectorised weights but not their state: two
/// clones fed different signals predict what separately loaded models do.
#[test]
fn clones_keep_their_own_state() {
    let m = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    let (mut a, mut b) = (m.clone(), m);
    let mut fresh_b = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    for i in 0..40u64 {
        let t = i as f64 * 0.05;
        a.push(i, t.sin()).unwrap();
        b.push(i, 2.0 * t.cos()).unwrap();
        fresh_b.push(i, 2.0 * t.cos()).unwrap();
        // interleaved forward passes: a's activations must not leak into b's
        let (pa, pb, pf) = (a.predict(10), b.predict(10), fresh_b.predict(10));
        assert_eq!(pb, pf, "sample {i}");
        assert_eq!(pa.is_some(), pb.is_some());
        if let (Some(pa), Some(pb)) = (pa, pb) {
            assert!((pa - pb).abs() > 1e-3, "different signals, different predictions ({pa} {pb})");
        }
    }
}

/// A kernel name that does not exist, or `generic` once dropped, changes
/// nothing it should not.
#[test]
fn use_kernel_refuses_unknown_names() {
    let mut m = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    let before = m.kernel();
    assert!(!m.use_kernel("avx1024"));
    assert_eq!(m.kernel(), before);
    assert!(m.use_kernel("generic"));
    assert_eq!(m.kernel(), "generic");
    assert!(!m.use_kernel("avx2-fma-shipped-shape"), "the fixed pass is gone once generic was chosen");
}

#[test]
fn lstm_matches_pytorch() {
    let g = golden("golden_lstm.json");
    let mut m = Lstm::from_file(models().join("lstm.safetensors")).unwrap();
    let worst = check(&mut |w, o| m.forward(w, o), &g);
    println!("max |rust - torch| = {worst:e}");
    assert!(worst < TOL, "max |rust - torch| = {worst:e}");
}

/// The streaming path (push + predict) gives the same numbers as `forward`.
#[test]
fn streaming_equals_forward() {
    let g = golden("golden_attention_cnn.json");
    let mut m = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
    for (w, p) in g.windows.iter().zip(&g.predictions).take(4) {
        m.reset();
        for (i, &x) in w.iter().enumerate() {
            m.push(i as u64, x).unwrap();
        }
        for k in 1..=p.len() {
            assert!((m.predict(k).unwrap() - p[k - 1]).abs() < TOL);
        }
    }
}
