//! The command line: raw arguments parsed by clap into one struct per command.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use kestrel_config::Override;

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
    /// Tune the quadruped trot (Kohl & Stone's 12 gait parameters).
    Gait(SearchArgs),
    /// Score saved parameters on held-out scenarios.
    Eval(EvalArgs),
    /// Study the gradient estimators' error against the rollout budget on the hover task.
    Gradient(GradientArgs),
    /// Show what the loader makes of a URDF: links, joints, mass, legs, warnings.
    Inspect(InspectArgs),
    /// Measure simulator and rollout throughput.
    Bench(BenchArgs),
    /// Write a self-contained HTML page replaying a run's evaluation episode in 3D.
    Replay(ReplayArgs),
    /// Write a gait run's learned gait as what a robot plays: joint targets over one cycle
    /// at the control rate, the standing posture and transition, PD gains, torque limits.
    Export(ExportArgs),
}

/// Arguments of `kestrel export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A run directory written by `kestrel gait`.
    #[arg(value_name = "RUN_DIR")]
    pub run_dir: PathBuf,
    /// The files' format.
    #[arg(long, value_enum, default_value_t = ExportFormat::Csv)]
    pub format: ExportFormat,
    /// The directory to write (default: RUN_DIR/export).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// What `kestrel export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// trajectory.csv (a row per control step, a column per joint) and joints.csv.
    Csv,
    /// ROS 2: start.yaml and cycle.yaml (trajectory_msgs/msg/JointTrajectory) and
    /// joints.yaml (ros2_control-style gains and limits).
    #[value(name = "ros2-yaml")]
    Ros2Yaml,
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
    /// The task config (TOML). With --resume, optional: if given, it must match the run's.
    #[arg(long, value_name = "FILE", required_unless_present = "resume")]
    pub config: Option<PathBuf>,
    /// Run directory to write (default: runs/TASK-YYYYMMDDTHHMMSSZ).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the unfinished run in DIR from its checkpoint (after Ctrl-C, SIGTERM or a
    /// crash); ends exactly as the uninterrupted run would have.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "force"])]
    pub resume: Option<PathBuf>,
    /// Override a config key by its dotted path; VALUE is parsed as TOML.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Worker threads for rollouts (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Overwrite a completed or unfinished run in --out.
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
    /// Print the fully resolved config (the file, its defaults and every --set) as TOML and
    /// exit without running.
    #[arg(long, conflicts_with = "resume")]
    pub print_config: bool,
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

/// Arguments of `kestrel inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The robot file, URDF or MJCF (told apart by the root element, `<robot>` or `<mujoco>`;
    /// default with --config: its `robot.urdf` or `robot.mjcf`).
    #[arg(
        value_name = "ROBOT.urdf|ROBOT.xml",
        required_unless_present = "config"
    )]
    pub urdf: Option<PathBuf>,
    /// A gait config: show what `kestrel gait` derives under it (default: under the default
    /// config).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override a key of --config by its dotted path; VALUE is parsed as TOML.
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "config")]
    pub overrides: Vec<Override>,
    /// Print the report as JSON: {name, links, joints, mass_kg, mesh_hulls,
    /// meshes_not_loaded, legs: [{name, joints, foot}],
    /// warnings, derived (for a quadruped: {config, servos, default_gait, scales, ...}) or
    /// derived_error, rapier3d: {version, multibody_patch}}.
    #[arg(long)]
    pub json: bool,
    /// Repair invalid values (non-positive masses, non-physical inertias) with a warning
    /// instead of refusing the file (the loader's report; what `kestrel gait` derives follows
    /// the config's `env.repair`).
    #[arg(long)]
    pub repair: bool,
    /// Recompute implausible inertias from the collision geometry (the loader's report; what
    /// `kestrel gait` derives follows the config's `env.recompute_inertia`, on by default).
    #[arg(long)]
    pub recompute_inertia: bool,
}

/// Arguments of `kestrel gradient`.
#[derive(Debug, Args)]
pub struct GradientArgs {
    /// The study config (TOML, `task = "gradient"`).
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Directory for study.json and study.svg (default: runs/gradient-YYYYMMDDTHHMMSSZ).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override a config key by its dotted path; VALUE is parsed as TOML.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Worker threads for rollouts (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Print the report as JSON (`{reference, rows, fits}`) on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Overwrite a completed study in --out.
    #[arg(long)]
    pub force: bool,
    /// Print no progress, only the result and errors.
    #[arg(long)]
    pub quiet: bool,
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
