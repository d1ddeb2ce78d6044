//! kestrel: policy search on rigid-body robot simulation, on the command line.
//!
//! This package is the `kestrel` command: arguments, signals, the progress bar, plots, the
//! replay page and bench. What it runs lives in the library crates, re-exported here:
//!
//! - [`config`] (kestrel-config): the key-error type and config files with overrides;
//! - [`sim`] (kestrel-sim): rapier worlds, URDF loading, the helicopter, the quadruped, the
//!   Env protocol and its episode loop;
//! - [`policies`] (kestrel-policies): the hover controller and the gait locus;
//! - [`optim`] (kestrel-optim): estimators, seeding, evaluators, the search;
//! - [`tasks`] (kestrel-tasks): the hover and gait tasks;
//! - [`run_dir`] and [`checkpoint`] (kestrel-run): a search run and its directory.

#![warn(missing_docs)]

pub use kestrel_config as config;
pub use kestrel_optim as optim;
pub use kestrel_policies as policies;
pub use kestrel_sim as sim;
pub use kestrel_tasks as tasks;

/// checkpoint.toml (kestrel-run's).
pub use kestrel_run::checkpoint;
/// The run directory's files (kestrel-run's).
pub use kestrel_run::dir as run_dir;

pub mod cli;
pub mod commands;
pub mod error;
pub mod interrupt;
pub mod plots;
pub mod progress;
pub mod replay;
