//! The crate's error type.

use telehand_kinematics::KinematicsError;

/// Everything that can go wrong in the controller and the plant.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ControllerError {
    /// A kinematics or dynamics call failed (bad model, bad lengths, a mass
    /// matrix that is not positive definite).
    #[error("kinematics: {0}")]
    Kinematics(KinematicsError),
    /// An input vector had the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// What was passed.
        what: &'static str,
        /// The length expected.
        expected: usize,
        /// The length passed.
        got: usize,
    },
    /// An input held NaN or infinity; nothing was changed.
    #[error("{what} is not finite")]
    NonFinite {
        /// What was passed.
        what: &'static str,
    },
    /// A configuration value is out of its valid range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// The reference grasp could not be built (a fingertip cannot reach its
    /// contact, or the contacts do not constrain the object).
    #[error("grasp: {0}")]
    Grasp(String),
    /// The grasp-force solver could not be set up.
    #[error("grasp-force solver setup: {0}")]
    Solver(String),
}

/// The crate's result type.
pub type Result<T, E = ControllerError> = std::result::Result<T, E>;

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got { Ok(()) } else { Err(ControllerError::DimensionMismatch { what, expected, got }) }
}

pub(crate) fn check_finite(what: &'static str, x: &[f64]) -> Result<()> {
    if x.iter().all(|v| v.is_finite()) { Ok(()) } else { Err(ControllerError::NonFinite { what }) }
}

// A plain `From`, not `#[from]`: the message already prints the inner error,
// and a `source()` as well would print it twice in a chain (`{:#}`).
impl From<KinematicsError> for ControllerError {
    fn from(e: KinematicsError) -> Self {
        ControllerError::Kinematics(e)
    }
}
