//! Progress of long computations: the engine reports the work it has done
//! to an observer (the command line's progress bar, a Python callback);
//! the library itself prints nothing.

/// An observer of a long computation (e.g. a progress bar). The engine
/// calls it from its worker threads.
pub trait Progress: Sync {
    /// Work of `total` units begins (for the workspace: (node, branch)
    /// pairs); `what` names it (the method).
    fn start(&self, _what: &str, _total: u64) {}
    /// `done` more units are finished.
    fn advance(&self, _done: u64) {}
    /// The work ended.
    fn finish(&self) {}
}

/// No progress reporting.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
