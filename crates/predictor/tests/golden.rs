//! Rust inference equals PyTorch's forward pass on the golden vectors
//! (`models/golden_*.json`, written by `python -m telehand_train.export`),
//! for the shipped three-axis models (`models/`, 3 channels, m = 40) and
//! the per-axis ones they replaced (`models/per-axis/`, 1 channel, m = 20),
//! on every kernel this CPU has.

use std::path::PathBuf;

use telehand_predictor::{AttentionCnn, IntentPredictor, Lstm, Predictor};

const TOL: f64 = 1e-5;

/// The model directories: (dir, channels, m).
const DIRS: [(&str, usize, usize); 2] = [("models", 3, 40), ("models/per-axis", 1, 20)];

fn dir(d: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(d)
}

/// Windows and predictions, each flattened (`[t * C + c]`, `[(k - 1) * C + c]`).
struct Golden {
    channels: usize,
    windows: Vec<Vec<f64>>,
    predictions: Vec<Vec<f64>>,
}

fn flatten(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Array(a) => a.iter().for_each(|x| flatten(x, out)),
        x => out.push(x.as_f64().expect("a number")),
    }
}

fn golden(d: &str, name: &str) -> Golden {
    let text = std::fs::read_to_string(dir(d).join(name)).expect("golden file");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let rows = |k: &str| -> Vec<Vec<f64>> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let mut out = Vec::new();
                flatten(r, &mut out);
                out
            })
            .collect()
    };
    let channels = v.get("channels").and_then(|c| c.as_u64()).unwrap_or(1) as usize;
    Golden { channels, windows: rows("windows"), predictions: rows("predictions") }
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

fn cnn(d: &str) -> AttentionCnn {
    AttentionCnn::from_file(dir(d).join("attention_cnn.safetensors")).unwrap()
}

/// The model in `d` with `kernel` selected, or `None` where this CPU lacks it.
fn shipped_with(d: &str, kernel: &str) -> Option<AttentionCnn> {
    let mut m = cnn(d);
    m.use_kernel(kernel).then_some(m)
}

#[test]
fn attention_cnn_matches_pytorch() {
    for (d, channels, m_out) in DIRS {
        let g = golden(d, "golden_attention_cnn.json");
        assert!(g.windows.len() >= 8);
        assert_eq!(g.channels, channels, "{d}");
        assert_eq!(g.predictions[0].len(), m_out * channels, "{d}");
        for kernel in FIXED_KERNELS.into_iter().chain(["generic"]) {
            let Some(mut m) = shipped_with(d, kernel) else {
                println!("{d} {kernel}: not on this CPU");
                continue;
            };
            assert_eq!((m.kernel(), m.channels()), (kernel, channels));
            let worst = check(&mut |w, o| m.forward(w, o), &g);
            println!("{d} {kernel}: max |rust - torch| = {worst:e}");
            assert!(worst < TOL, "{d} {kernel}: max |rust - torch| = {worst:e}");
        }
    }
}

/// Both shipped shapes run the widest hand-vectorised pass the CPU has (so
/// the default is what the test above checked), and every such pass agrees
/// with the generic code to float rounding on windows far from the golden ones.
#[test]
fn attention_cnn_shipped_kernels_match_generic() {
    for (d, c, m_out) in DIRS {
        let m = cnn(d);
        #[cfg(target_arch = "x86_64")]
        {
            let expected = if std::arch::is_x86_feature_detected!("avx512f") {
                "avx512-shipped-shape"
            } else if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                "avx2-fma-shipped-shape"
            } else {
                "generic"
            };
            assert_eq!(m.kernel(), expected, "{d}");
        }
        drop(m);
        for kernel in FIXED_KERNELS {
            let Some(mut m) = shipped_with(d, kernel) else { continue };
            let (mut a, mut b) = (vec![0.0; m_out * c], vec![0.0; m_out * c]);
            let mut worst = 0.0f64;
            for case in 0..200u32 {
                let amp = [0.01, 0.3, 2.0, 40.0][case as usize % 4];
                let w: Vec<f64> = (0..20 * c)
                    .map(|n| {
                        let (i, ch) = ((n / c) as f64, (n % c) as f64);
                        1.7 * case as f64 - ch
                            + amp * ((i * (0.13 + 0.01 * case as f64) + ch).sin() + 0.3 * (i * i + ch).cos())
                    })
                    .collect();
                m.forward(&w, &mut a);
                m.forward_generic(&w, &mut b);
                for (x, y) in a.iter().zip(&b) {
                    worst = worst.max((x - y).abs() / (1.0 + y.abs()));
                }
            }
            println!("{d} {kernel}: max |shipped - generic| / (1 + |generic|) = {worst:e}");
            assert!(worst < 1e-5, "{d} {kernel}: max |shipped - generic| / (1 + |generic|) = {worst:e}");
        }
    }
}

/// Clones share the hand-vectorised weights but not their state: two
/// clones fed different signals predict what separately loaded models do.
#[test]
fn clones_keep_their_own_state() {
    let m = cnn("models/per-axis");
    let (mut a, mut b): (Box<dyn Predictor>, Box<dyn Predictor>) = (Box::new(m.clone()), Box::new(m));
    let mut fresh_b: Box<dyn Predictor> = Box::new(cnn("models/per-axis"));
    let m3 = cnn("models");
    let (mut a3, mut b3): (Box<dyn IntentPredictor>, Box<dyn IntentPredictor>) = (Box::new(m3.clone()), Box::new(m3));
    let mut fresh_b3: Box<dyn IntentPredictor> = Box::new(cnn("models"));
    for i in 0..40u64 {
        let t = i as f64 * 0.05;
        a.push(i, t.sin()).unwrap();
        b.push(i, 2.0 * t.cos()).unwrap();
        fresh_b.push(i, 2.0 * t.cos()).unwrap();
        let (sa, sb) = ([t.sin(), 0.1, -t], [2.0 * t.cos(), 0.3 * t, 0.0]);
        a3.push(i, sa).unwrap();
        b3.push(i, sb).unwrap();
        fresh_b3.push(i, sb).unwrap();
        // interleaved forward passes: a's activations must not leak into b's
        let (pa, pb, pf) = (a.predict(10), b.predict(10), fresh_b.predict(10));
        assert_eq!(pb, pf, "sample {i}");
        assert_eq!(pa.is_some(), pb.is_some());
        if let (Some(pa), Some(pb)) = (pa, pb) {
            assert!((pa - pb).abs() > 1e-3, "different signals, different predictions ({pa} {pb})");
        }
        let (pa, pb, pf) = (a3.predict(10), b3.predict(10), fresh_b3.predict(10));
        assert_eq!(pb, pf, "3 axes, sample {i}");
        if let (Some(pa), Some(pb)) = (pa, pb) {
            assert!((pa[0] - pb[0]).abs() > 1e-3, "different signals, different predictions ({pa:?} {pb:?})");
        }
    }
}

/// A kernel name that does not exist, or `generic` once dropped, changes
/// nothing it should not.
#[test]
fn use_kernel_refuses_unknown_names() {
    let mut m = cnn("models");
    let before = m.kernel();
    assert!(!m.use_kernel("avx1024"));
    assert_eq!(m.kernel(), before);
    assert!(m.use_kernel("generic"));
    assert_eq!(m.kernel(), "generic");
    assert!(!m.use_kernel("avx2-fma-shipped-shape"), "the fixed pass is gone once generic was chosen");
}

#[test]
fn lstm_matches_pytorch() {
    for (d, channels, m_out) in DIRS {
        let g = golden(d, "golden_lstm.json");
        assert_eq!((g.channels, g.predictions[0].len()), (channels, m_out * channels), "{d}");
        let mut m = Lstm::from_file(dir(d).join("lstm.safetensors")).unwrap();
        assert_eq!(m.channels(), channels);
        let worst = check(&mut |w, o| m.forward(w, o), &g);
        println!("{d}: max |rust - torch| = {worst:e}");
        assert!(worst < TOL, "{d}: max |rust - torch| = {worst:e}");
    }
}

/// The streaming path (push + predict) gives the same numbers as `forward`:
/// per axis for a one-channel model, the three axes at once for a three-channel one.
#[test]
fn streaming_equals_forward() {
    for arch in ["attention_cnn", "lstm"] {
        let file = format!("{arch}.safetensors");
        let g = golden("models/per-axis", &format!("golden_{arch}.json"));
        let mut m = telehand_predictor::load_predictor(dir("models/per-axis").join(&file)).unwrap();
        for (w, p) in g.windows.iter().zip(&g.predictions).take(4) {
            m.reset();
            for (i, &x) in w.iter().enumerate() {
                m.push(i as u64, x).unwrap();
            }
            for k in 1..=p.len() {
                assert!((m.predict(k).unwrap() - p[k - 1]).abs() < TOL, "{arch} per-axis k = {k}");
            }
        }
        let g = golden("models", &format!("golden_{arch}.json"));
        let mut m = telehand_predictor::load_intent_predictor(dir("models").join(&file)).unwrap();
        for (w, p) in g.windows.iter().zip(&g.predictions).take(4) {
            m.reset();
            for (i, x) in w.chunks_exact(3).enumerate() {
                assert_eq!(m.predict(1), None, "{arch}: not before r samples");
                m.push(i as u64, [x[0], x[1], x[2]]).unwrap();
            }
            for k in 1..=p.len() / 3 {
                let y = m.predict(k).unwrap();
                for c in 0..3 {
                    assert!((y[c] - p[3 * (k - 1) + c]).abs() < TOL, "{arch} k = {k} axis {c}");
                }
            }
            assert_eq!(m.predict(p.len() / 3 + 1), None, "{arch}: past the horizon");
        }
    }
}
