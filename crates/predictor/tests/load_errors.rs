//! Bad model files give clear errors naming the file and the tensor.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use safetensors::{Dtype, SafeTensors, tensor::TensorView};
use telehand_predictor::{AttentionCnn, CHECKSUM_KEY, Lstm, PredictorError, content_checksum, load_predictor};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

/// An owned tensor: dtype, shape, bytes.
type Owned = (Dtype, Vec<usize>, Vec<u8>);

fn good() -> Vec<u8> {
    std::fs::read(models().join("attention_cnn.safetensors")).unwrap()
}

/// Serialises `views` with `meta` and, as the export does, the checksum of
/// the result: the file is then bad only in the way a test made it.
fn stamped(views: Vec<(String, TensorView<'_>)>, mut meta: HashMap<String, String>) -> Vec<u8> {
    meta.remove(CHECKSUM_KEY);
    let unstamped = safetensors::serialize(views.clone(), Some(meta.clone())).unwrap();
    meta.insert(CHECKSUM_KEY.into(), content_checksum(&unstamped).unwrap());
    safetensors::serialize(views, Some(meta)).unwrap()
}

/// Rewrites a file through `edit(name, dtype, shape, data)` (None drops the
/// tensor) and `meta` (edits the metadata); the checksum is recomputed.
fn rewrite(
    bytes: &[u8],
    edit: impl Fn(&str, Dtype, Vec<usize>, Vec<u8>) -> Option<(Dtype, Vec<usize>, Vec<u8>)>,
    meta: impl Fn(&mut HashMap<String, String>),
) -> Vec<u8> {
    let st = SafeTensors::deserialize(bytes).unwrap();
    let (_, md) = SafeTensors::read_metadata(bytes).unwrap();
    let mut m = md.metadata().clone().unwrap();
    meta(&mut m);
    let mut owned = Vec::new();
    for (name, v) in st.tensors() {
        if let Some(t) = edit(&name, v.dtype(), v.shape().to_vec(), v.data().to_vec()) {
            owned.push((name, t));
        }
    }
    let views: Vec<_> =
        owned.iter().map(|(n, (d, s, b))| (n.clone(), TensorView::new(*d, s.clone(), b).unwrap())).collect();
    stamped(views, m)
}

fn load(bytes: &[u8]) -> Result<AttentionCnn, PredictorError> {
    AttentionCnn::from_bytes(Path::new("bad.safetensors"), bytes)
}

#[test]
fn the_good_file_loads_and_roundtrips() {
    let b = rewrite(&good(), |_, d, s, v| Some((d, s, v)), |_| {});
    load(&b).unwrap();
}

#[test]
fn missing_file() {
    let e = load_predictor("/nonexistent/model.safetensors").err().unwrap();
    assert!(matches!(e, PredictorError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/model.safetensors"));
}

#[test]
fn random_bytes() {
    let mut s = 12345u64;
    let b: Vec<u8> = (0..4096)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 33) as u8
        })
        .collect();
    let e = load(&b).unwrap_err();
    assert!(matches!(e, PredictorError::Format { .. }), "{e}");
    assert!(e.to_string().contains("bad.safetensors"));
}

#[test]
fn truncated() {
    let g = good();
    for cut in [0, 7, 100, g.len() / 2, g.len() - 1] {
        let e = load(&g[..cut]).unwrap_err();
        assert!(matches!(e, PredictorError::Format { .. }), "cut {cut}: {e}");
    }
}

#[test]
fn wrong_shape() {
    let b = rewrite(
        &good(),
        |n, d, s, v| if n == "fc2.weight" { Some((d, vec![s[0] / 2, s[1] * 2], v)) } else { Some((d, s, v)) },
        |_| {},
    );
    let e = load(&b).unwrap_err();
    assert!(matches!(&e, PredictorError::Shape { tensor, .. } if tensor == "fc2.weight"), "{e}");
    assert!(e.to_string().contains("fc2.weight"));
}

#[test]
fn missing_tensor() {
    let b = rewrite(&good(), |n, d, s, v| (n != "blocks.1.conv2.bias").then_some((d, s, v)), |_| {});
    let e = load(&b).unwrap_err();
    assert!(matches!(&e, PredictorError::MissingTensor { tensor, .. } if tensor == "blocks.1.conv2.bias"), "{e}");
}

#[test]
fn unexpected_tensor() {
    // a file with a third block's tensors but metadata saying two blocks
    let g = good();
    let st = SafeTensors::deserialize(&g).unwrap();
    let extra = st.tensor("ln_f.bias").unwrap().data().to_vec();
    let (_, md) = SafeTensors::read_metadata(&g).unwrap();
    let mut names: Vec<(String, Owned)> =
        st.tensors().into_iter().map(|(n, v)| (n, (v.dtype(), v.shape().to_vec(), v.data().to_vec()))).collect();
    names.push(("blocks.2.ln1.bias".into(), (Dtype::F32, vec![extra.len() / 4], extra)));
    let views: Vec<_> =
        names.iter().map(|(n, (d, s, b))| (n.clone(), TensorView::new(*d, s.clone(), b).unwrap())).collect();
    let b = stamped(views, md.metadata().clone().unwrap());
    let e = load(&b).unwrap_err();
    assert!(matches!(&e, PredictorError::UnexpectedTensor { tensor, .. } if tensor == "blocks.2.ln1.bias"), "{e}");
}

#[test]
fn wrong_dtype() {
    let b = rewrite(
        &good(),
        |n, d, s, v| {
            if n == "inp.bias" {
                let f64s: Vec<u8> = v
                    .chunks_exact(4)
                    .flat_map(|c| (f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64).to_le_bytes())
                    .collect();
                Some((Dtype::F64, s, f64s))
            } else {
                Some((d, s, v))
            }
        },
        |_| {},
    );
    let e = load(&b).unwrap_err();
    assert!(matches!(&e, PredictorError::Dtype { tensor, .. } if tensor == "inp.bias"), "{e}");
}

#[test]
fn non_finite_weight() {
    let b = rewrite(
        &good(),
        |n, d, s, mut v| {
            if n == "fc1.bias" {
                v[..4].copy_from_slice(&f32::NAN.to_le_bytes());
            }
            Some((d, s, v))
        },
        |_| {},
    );
    let e = load(&b).unwrap_err();
    assert!(matches!(&e, PredictorError::NonFiniteWeight { tensor, .. } if tensor == "fc1.bias"), "{e}");
}

#[test]
fn unsupported_version() {
    let b = rewrite(
        &good(),
        |_, d, s, v| Some((d, s, v)),
        |m| {
            m.insert("version".into(), "2".into());
        },
    );
    let e = load(&b).unwrap_err();
    assert!(matches!(&e, PredictorError::UnsupportedVersion { found, .. } if found == "2"), "{e}");
}

#[test]
fn bad_metadata() {
    let cases: [(&str, Option<&str>); 6] = [
        ("format", Some("something-else")),
        ("scale", Some("-1")),
        ("scale", None),
        ("normalisation", Some("zscore")),
        ("r", Some("21")),
        ("config", Some("{not json")),
    ];
    for (key, val) in cases {
        let b = rewrite(
            &good(),
            |_, d, s, v| Some((d, s, v)),
            |m| match val {
                Some(v) => {
                    m.insert(key.into(), v.into());
                }
                None => {
                    m.remove(key);
                }
            },
        );
        let e = load(&b).unwrap_err();
        assert!(matches!(e, PredictorError::Metadata { .. }), "{key}={val:?}: {e}");
    }
}

#[test]
fn wrong_architecture() {
    let e = Lstm::from_bytes(Path::new("x"), &good()).unwrap_err();
    assert!(matches!(e, PredictorError::Architecture { .. }), "{e}");
    let b = rewrite(
        &good(),
        |_, d, s, v| Some((d, s, v)),
        |m| {
            m.insert("architecture".into(), "transformer_xl".into());
        },
    );
    let dir = std::env::temp_dir().join(format!("telehand-predictor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("arch.safetensors");
    std::fs::write(&f, b).unwrap();
    let e = load_predictor(&f).err().unwrap();
    assert!(matches!(e, PredictorError::Architecture { .. }), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn damaged_tensor_data_is_a_checksum_mismatch_naming_the_file() {
    let mut g = good();
    let n = g.len();
    g[n - 1000] ^= 0x01; // one bit of a weight: still finite, still the right shape
    let e = load(&g).unwrap_err();
    assert!(matches!(e, PredictorError::Checksum { .. }), "{e}");
    assert!(e.to_string().contains("bad.safetensors") && e.to_string().contains("checksum"), "{e}");
}

#[test]
fn a_file_without_a_checksum_is_refused() {
    let b = rewrite(&good(), |_, d, s, v| Some((d, s, v)), |_| {});
    let st = SafeTensors::deserialize(&b).unwrap();
    let (_, md) = SafeTensors::read_metadata(&b).unwrap();
    let mut m = md.metadata().clone().unwrap();
    m.remove(CHECKSUM_KEY);
    let b = safetensors::serialize(st.tensors(), Some(m)).unwrap();
    let e = load(&b).unwrap_err();
    assert!(matches!(&e, PredictorError::Metadata { key, .. } if key == CHECKSUM_KEY), "{e}");
}

/// Random byte damage anywhere in a shipped file, one to eight bytes, or a
/// cut: no damaged copy loads; each is an error naming the file.
#[test]
fn no_damaged_copy_loads() {
    let dir = tempfile_dir("sweep");
    for model in ["attention_cnn.safetensors", "lstm.safetensors"] {
        let g = std::fs::read(models().join(model)).unwrap();
        let mut s = 0x9e37_79b9_7f4a_7c15u64 ^ g.len() as u64;
        let mut next = move || {
            // splitmix64
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        let header_len = 8 + u64::from_le_bytes(g[..8].try_into().unwrap()) as usize;
        let (mut in_header, mut in_data) = (0, 0);
        for copy in 0..300 {
            let mut b = g.clone();
            if copy % 50 == 49 {
                b.truncate((next() % g.len() as u64) as usize);
            } else {
                for _ in 0..1 + next() % 8 {
                    // a third of the copies damaged in the header, the rest anywhere
                    let at = if copy % 3 == 0 { next() as usize % header_len } else { next() as usize % g.len() };
                    b[at] ^= 1 + (next() % 255) as u8;
                    if at < header_len { in_header += 1 } else { in_data += 1 }
                }
            }
            let f = dir.join(format!("{copy}-{model}"));
            std::fs::write(&f, &b).unwrap();
            match load_predictor(&f) {
                Ok(_) => panic!("{model}: damaged copy {copy} loaded"),
                Err(e) => assert!(e.to_string().contains(&f.display().to_string()), "{e}"),
            }
        }
        assert!(in_header > 100 && in_data > 100, "both parts damaged: {in_header} / {in_data}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

fn tempfile_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("telehand-predictor-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
