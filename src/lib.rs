//! kestrel: policy search on rigid-body robot simulation.
//!
//! The command-line tool's library: config loading, the tasks (each an optim
//! [`Objective`](kestrel_optim::Objective) over a rapier simulation), and run directories.
//! The three crates it builds on are re-exported:
//!
//! - [`sim`] (kestrel-sim): rapier worlds, URDF loading, the helicopter, the Env trait;
//! - [`policies`] (kestrel-policies): the hover controller and the gait locus;
//! - [`optim`] (kestrel-optim): estimators, seeding, batched parallel rollouts, the search.

#![warn(missing_docs)]

pub use kestrel_optim as optim;
pub use kestrel_policies as policies;
pub use kestrel_sim as sim;

pub mod checkpoint;
pub mod cli;
pub mod commands;
pub mod config;
pub mod error;
pub mod interrupt;
pub mod plots;
pub mod progress;
pub mod replay;
pub mod run_dir;
pub mod tasks;
