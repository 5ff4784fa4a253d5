//! Errors of the library: every variant names what was wrong and why, and
//! keeps its cause ([`std::error::Error::source`]) instead of repeating it.

use std::path::PathBuf;

/// Everything that can go wrong when reading inputs, computing or writing
/// outputs.
///
/// Messages name the offending field (TOML key, JSON field or option) and
/// the reason, so that a user can fix the input without reading code. An
/// underlying error (operating system, TOML parser) is the
/// [`source`](std::error::Error::source), not part of the message: print
/// the chain (as the `hyrecro` binary does) to see both.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A field of a robot or scene description (or an option) has an
    /// invalid value.
    #[error("invalid `{field}`: {reason}")]
    Invalid {
        /// Dotted name of the field, e.g. `geometry.b`, or the option, e.g. `--sigma1`.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
    /// A TOML document could not be parsed (syntax, unknown or missing key,
    /// wrong type); the parser's message names the key and line.
    #[error("{origin}")]
    Toml {
        /// File the document came from (or `<embedded …>`).
        origin: String,
        /// The parser's error.
        #[source]
        source: toml::de::Error,
    },
    /// A file or directory could not be read or written.
    #[error("{}", path.display())]
    Io {
        /// File or directory involved.
        path: PathBuf,
        /// Underlying operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A computation would need more memory than allowed: refused before
    /// any work starts.
    #[error(
        "the grid of {nodes} nodes × {branches} branches needs about {} MiB, more than the limit of {} MiB",
        needed >> 20,
        limit >> 20
    )]
    Memory {
        /// Nodes of the grid.
        nodes: usize,
        /// IK branches computed.
        branches: usize,
        /// Estimated peak memory (bytes).
        needed: u64,
        /// The limit (bytes), [`crate::workspace::Options::max_memory`].
        limit: u64,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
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
