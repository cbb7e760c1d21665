//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in this crate. Errors about a model file
/// name the file and, where one is at fault, the tensor.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum PredictorError {
    /// The file could not be read.
    #[error("{}: cannot read model file: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The content does not hash to the checksum the file carries: the file
    /// was damaged after it was written (see [`crate::content_checksum`]).
    #[error("{}: checksum mismatch: the metadata says {expected}, the content hashes to {found}; the file is damaged", path.display())]
    Checksum {
        /// The file.
        path: PathBuf,
        /// The checksum in the file's metadata.
        expected: String,
        /// The checksum of its content.
        found: String,
    },
    /// The bytes are not a safetensors file (corrupt, truncated, bad header).
    #[error("{}: not a valid safetensors file: {reason}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What the safetensors parser said.
        reason: String,
    },
    /// A metadata entry is missing or malformed.
    #[error("{}: metadata `{key}`: {reason}", path.display())]
    Metadata {
        /// The file.
        path: PathBuf,
        /// The metadata key.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The file's format version is not one this crate reads.
    #[error("{}: unsupported model format version {found:?} (this crate reads {supported:?})", path.display())]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: String,
        /// The version supported.
        supported: &'static str,
    },
    /// The architecture is unknown or not the one asked for.
    #[error("{}: architecture {found:?}, expected {expected}", path.display())]
    Architecture {
        /// The file.
        path: PathBuf,
        /// The architecture in the file.
        found: String,
        /// What was expected.
        expected: &'static str,
    },
    /// An expected tensor is absent.
    #[error("{}: missing tensor `{tensor}`", path.display())]
    MissingTensor {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        tensor: String,
    },
    /// A tensor is present that the architecture does not have.
    #[error("{}: unexpected tensor `{tensor}`", path.display())]
    UnexpectedTensor {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        tensor: String,
    },
    /// A tensor has the wrong shape.
    #[error("{}: tensor `{tensor}` has shape {found:?}, expected {expected:?}", path.display())]
    Shape {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        tensor: String,
        /// Shape in the file.
        found: Vec<usize>,
        /// Shape the metadata implies.
        expected: Vec<usize>,
    },
    /// A tensor has the wrong dtype.
    #[error("{}: tensor `{tensor}` has dtype {found}, expected F32", path.display())]
    Dtype {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        tensor: String,
        /// Dtype in the file.
        found: String,
    },
    /// A weight is NaN or infinite.
    #[error("{}: tensor `{tensor}` holds a non-finite value", path.display())]
    NonFiniteWeight {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        tensor: String,
    },
    /// A sample pushed into a predictor was NaN or infinite; it was not recorded.
    #[error("non-finite input sample {value}")]
    NonFiniteInput {
        /// The rejected value.
        value: f64,
    },
    /// The caller feeds a different number of channels than the model has
    /// (a 3-axis model used as a one-axis [`crate::Predictor`], or the reverse).
    #[error("{}: a {found}-channel model, used where a {expected}-channel predictor is needed{hint}", path.display())]
    Channels {
        /// The file.
        path: PathBuf,
        /// The model's channels.
        found: usize,
        /// The channels the caller feeds.
        expected: usize,
        /// What to use instead.
        hint: &'static str,
    },
    /// A configuration value is out of range.
    #[error("invalid configuration: {0}")]
    Config(String),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, PredictorError>;
