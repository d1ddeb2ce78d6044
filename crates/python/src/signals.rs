//! SIGINT and SIGTERM during a search, and only during it.
//!
//! The CLI's driver installs its own handlers (the first Ctrl-C finishes the iteration in
//! flight and saves the checkpoint, a second one exits the process) and keeps them for the
//! rest of the process. In a Python session that would outlive the search: a Jupyter
//! kernel interrupted twice, long after, would exit. So a search runs with kestrel's
//! handlers in place and gives the signals back to Python's handlers when it returns.

use std::sync::Mutex;

const SIGNALS: [libc::c_int; 2] = [libc::SIGINT, libc::SIGTERM];

/// The handlers (signal actions) of SIGINT and SIGTERM.
#[derive(Clone, Copy)]
struct Handlers([libc::sigaction; 2]);

// SAFETY: a sigaction is plain data (a function address, flags and a signal mask).
unsafe impl Send for Handlers {}

impl Handlers {
    fn current() -> Self {
        Self(SIGNALS.map(|signal| {
            // SAFETY: a null new action only reads the current one into `old`.
            unsafe {
                let mut old: libc::sigaction = std::mem::zeroed();
                libc::sigaction(signal, std::ptr::null(), &mut old);
                old
            }
        }))
    }

    fn install(&self) {
        for (signal, action) in SIGNALS.iter().zip(&self.0) {
            // SAFETY: `action` was read from sigaction for this very signal.
            unsafe {
                libc::sigaction(*signal, action, std::ptr::null_mut());
            }
        }
    }
}

/// kestrel's handlers once its driver has installed them (the first search of the process).
static KESTREL: Mutex<Option<Handlers>> = Mutex::new(None);

/// Runs `search` with kestrel's signal handlers, then restores the ones before it.
pub fn with_kestrel_handlers<R>(search: impl FnOnce() -> R) -> R {
    let before = Handlers::current();
    // From the second search on, the driver finds its handlers registered and does not
    // install them again: put them back for it.
    if let Some(handlers) = *lock() {
        handlers.install();
    }
    let result = search();
    *lock() = Some(Handlers::current());
    before.install();
    result
}

fn lock() -> std::sync::MutexGuard<'static, Option<Handlers>> {
    KESTREL.lock().unwrap_or_else(|e| e.into_inner())
}
