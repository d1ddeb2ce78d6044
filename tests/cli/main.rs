//! The kestrel binary as a user runs it, one module per command or concern, in one test
//! binary (each test binary links the whole simulator).

mod common;
mod config_errors;
mod determinism;
mod gait;
mod gait_determinism;
mod gradient;
mod hover;
mod hover_estimators;
mod hover_wind;
mod inspect;
#[cfg(feature = "mpi")]
mod mpi;
mod reliability;
mod replay;
