//! The command line: raw arguments parsed by clap into one struct per command.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::config::Override;

/// Policy search on rigid-body robot simulation.
#[derive(Debug, Parser)]
#[command(name = "kestrel", version, about, long_about = None)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// kestrel's commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Tune the helicopter hover controller.
    Hover(SearchArgs),
    /// Score saved parameters on held-out scenarios.
    Eval(EvalArgs),
    /// Measure simulator and rollout throughput.
    Bench(BenchArgs),
    /// Write a self-contained HTML page replaying a run's evaluation episode in 3D.
    Replay(ReplayArgs),
}

/// Arguments of `kestrel replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A run directory written by `kestrel hover` or `kestrel gait`.
    #[arg(value_name = "RUN_DIR")]
    pub run_dir: PathBuf,
    /// The page to write (default: RUN_DIR/replay.html).
    #[arg(long, value_name = "FILE.html")]
    pub out: Option<PathBuf>,
}

/// Arguments of a search command (`hover`, `gait`).
#[derive(Debug, Args)]
pub struct SearchArgs {
    /// The task config (TOML).
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Run directory to write (default: runs/<task>-<UTC time>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override a config key by its dotted path; VALUE is parsed as TOML.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Worker threads for rollouts (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Overwrite a completed run in --out.
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// Arguments of `kestrel eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The task config the parameters were tuned with.
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// A params.toml written by a run.
    #[arg(long, value_name = "FILE")]
    pub params: PathBuf,
    /// Held-out episodes (default: the config's eval.episodes).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub episodes: Option<u32>,
    /// Override a config key by its dotted path; VALUE is parsed as TOML.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `kestrel bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Measurement rounds; every figure is the median over them (each round measures
    /// everything once, interleaved, so a noisy neighbour hits all figures alike).
    #[arg(long, value_name = "N", default_value_t = 7, value_parser = clap::value_parser!(u16).range(1..))]
    pub rounds: u16,
    /// Threads for the all-threads figures (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}
