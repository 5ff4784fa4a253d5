//! `hyrecro`: see `hyrecro --help` and the README.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = hyrecro::cli::Cli::parse();
    match hyrecro::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
