use std::path::PathBuf;

/// Everything that can go wrong when building a channel model.
///
/// Each variant names what was wrong (the field and the bad value, the
/// file, the line) so the message can be shown to a user as it is.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration value is out of its range or inconsistent.
    #[error("invalid value for `{field}`: {value} ({reason})")]
    InvalidValue {
        /// Dotted path of the field, e.g. `loss.probability`.
        field: String,
        /// The offending value as written.
        value: String,
        /// What the value must be.
        reason: String,
    },
    /// `Profile::builtin` was asked for a name it does not ship.
    #[error("unknown link profile `{name}` (built-in profiles: {known})")]
    UnknownProfile {
        /// The name asked for.
        name: String,
        /// The built-in names, comma separated.
        known: String,
    },
    /// The TOML text is malformed, has an unknown field or a wrong type.
    #[error("cannot parse link profile: {0}")]
    Toml(toml::de::Error),
    /// A delay CSV (empirical distribution or trace) is malformed.
    #[error("delay CSV line {line}: {reason}")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// What is wrong on that line.
        reason: String,
    },
    /// A file could not be read.
    #[error("cannot read `{}`: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// An error found while loading a file; wraps the error and names the file.
    #[error("`{}`: {error}", path.display())]
    InFile {
        /// The file being loaded.
        path: PathBuf,
        /// What was wrong in it.
        error: Box<Error>,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidValue { field: field.into(), value: value.to_string(), reason: reason.into() }
    }

    pub(crate) fn in_file(self, path: impl Into<PathBuf>) -> Self {
        Error::InFile { path: path.into(), error: Box::new(self) }
    }
}

// A plain `From`, not `#[from]`: the message already prints the inner error,
// and a `source()` as well would print it twice in a chain (`{:#}`).
impl From<toml::de::Error> for Error {
    fn from(e: toml::de::Error) -> Self {
        Error::Toml(e)
    }
}
