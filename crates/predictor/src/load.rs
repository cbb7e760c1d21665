//! Loading any shipped model by its metadata.

use std::path::Path;

use crate::model_meta::read_file;
use crate::{AttentionCnn, Lstm, ModelMeta, Predictor, PredictorError, Result};

/// Loads a model file of any supported architecture (the `architecture`
/// metadata entry picks [`AttentionCnn`] or [`Lstm`]).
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
    match meta.architecture.as_str() {
        AttentionCnn::ARCHITECTURE => Ok(Box::new(AttentionCnn::from_bytes(path, bytes)?)),
        Lstm::ARCHITECTURE => Ok(Box::new(Lstm::from_bytes(path, bytes)?)),
        other => Err(PredictorError::Architecture {
            path: path.into(),
            found: other.to_string(),
            expected: "\"attention_cnn\" or \"lstm\"",
        }),
    }
}
