//! Models that learn a residual over constant velocity (`normalisation =
//! "relative_last_cv"`): the base θ(t) + k (θ(t) − θ(t−K)) / K is added to
//! the network's output by every kernel, and a bad `cv_window` is refused
//! (on the one-channel models of `models/per-axis/`; the three-channel
//! models' per-axis base is checked against PyTorch by `tests/golden.rs`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use safetensors::{SafeTensors, tensor::TensorView};
use telehand_predictor::{AttentionCnn, CHECKSUM_KEY, Lstm, Predictor, PredictorError, content_checksum};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/per-axis")
}

/// A shipped file with its metadata edited by `meta` and the tensors whose
/// name is in `zero` set to zero; the checksum recomputed as the export does.
fn variant(file: &str, zero: &[&str], meta: impl Fn(&mut HashMap<String, String>)) -> Vec<u8> {
    let bytes = std::fs::read(models().join(file)).unwrap();
    let st = SafeTensors::deserialize(&bytes).unwrap();
    let (_, md) = SafeTensors::read_metadata(&bytes).unwrap();
    let mut m = md.metadata().clone().unwrap();
    meta(&mut m);
    m.remove(CHECKSUM_KEY);
    let owned: Vec<_> = st
        .tensors()
        .into_iter()
        .map(|(n, v)| {
            let data = if zero.contains(&n.as_str()) { vec![0u8; v.data().len()] } else { v.data().to_vec() };
            (n, v.dtype(), v.shape().to_vec(), data)
        })
        .collect();
    let views = || -> Vec<_> {
        owned.iter().map(|(n, d, s, b)| (n.clone(), TensorView::new(*d, s.clone(), b).unwrap())).collect()
    };
    let unstamped = safetensors::serialize(views(), Some(m.clone())).unwrap();
    m.insert(CHECKSUM_KEY.into(), content_checksum(&unstamped).unwrap());
    safetensors::serialize(views(), Some(m)).unwrap()
}

fn cv(k: usize) -> impl Fn(&mut HashMap<String, String>) {
    move |m| {
        m.insert("normalisation".into(), "relative_last_cv".into());
        m.insert("cv_window".into(), k.to_string());
    }
}

fn hold() -> impl Fn(&mut HashMap<String, String>) {
    |m| {
        m.insert("normalisation".into(), "relative_last".into());
        m.remove("cv_window");
    }
}

/// A noisy, curving signal (rad), 100 Hz.
fn signal(n: usize) -> Vec<f64> {
    (0..n).map(|i| 0.3 * (i as f64 * 0.031).sin() + 0.002 * ((i * 7919) % 13) as f64 + 1.5).collect()
}

/// Every model kind the files run as: the attention-CNN on each kernel this
/// CPU has, and the LSTM.
fn predictors(cnn: &[u8], lstm: &[u8]) -> Vec<(String, Box<dyn Predictor>)> {
    let mut out: Vec<(String, Box<dyn Predictor>)> = Vec::new();
    for kernel in ["avx512-shipped-shape", "avx2-fma-shipped-shape", "generic"] {
        let mut m = AttentionCnn::from_bytes(Path::new("cnn.safetensors"), cnn).unwrap();
        if m.use_kernel(kernel) {
            out.push((format!("attention-cnn/{kernel}"), Box::new(m)));
        }
    }
    out.push(("lstm".into(), Box::new(Lstm::from_bytes(Path::new("lstm.safetensors"), lstm).unwrap())));
    out
}

/// With its output layer zeroed, a residual model is constant velocity
/// over K samples exactly: the base, computed here from its definition.
#[test]
fn a_zero_residual_is_constant_velocity() {
    for k_cv in [1, 4, 19] {
        let cnn = variant("attention_cnn.safetensors", &["fc2.weight", "fc2.bias"], cv(k_cv));
        let lstm = variant("lstm.safetensors", &["fc.weight", "fc.bias"], cv(k_cv));
        for (name, mut p) in predictors(&cnn, &lstm) {
            let x = signal(60);
            for (t, &v) in x.iter().enumerate() {
                p.push(t as u64 * 10_000_000, v).unwrap();
                if t + 1 < 20 {
                    continue;
                }
                let rate = (x[t] - x[t - k_cv]) / k_cv as f64;
                for k in 1..=20 {
                    let want = x[t] + k as f64 * rate;
                    let got = p.predict(k).unwrap();
                    assert!((got - want).abs() < 1e-12, "{name} K={k_cv} t={t} k={k}: {got} vs {want}");
                }
            }
        }
    }
}

/// The same weights read as a residual over hold and over constant
/// velocity differ by exactly k · (θ(t) − θ(t−K)) / K at every lookahead,
/// on every kernel: the base is added after the network, nothing else moves.
#[test]
fn the_base_is_added_after_the_network() {
    let k_cv = 6;
    let a = predictors(&variant("attention_cnn.safetensors", &[], hold()), &variant("lstm.safetensors", &[], hold()));
    let b =
        predictors(&variant("attention_cnn.safetensors", &[], cv(k_cv)), &variant("lstm.safetensors", &[], cv(k_cv)));
    for ((name, mut p), (_, mut q)) in a.into_iter().zip(b) {
        let x = signal(50);
        for (t, &v) in x.iter().enumerate() {
            p.push(0, v).unwrap();
            q.push(0, v).unwrap();
            if t + 1 < 20 {
                continue;
            }
            let rate = (x[t] - x[t - k_cv]) / k_cv as f64;
            for k in 1..=20 {
                let d = q.predict(k).unwrap() - p.predict(k).unwrap();
                assert!((d - k as f64 * rate).abs() < 1e-9, "{name} t={t} k={k}: {d}");
            }
        }
    }
}

#[test]
fn a_bad_cv_window_is_refused_naming_the_key() {
    let cases: [(&str, Option<&str>); 4] =
        [("missing", None), ("zero", Some("0")), ("the window", Some("20")), ("not a number", Some("six"))];
    for (what, val) in cases {
        let b = variant("attention_cnn.safetensors", &[], |m| {
            m.insert("normalisation".into(), "relative_last_cv".into());
            match val {
                Some(v) => m.insert("cv_window".into(), v.into()),
                None => m.remove("cv_window"),
            };
        });
        let e = AttentionCnn::from_bytes(Path::new("bad.safetensors"), &b).unwrap_err();
        match &e {
            PredictorError::Metadata { key, path, .. } => {
                assert_eq!(key, "cv_window", "{what}: {e}");
                assert_eq!(path, Path::new("bad.safetensors"));
            }
            other => panic!("{what}: {other}"),
        }
    }
}
