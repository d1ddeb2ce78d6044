//! What ends a kestrel command, and with which exit code.

use std::fmt;
use std::path::PathBuf;

/// Bad input: a config, parameter file or URDF that cannot be used. The message names the
/// file, the key or element, and what was expected. Exit code 2.
pub use kestrel_run::InputError;

/// A termination signal the run stopped for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// SIGINT: Ctrl-C on a terminal.
    Interrupt,
    /// SIGTERM: `kill PID`, a job scheduler's time limit, a container stopping.
    Terminate,
    /// SIGUSR1: what `mpirun` forwards to its ranks without killing them (README, "On a
    /// cluster"), so a distributed run can be stopped with its checkpoint.
    User1,
    /// SIGUSR2: as SIGUSR1.
    User2,
}

impl Signal {
    /// The signal's conventional name.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Interrupt => "SIGINT",
            Signal::Terminate => "SIGTERM",
            Signal::User1 => "SIGUSR1",
            Signal::User2 => "SIGUSR2",
        }
    }

    /// The exit code: 128 + the signal number, as a shell reports a process the signal
    /// killed, so scripts see the same code whether kestrel stopped cleanly or not.
    pub fn exit_code(self) -> u8 {
        match self {
            Signal::Interrupt => exit::SIGINT,
            Signal::Terminate => exit::SIGTERM,
            Signal::User1 => exit::SIGUSR1,
            Signal::User2 => exit::SIGUSR2,
        }
    }
}

/// A search stopped by a signal after writing its checkpoint. Exit code 130, 143, 138 or
/// 140.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Interrupted {
    /// What stopped it.
    pub signal: Signal,
    /// The run directory holding the checkpoint.
    pub dir: PathBuf,
    /// The command to continue, e.g. `kestrel hover --resume DIR`.
    pub resume_command: String,
    /// Iterations completed and saved.
    pub iterations_done: u64,
    /// Iterations configured.
    pub iterations: u64,
}

impl fmt::Display for Interrupted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "interrupted by {} after {} of {} iterations; the checkpoint in {} holds them. \
             Continue with: {}",
            self.signal.name(),
            self.iterations_done,
            self.iterations,
            self.dir.display(),
            self.resume_command
        )
    }
}

impl std::error::Error for Interrupted {}

/// Exit codes, documented in the README's "When things go wrong".
pub mod exit {
    /// Success.
    pub const OK: u8 = 0;
    /// The run failed for a reason other than its input (I/O, a search that produced
    /// non-finite parameters, a bug).
    pub const FAILURE: u8 = 1;
    /// Bad input: config, parameters, URDF, or a run directory that cannot be used as asked.
    pub const INPUT: u8 = 2;
    /// Stopped by SIGINT (Ctrl-C) after writing a checkpoint: 128 + 2.
    pub const SIGINT: u8 = 130;
    /// Stopped by SIGTERM after writing a checkpoint: 128 + 15.
    pub const SIGTERM: u8 = 143;
    /// Stopped by SIGUSR1 after writing a checkpoint: 128 + 10.
    pub const SIGUSR1: u8 = 138;
    /// Stopped by SIGUSR2 after writing a checkpoint: 128 + 12.
    pub const SIGUSR2: u8 = 140;
}

/// The exit code for an error a command returned.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let input = e.downcast_ref::<InputError>().is_some()
        || e.downcast_ref::<kestrel_config::ConfigError>().is_some()
        || e.downcast_ref::<kestrel_config::KeyError>().is_some()
        || e.downcast_ref::<kestrel_tasks::TaskError>().is_some();
    if input {
        exit::INPUT
    } else if let Some(i) = e.downcast_ref::<Interrupted>() {
        i.signal.exit_code()
    } else {
        exit::FAILURE
    }
}
