//! `hyrecro`, the command line: see `hyrecro --help` and the README.
//!
//! The binary parses arguments into the library's plain job structs (robot,
//! scene, options, trajectory request, sink) and calls it; nothing of the
//! model lives here.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // `{:#}` prints the error and its causes, each once.
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
