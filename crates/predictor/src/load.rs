//! Loading any shipped model by its metadata.

use std::path::Path;

use crate::model_meta::read_file;
use crate::{AttentionCnn, AxisPredictors, IntentPredictor, Lstm, ModelMeta, Predictor, PredictorError, Result};

/// Loads a one-channel (per-axis) model file of any supported architecture
/// (the `architecture` metadata entry picks [`AttentionCnn`] or [`Lstm`]).
/// A three-channel file is refused with [`PredictorError::Channels`]: load
/// it with [`load_intent_predictor`].
///
/// ```no_run
/// use telehand_predictor::{load_predictor, Predictor};
///
/// let mut p = load_predictor("models/lstm.safetensors")?;
/// p.push(0, 0.25)?;
/// assert_eq!(p.predict(10), None); // the window is not full yet
/// # Ok::<(), telehand_predictor::PredictorError>(())
/// ```
pub fn load_predictor(path: impl AsRef<Path>) -> Result<Box<dyn Predictor + Send>> {
    let path = path.as_ref();
    load_predictor_bytes(path, &read_file(path)?)
}

/// [`load_predictor`] of a model file's contents already in memory (a copy
/// built into a binary, say); `path` names it in errors.
pub fn load_predictor_bytes(path: &Path, bytes: &[u8]) -> Result<Box<dyn Predictor + Send>> {
    let meta = ModelMeta::from_bytes(path, bytes)?;
    let arch = meta.architecture.as_str();
    if arch != AttentionCnn::ARCHITECTURE && arch != Lstm::ARCHITECTURE {
        return Err(unknown(path, arch));
    }
    if meta.channels != 1 {
        return Err(crate::model_meta::channels_error(&meta, meta.channels, 1));
    }
    match arch {
        AttentionCnn::ARCHITECTURE => Ok(Box::new(AttentionCnn::from_bytes(path, bytes)?)),
        Lstm::ARCHITECTURE => Ok(Box::new(Lstm::from_bytes(path, bytes)?)),
        other => Err(unknown(path, other)),
    }
}

fn unknown(path: &Path, found: &str) -> PredictorError {
    PredictorError::Architecture {
        path: path.into(),
        found: found.to_string(),
        expected: "\"attention_cnn\" or \"lstm\"",
    }
}

/// Loads a model file as a predictor of the three axes: a three-channel
/// model as it is (one forward pass per sample for θx, θy, θz), a
/// one-channel model as three copies in [`AxisPredictors`] (one pass per
/// axis; the files before the three-channel models).
///
/// ```no_run
/// use telehand_predictor::{IntentPredictor, load_intent_predictor};
///
/// let mut p = load_intent_predictor("models/attention_cnn.safetensors")?;
/// p.push(0, [0.0, 0.1, 0.2])?;
/// assert_eq!(p.predict(10), None); // the window is not full yet
/// # Ok::<(), telehand_predictor::PredictorError>(())
/// ```
pub fn load_intent_predictor(path: impl AsRef<Path>) -> Result<Box<dyn IntentPredictor + Send>> {
    let path = path.as_ref();
    load_intent_predictor_bytes(path, &read_file(path)?)
}

/// [`load_intent_predictor`] of a model file's contents already in memory
/// (a copy built into a binary); `path` names it in errors.
pub fn load_intent_predictor_bytes(path: &Path, bytes: &[u8]) -> Result<Box<dyn IntentPredictor + Send>> {
    let meta = ModelMeta::from_bytes(path, bytes)?;
    let per_axis = meta.channels == 1;
    Ok(match meta.architecture.as_str() {
        AttentionCnn::ARCHITECTURE if per_axis => {
            Box::new(AxisPredictors::replicate(AttentionCnn::from_bytes(path, bytes)?))
        }
        AttentionCnn::ARCHITECTURE => Box::new(AttentionCnn::from_bytes(path, bytes)?),
        Lstm::ARCHITECTURE if per_axis => Box::new(AxisPredictors::replicate(Lstm::from_bytes(path, bytes)?)),
        Lstm::ARCHITECTURE => Box::new(Lstm::from_bytes(path, bytes)?),
        other => return Err(unknown(path, other)),
    })
}
