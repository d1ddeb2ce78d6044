//! Graceful stopping on SIGINT and SIGTERM, and on SIGUSR1 and SIGUSR2: the signals
//! `mpirun` forwards to its ranks without killing them.
//!
//! The first signal only raises the run's stop token: the run finishes the iteration in
//! flight and writes its checkpoint, and the command ends with
//! [`Interrupted`](crate::error::Interrupted). A second signal
//! ends the process at once with the same exit code: the checkpoint of the last completed
//! iteration is already on disk, so only the iteration in flight is lost.
//!
//! The handlers stay installed for the rest of the process: signal-hook cannot restore the
//! default action, and removing them would leave the signals ignored. Each run watches
//! afresh: a process that runs several searches (the CLI driver's own tests) starts
//! each one unsignalled.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use signal_hook::consts::{SIGINT, SIGTERM, SIGUSR1, SIGUSR2};

use crate::error::Signal;

/// Watches for SIGINT, SIGTERM, SIGUSR1 and SIGUSR2 (see the module docs).
#[derive(Clone, Debug)]
pub struct Interrupt {
    received: Arc<AtomicUsize>,
    /// Set by the first signal: the second one then exits the process.
    armed: Arc<AtomicBool>,
}

static INSTALLED: Mutex<Option<Interrupt>> = Mutex::new(None);

/// The signals that stop a run cleanly.
const WATCHED: [(i32, Signal); 4] = [
    (SIGINT, Signal::Interrupt),
    (SIGTERM, Signal::Terminate),
    (SIGUSR1, Signal::User1),
    (SIGUSR2, Signal::User2),
];

impl Interrupt {
    /// Installs the handlers (once per process; later calls return the same watcher, with
    /// any signal an earlier run received forgotten).
    pub fn install() -> std::io::Result<Self> {
        let mut installed = INSTALLED.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(existing) = &*installed {
            existing.received.store(0, Ordering::SeqCst);
            existing.armed.store(false, Ordering::SeqCst);
            return Ok(existing.clone());
        }
        let received = Arc::new(AtomicUsize::new(0));
        let armed = Arc::new(AtomicBool::new(false));
        for (signal, kind) in WATCHED {
            // Order matters: the shutdown action must run before the one that arms it, so
            // that the first signal only arms and the second one exits.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                i32::from(kind.exit_code()),
                Arc::clone(&armed),
            )?;
            signal_hook::flag::register_usize(signal, Arc::clone(&received), signal as usize)?;
            signal_hook::flag::register(signal, Arc::clone(&armed))?;
        }
        let watcher = Self { received, armed };
        // (Workers of an MPI job ignore SIGUSR1 and SIGUSR2: see `ignore_forwarded`.)
        *installed = Some(watcher.clone());
        Ok(watcher)
    }

    /// The run's stop token, raised by the first signal (after [`requested`](Self::requested)
    /// has it).
    pub fn token(&self) -> kestrel_run::StopToken {
        kestrel_run::StopToken::from_flag(Arc::clone(&self.armed))
    }

    /// The signal received so far, if any (the last one when several arrived).
    pub fn requested(&self) -> Option<Signal> {
        let received = self.received.load(Ordering::SeqCst);
        WATCHED
            .iter()
            .find(|(signal, _)| *signal as usize == received)
            .map(|&(_, kind)| kind)
    }
}

impl Interrupt {
    /// Runs `work`, printing `note(signal)` to stderr as soon as a signal arrives (the work
    /// itself only notices at its next check, which may be an iteration away), unless
    /// `quiet`.
    pub fn while_watching<R>(
        &self,
        quiet: bool,
        note: impl Fn(Signal) -> String + Sync,
        work: impl FnOnce() -> R,
    ) -> R {
        if quiet {
            return work();
        }
        /// Tells the watching thread to stop when dropped: also when `work` unwinds, which
        /// would otherwise leave the scope waiting for that thread forever.
        struct Done<'a>(&'a AtomicBool);
        impl Drop for Done<'_> {
            fn drop(&mut self) {
                self.0.store(true, Ordering::SeqCst);
            }
        }
        let done = AtomicBool::new(false);
        std::thread::scope(|scope| {
            scope.spawn(|| {
                while !done.load(Ordering::SeqCst) {
                    if let Some(signal) = self.requested() {
                        eprintln!("{}", note(signal));
                        return;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(50));
                }
            });
            let _done = Done(&done);
            work()
        })
    }
}

/// An MPI worker: ignores the SIGUSR1 and SIGUSR2 that `mpirun` forwards to every rank, so
/// that rank 0 alone acts on them (checkpoint and stop, which then stops the workers).
pub fn ignore_forwarded() -> std::io::Result<()> {
    for signal in [SIGUSR1, SIGUSR2] {
        signal_hook::flag::register(signal, Arc::new(AtomicBool::new(false)))?;
    }
    Ok(())
}
