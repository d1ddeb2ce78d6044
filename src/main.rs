//! The `kestrel` command-line tool.

use std::process::ExitCode;

use clap::Parser;
use kestrel::cli::{Cli, Command};
use kestrel::commands;
use kestrel::error::{exit, exit_code};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Hover(args) => commands::hover::run(args),
        Command::Gait(args) => commands::gait::run(args),
        Command::Eval(args) => commands::eval::run(args),
        Command::Gradient(args) => commands::gradient::run(args),
        Command::Inspect(args) => commands::inspect::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Replay(args) => commands::replay::run(&args.run_dir, args.out.as_deref())
            .map(|page| println!("{}", page.display())),
    };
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
