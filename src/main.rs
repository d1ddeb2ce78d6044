//! The `kestrel` command-line tool.

use std::process::ExitCode;

use clap::Parser;
use kestrel::cli::Cli;
use kestrel::commands;
use kestrel::commands::backend::Backend;
use kestrel::error::{exit, exit_code};

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Under an MPI launcher every rank parses the same arguments; the backend says whether
    // this one runs the command (rank 0) or serves it. MPI ends when the backend is dropped.
    let result =
        Backend::from_environment().and_then(|backend| commands::run(&cli.command, &backend));
    match result {
        Ok(()) => ExitCode::from(exit::OK),
        Err(e) => {
            // Input errors and interruptions carry a complete message; anything else gets
            // its chain of causes.
            if exit_code(&e) != exit::FAILURE {
                eprintln!("error: {e}");
            } else {
                eprintln!("error: {e:#}");
            }
            ExitCode::from(exit_code(&e))
        }
    }
}
