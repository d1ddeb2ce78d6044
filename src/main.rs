//! The `kestrel` command-line tool.

use std::process::ExitCode;

use clap::Parser;
use kestrel::cli::{Cli, Command};
use kestrel::commands;
use kestrel::error::{InputError, exit};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Hover(args) => commands::hover::run(args),
        Command::Eval(args) => commands::eval::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Replay(args) => commands::replay::run(&args.run_dir, args.out.as_deref())
            .map(|page| println!("{}", page.display())),
    };
    match result {
        Ok(()) => ExitCode::from(exit::OK),
        Err(e) => {
            if let Some(input) = e.downcast_ref::<InputError>() {
                eprintln!("error: {input}");
                ExitCode::from(exit::INPUT)
            } else {
                eprintln!("error: {e:#}");
                ExitCode::from(exit::FAILURE)
            }
        }
    }
}
