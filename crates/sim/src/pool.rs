//! A pool of environments reused across rollouts, so that worlds are built once per worker.
//!
//! Building a rapier world costs allocations and tens of microseconds; resetting one costs
//! neither. Rollouts on rayon workers borrow an environment, reset it, fly it and put it back.
//! Which environment a rollout gets depends on scheduling, so this is only sound for
//! environments whose `reset` restores everything an episode depends on (the tasks' tests
//! check that reused and fresh environments fly bit-identical episodes).

use std::sync::Mutex;

/// Environments made on demand by a factory, handed out one per concurrent user.
///
/// ```
/// use kestrel_sim::EnvPool;
/// let pool = EnvPool::new(|| vec![0u8; 4]);
/// let first = pool.with(|buf| { buf[0] = 1; buf.len() });
/// assert_eq!(first, 4);
/// assert_eq!(pool.idle(), 1); // put back, to be reused
/// ```
pub struct EnvPool<E> {
    make: Box<dyn Fn() -> E + Send + Sync>,
    idle: Mutex<Vec<E>>,
}

impl<E: Send> EnvPool<E> {
    /// An empty pool that builds environments with `make` when none is idle.
    pub fn new(make: impl Fn() -> E + Send + Sync + 'static) -> Self {
        Self {
            make: Box::new(make),
            idle: Mutex::new(Vec::new()),
        }
    }

    /// Runs `f` on an idle environment (built if there is none) and puts it back after.
    ///
    /// The lock is held only to take and return the environment, never while `f` runs. If
    /// `f` panics the environment is dropped rather than returned half-stepped.
    pub fn with<R>(&self, f: impl FnOnce(&mut E) -> R) -> R {
        let taken = self.lock().pop();
        let mut env = taken.unwrap_or_else(|| (self.make)());
        let result = f(&mut env);
        self.lock().push(env);
        result
    }

    /// Adds `env` to the idle environments (one built to check a config, say).
    pub fn put(&self, env: E) {
        self.lock().push(env);
    }

    /// Environments built and currently idle.
    pub fn idle(&self) -> usize {
        self.lock().len()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<E>> {
        // A panic while the lock is held can only have happened in Vec::push/pop, which
        // leave the Vec valid: the poison carries no meaning here.
        self.idle
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

impl<E> std::fmt::Debug for EnvPool<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EnvPool").finish_non_exhaustive()
    }
}
