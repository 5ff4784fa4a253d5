//! Errors of the logging layer: the core's, and the Rerun SDK's.

/// Everything that can go wrong while logging: a core error (a file that
/// cannot be written, say), or the Rerun SDK's.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error of the core crate (inputs, files).
    #[error(transparent)]
    Core(#[from] hyrecro_core::Error),
    /// The Rerun SDK could not open or write a recording.
    #[error("rerun")]
    Rerun(#[from] rerun::RecordingStreamError),
    /// A recording could not be delivered to its sink (file, viewer).
    #[error("rerun: the recording could not be delivered")]
    Delivery(#[from] rerun::sink::SinkFlushError),
    /// The `rerun` viewer was asked for but cannot be started, or took no
    /// recording.
    #[error("{0}")]
    Viewer(String),
}

impl Error {
    /// Shorthand for a core [`hyrecro_core::Error::Io`].
    pub fn io(path: impl Into<std::path::PathBuf>, source: std::io::Error) -> Self {
        Error::Core(hyrecro_core::Error::io(path, source))
    }
}

/// Result with the logging layer's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
