//! The crate's error type.

use std::path::PathBuf;

/// What can go wrong in `telehand-glove`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GloveError {
    /// The glove model failed to load or an algorithm on it failed.
    #[error("glove model: {0}")]
    Kinematics(telehand_kinematics::KinematicsError),
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        error: std::io::Error,
    },
    /// A socket operation failed (other than "would block").
    #[error("udp: {0}")]
    Socket(std::io::Error),
    /// An MCAP file is unreadable.
    #[error("{path}: MCAP: {message}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A recorded message is not a valid `GloveSample` JSON record.
    #[error("{path}: message {index} on '{topic}': {message}")]
    Record {
        /// The file.
        path: PathBuf,
        /// Topic of the message.
        topic: String,
        /// Index of the message on that topic (0-based).
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A configuration value is invalid.
    #[error("invalid {what}: {why}")]
    Config {
        /// The value.
        what: &'static str,
        /// Why.
        why: String,
    },
    /// Dataset serialisation failed.
    #[error("dataset: {0}")]
    Dataset(String),
}

/// `Result` with [`GloveError`].
pub type Result<T, E = GloveError> = std::result::Result<T, E>;

// A plain `From`, not `#[from]`: the message already prints the inner error,
// and a `source()` as well would print it twice in a chain (`{:#}`).
impl From<telehand_kinematics::KinematicsError> for GloveError {
    fn from(e: telehand_kinematics::KinematicsError) -> Self {
        GloveError::Kinematics(e)
    }
}
