//! The engine's progress on the terminal (indicatif), when stderr is one.

use std::io::IsTerminal;

use hyrecro::workspace::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar on stderr, or nothing when `--quiet` or stderr is not a
/// terminal.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar that shows only if `enabled` and stderr is a terminal.
    pub fn new(enabled: bool) -> Self {
        if enabled && std::io::stderr().is_terminal() {
            Bar(ProgressBar::new(0))
        } else {
            Bar(ProgressBar::hidden())
        }
    }
}

impl Progress for Bar {
    fn start(&self, what: &str, total: u64) {
        self.0.set_length(total);
        self.0.set_position(0);
        self.0.set_style(
            ProgressStyle::with_template(
                "{msg:>24} [{bar:40.cyan/blue}] {pos}/{len} (node, branch) pairs  {elapsed_precise} eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        self.0.set_message(what.to_string());
    }

    fn advance(&self, done: u64) {
        self.0.inc(done);
    }

    fn finish(&self) {
        self.0.finish_and_clear();
    }
}
