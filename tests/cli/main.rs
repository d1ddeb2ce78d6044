//! The kestrel binary as a user runs it, one module per command or concern, in one test
//! binary (each test binary links the whole simulator). Its tests run as parallel threads of
//! one process, so each writes into a fresh `tempfile::tempdir()` of its own, never a fixed
//! name; where a test needs third-party robot files it reads them through
//! `kestrel_test_data`, which skips it (saying so) when `KESTREL_TEST_DATA` is unset.

mod common;
mod config_errors;
mod determinism;
mod export;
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
mod two_joint;
