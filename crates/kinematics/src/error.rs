//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong when loading a model or calling an algorithm.
///
/// Errors about a URDF name the offending element (joint or link) and, when
/// the model came from a file, the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// The file could not be read.
    #[error("{path}: cannot read: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The text is not well-formed URDF XML (bad XML, an unknown joint type, a
    /// missing required attribute).
    #[error("{origin}: not a valid URDF document: {message}")]
    Parse {
        /// The file, or `<string>`.
        origin: String,
        /// What the XML parser said.
        message: String,
    },
    /// A joint type telehand does not model (floating, planar, spherical).
    #[error(
        "{origin}: joint '{joint}' has type '{kind}', which is not supported (revolute, continuous, prismatic and fixed are)"
    )]
    UnsupportedJointType {
        /// The file, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// Its type as written.
        kind: String,
    },
    /// A joint names a parent link that does not exist.
    #[error("{origin}: joint '{joint}' names parent link '{link}', which does not exist")]
    MissingParent {
        /// The file, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A joint names a child link that does not exist.
    #[error("{origin}: joint '{joint}' names child link '{link}', which does not exist")]
    MissingChild {
        /// The file, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A link is the child of more than one joint (the graph is not a tree).
    #[error("{origin}: link '{link}' is the child of both joint '{first}' and joint '{second}'")]
    MultipleParents {
        /// The file, or `<string>`.
        origin: String,
        /// The link.
        link: String,
        /// The first joint that claims it.
        first: String,
        /// The second joint that claims it.
        second: String,
    },
    /// The joints form a cycle, so the links cannot be ordered from a root.
    #[error("{origin}: the kinematic graph has a cycle through link '{link}'")]
    Cycle {
        /// The file, or `<string>`.
        origin: String,
        /// A link on the cycle.
        link: String,
    },
    /// More than one link has no parent joint.
    #[error("{origin}: the model has several root links ('{first}' and '{second}'); a tree has one")]
    MultipleRoots {
        /// The file, or `<string>`.
        origin: String,
        /// One root.
        first: String,
        /// Another root.
        second: String,
    },
    /// A document with no links.
    #[error("{origin}: the robot has no links")]
    Empty {
        /// The file, or `<string>`.
        origin: String,
    },
    /// Two links or two joints share a name.
    #[error("{origin}: the name '{name}' is used by two {element}s")]
    DuplicateName {
        /// The file, or `<string>`.
        origin: String,
        /// `link` or `joint`.
        element: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A revolute or prismatic joint without a `<limit>` element.
    #[error(
        "{origin}: joint '{joint}' is {kind} but has no <limit> element (URDF requires lower, upper, effort and velocity)"
    )]
    MissingLimits {
        /// The file, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
    },
    /// A `<limit>` that cannot be right (lower above upper, negative effort or velocity).
    #[error("{origin}: joint '{joint}' has invalid limits: {problem}")]
    InvalidLimits {
        /// The file, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// What is wrong.
        problem: String,
    },
    /// A NaN or infinite number where a finite one is needed.
    #[error("{origin}: {element} '{name}' has a non-finite value in {field}")]
    NonFinite {
        /// The file, or `<string>`.
        origin: String,
        /// `joint` or `link`.
        element: &'static str,
        /// Its name.
        name: String,
        /// The attribute, e.g. `origin xyz`.
        field: &'static str,
    },
    /// A joint axis of zero length.
    #[error("{origin}: joint '{joint}' has a zero-length axis")]
    ZeroAxis {
        /// The file, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
    },
    /// Inertial parameters that are not physical (negative mass, an inertia
    /// tensor that is not positive semi-definite).
    #[error("{origin}: link '{link}' has non-physical inertia: {problem}")]
    InvalidInertia {
        /// The file, or `<string>`.
        origin: String,
        /// The link.
        link: String,
        /// What is wrong.
        problem: String,
    },
    /// No frame, joint or link of that name.
    #[error("no {element} named '{name}' in model '{model}'")]
    UnknownName {
        /// The model.
        model: String,
        /// `frame`, `joint` or `link`.
        element: &'static str,
        /// The name asked for.
        name: String,
    },
    /// An argument of the wrong size.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Given size.
        got: usize,
    },
    /// The mass matrix (or a matrix to be factorised) is not positive definite.
    #[error("{what} is not positive definite (pivot {pivot} is {value})")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
        /// The failing pivot index.
        pivot: usize,
        /// The pivot value.
        value: f64,
    },
}

/// The crate's result type.
pub type Result<T, E = KinematicsError> = std::result::Result<T, E>;

/// Checks a vector argument's length without allocating.
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got { Ok(()) } else { Err(KinematicsError::DimensionMismatch { what, expected, got }) }
}
