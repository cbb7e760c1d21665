//! The crate's error type.

use std::path::PathBuf;

/// What can go wrong in `telehand-intent`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IntentError {
    /// A kinematics call failed.
    #[error("kinematics: {0}")]
    Kinematics(telehand_kinematics::KinematicsError),
    /// A binding names a joint or frame its model lacks.
    #[error("binding '{binding}': {element} '{name}' is not in the {model} model")]
    MissingName {
        /// The binding.
        binding: String,
        /// `joint` or `frame`.
        element: &'static str,
        /// The name.
        name: String,
        /// `glove` or `hand`.
        model: &'static str,
    },
    /// A binding is inconsistent.
    #[error("binding '{binding}': {why}")]
    Binding {
        /// The binding.
        binding: String,
        /// What is wrong.
        why: String,
    },
    /// A binding file is not valid TOML of the binding format.
    #[error("{origin}: {message}")]
    Toml {
        /// File or `<embedded>`.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A file could not be read.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        error: std::io::Error,
    },
    /// A calibration file is unreadable, malformed or does not match.
    #[error("{file}: {why}")]
    Calibration {
        /// The file.
        file: String,
        /// What is wrong, naming the key.
        why: String,
    },
    /// A configuration value is invalid.
    #[error("invalid {what}: {why}")]
    Config {
        /// The value.
        what: &'static str,
        /// Why.
        why: String,
    },
    /// A glove sample has a NaN or infinite encoder.
    #[error("sample {seq}: encoder {encoder} is not finite")]
    NonFinite {
        /// Sample sequence number.
        seq: u64,
        /// Encoder index.
        encoder: usize,
    },
    /// A glove encoder is outside its range (plus the margin).
    #[error("sample {seq}: encoder {encoder} = {value} outside [{lower}, {upper}]")]
    OutOfRange {
        /// Sample sequence number.
        seq: u64,
        /// Encoder index.
        encoder: usize,
        /// The value.
        value: f64,
        /// Lowest accepted.
        lower: f64,
        /// Highest accepted.
        upper: f64,
    },
    /// A sample's time stamp is not after the last accepted one.
    #[error("sample {seq}: time {stamp_ns} ns is not after the last accepted {last_ns} ns")]
    TimeNotIncreasing {
        /// Sample sequence number.
        seq: u64,
        /// Its time stamp.
        stamp_ns: u64,
        /// The last accepted time stamp.
        last_ns: u64,
    },
}

/// `Result` with [`IntentError`].
pub type Result<T, E = IntentError> = std::result::Result<T, E>;

// A plain `From`, not `#[from]`: the message already prints the inner error,
// and a `source()` as well would print it twice in a chain (`{:#}`).
impl From<telehand_kinematics::KinematicsError> for IntentError {
    fn from(e: telehand_kinematics::KinematicsError) -> Self {
        IntentError::Kinematics(e)
    }
}
