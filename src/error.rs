//! Errors of the engine: every variant names what was wrong and why.

use std::path::PathBuf;

/// Everything that can go wrong when reading inputs or writing outputs.
///
/// Messages name the offending field (TOML key, JSON field or CLI option)
/// and the reason, so that a user can fix the input without reading code.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A field of a robot or scene description has an invalid value.
    #[error("invalid `{field}`: {reason}")]
    Invalid {
        /// Dotted name of the field, e.g. `geometry.b`.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
    /// A TOML document could not be parsed (syntax, unknown or missing key, wrong type).
    #[error("{path}: {message}")]
    Toml {
        /// File the document came from (or `<embedded>`).
        path: String,
        /// Parser message, which names the key and line.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// File or directory involved.
        path: PathBuf,
        /// Underlying operating-system error.
        source: std::io::Error,
    },
    /// A computation would need more memory than allowed.
    #[error("{0}")]
    Memory(String),
    /// The Rerun SDK reported an error.
    #[error("rerun: {0}")]
    Rerun(String),
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
