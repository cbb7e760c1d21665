//! The crate's error type.

use std::path::PathBuf;

/// What can go wrong in `telehand-intent`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IntentError {
    /// A kinematics call failed.
    #[error("kinematics: {0}")]
    Kinematics(#[from] telehand_kinematics::KinematicsError),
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
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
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
