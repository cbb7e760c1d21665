//! The metadata of a model file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use safetensors::SafeTensors;

use crate::checksum::{CHECKSUM_KEY, content_checksum};
use crate::{PredictorError, Result};

/// What a model file's safetensors `__metadata__` says (written by
/// `python/telehand_train/export.py`; see `docs/predictor.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelMeta {
    /// `"attention_cnn"` or `"lstm"`.
    pub architecture: String,
    /// Format version (only [`ModelMeta::VERSION`] is read).
    pub version: String,
    /// Input window length r.
    pub r: usize,
    /// Output length m (predictions θ̂(t+1..=t+m)).
    pub m: usize,
    /// Input channels (1: one axis).
    pub channels: usize,
    /// Normalisation name: `"relative_last"` (a residual over hold) or
    /// `"relative_last_cv"` (a residual over constant velocity).
    pub normalisation: String,
    /// K of the constant-velocity base `θ(t) + k (θ(t) − θ(t−K)) / K` the
    /// network's output is added to (`relative_last_cv`); 0 for hold.
    pub cv_window: usize,
    /// Normalisation scale (rad).
    pub scale: f64,
    /// Hash of the training data.
    pub data_hash: String,
    /// The architecture's hyper-parameters (JSON object).
    pub config: serde_json::Value,
    /// Every metadata entry, verbatim.
    pub raw: BTreeMap<String, String>,
    /// The file it was read from (as the loader was given it).
    pub path: PathBuf,
}

impl ModelMeta {
    /// The `format` entry of every model file.
    pub const FORMAT: &'static str = "telehand-predictor";
    /// The format version this crate reads.
    pub const VERSION: &'static str = "1";
    /// The normalisation of a residual over hold: the window relative to
    /// its last sample, divided by `scale`; outputs scaled back and added to
    /// the last sample.
    pub const NORMALISATION: &'static str = "relative_last";
    /// The normalisation of a residual over constant velocity: the same
    /// input; outputs scaled back and added to `θ(t) + k (θ(t) − θ(t−K)) / K`
    /// (`K` = the `cv_window` entry), so a zero output is constant velocity.
    pub const NORMALISATION_CV: &'static str = "relative_last_cv";

    /// Reads and checks the metadata of the safetensors bytes `bytes` (`path` names them in errors).
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self> {
        let p = || path.to_path_buf();
        let (_, md) = SafeTensors::read_metadata(bytes)
            .map_err(|e| PredictorError::Format { path: p(), reason: e.to_string() })?;
        let raw: BTreeMap<String, String> = md.metadata().clone().unwrap_or_default().into_iter().collect();
        let get = |key: &str| -> Result<&String> {
            raw.get(key).ok_or_else(|| PredictorError::Metadata {
                path: p(),
                key: key.into(),
                reason: "missing".into(),
            })
        };
        let bad = |key: &str, reason: String| PredictorError::Metadata { path: p(), key: key.into(), reason };
        // Integrity first: nothing else in a damaged file is to be believed.
        let expected = raw.get(CHECKSUM_KEY).ok_or_else(|| {
            bad(
                CHECKSUM_KEY,
                "missing (older export: stamp it with `python -m telehand_train.export --stamp FILE`)".into(),
            )
        })?;
        let found = content_checksum(bytes).map_err(|reason| PredictorError::Format { path: p(), reason })?;
        if *expected != found {
            return Err(PredictorError::Checksum { path: p(), expected: expected.clone(), found });
        }
        if get("format")? != Self::FORMAT {
            return Err(bad("format", format!("{:?}, expected {:?}", raw["format"], Self::FORMAT)));
        }
        let version = get("version")?.clone();
        if version != Self::VERSION {
            return Err(PredictorError::UnsupportedVersion { path: p(), found: version, supported: Self::VERSION });
        }
        let int = |key: &str| -> Result<usize> {
            let v = get(key)?;
            v.parse::<usize>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| bad(key, format!("{v:?} is not a positive integer")))
        };
        let (r, m, channels) = (int("r")?, int("m")?, int("channels")?);
        let normalisation = get("normalisation")?.clone();
        let cv_window = match normalisation.as_str() {
            Self::NORMALISATION => 0,
            Self::NORMALISATION_CV => {
                let k = int("cv_window")?;
                if k >= r {
                    return Err(bad("cv_window", format!("{k} must be below the window length r = {r}")));
                }
                k
            }
            _ => {
                return Err(bad(
                    "normalisation",
                    format!("{normalisation:?} is not {:?} or {:?}", Self::NORMALISATION, Self::NORMALISATION_CV),
                ));
            }
        };
        let s = get("scale")?;
        let scale = s.parse::<f64>().ok().filter(|x| x.is_finite() && *x > 0.0);
        let scale = scale.ok_or_else(|| bad("scale", format!("{s:?} is not a positive number")))?;
        let config: serde_json::Value =
            serde_json::from_str(get("config")?).map_err(|e| bad("config", e.to_string()))?;
        for (key, val) in [("r", r), ("m", m), ("channels", channels)] {
            if config.get(key).and_then(|v| v.as_u64()) != Some(val as u64) {
                return Err(bad("config", format!("`{key}` disagrees with the `{key}` entry ({val})")));
            }
        }
        Ok(Self {
            architecture: get("architecture")?.clone(),
            version,
            r,
            m,
            channels,
            normalisation,
            cv_window,
            scale,
            data_hash: get("data_hash")?.clone(),
            config,
            raw,
            path: p(),
        })
    }

    /// The network's input for a raw window of `c` channels (`window[t * c
    /// + ch]`, oldest first): each channel relative to its last sample,
    /// divided by `scale`, in float32 (`x` as long as `window`).
    #[inline(always)]
    pub(crate) fn normalise(&self, window: &[f64], c: usize, x: &mut [f32]) {
        let last = &window[window.len() - c..];
        for (xt, wt) in x.chunks_exact_mut(c).zip(window.chunks_exact(c)) {
            for ((x, &w), &l) in xt.iter_mut().zip(wt).zip(last) {
                *x = ((w - l) / self.scale) as f32;
            }
        }
    }

    /// The predictions from the network's output `y` (`y[(k − 1) · c + ch]`)
    /// for the raw window it ran on: `θ(t) + k · rate + scale · y`, per
    /// channel, with `rate = (θ(t) − θ(t−K)) / K` (0 for a residual over
    /// hold). `out` is as long as `y`.
    #[inline(always)]
    pub(crate) fn denormalise(&self, window: &[f64], c: usize, y: &[f32], out: &mut [f64]) {
        let n = window.len();
        for ch in 0..c {
            let last = window[n - c + ch];
            let rate = if self.cv_window == 0 {
                0.0
            } else {
                (last - window[n - c * (1 + self.cv_window) + ch]) / self.cv_window as f64
            };
            for (k, (o, &y)) in out.iter_mut().skip(ch).step_by(c).zip(y.iter().skip(ch).step_by(c)).enumerate() {
                *o = last + (k + 1) as f64 * rate + self.scale * y as f64;
            }
        }
    }

    /// The hyper-parameters as a typed config.
    pub(crate) fn typed_config<T: serde::de::DeserializeOwned>(&self, path: &Path) -> Result<T> {
        serde_json::from_value(self.config.clone()).map_err(|e| PredictorError::Metadata {
            path: path.to_path_buf(),
            key: "config".into(),
            reason: e.to_string(),
        })
    }
}

/// The error for a model of `found` channels fed `expected` (the file is
/// the `path` metadata entry the loader was given, or `<bytes>`).
pub(crate) fn channels_error(meta: &ModelMeta, found: usize, expected: usize) -> PredictorError {
    PredictorError::Channels {
        path: meta.path.clone(),
        found,
        expected,
        hint: if found == 3 {
            " (a 3-axis model: load it with `load_intent_predictor`)"
        } else {
            " (a per-axis model: run three in `AxisPredictors`, or load it with `load_intent_predictor`)"
        },
    }
}

/// Reads a whole file, with the path in the error.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|error| PredictorError::Io { path: PathBuf::from(path), error })
}
