//! The `dynfts` command line: design, simulate and invert (see README.md).

use clap::Parser;
use dynfts::cli;

fn main() -> std::process::ExitCode {
    // A closed pipe (`dynfts simulate | head -1`) ends the process quietly, as it does
    // any Unix filter, instead of a panic in println!.
    // SAFETY: setting a signal's disposition to the default before any thread starts.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
