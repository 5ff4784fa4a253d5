//! `hyrecro`, the command line: see `hyrecro --help` and the README.
//!
//! The binary parses arguments into the library's plain job structs (robot,
//! scene, options, trajectory request, sink) and calls it; nothing of the
//! model lives here.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    // Stopped by Ctrl-C, SIGTERM (Slurm's scancel) or SIGHUP: the temporary
    // files of the outputs being written go too (outputs appear only once
    // complete), and the exit status is 130, as for an interrupt.
    let _ = ctrlc::set_handler(|| {
        hyrecro_core::files::remove_unfinished();
        std::process::exit(130);
    });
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
