//! rayon pools created lazily, per process.
//!
//! `fork()` copies only the thread that called it: a child inherits a pool whose worker
//! threads do not exist in it, and the first job queued there waits forever. So no pool is
//! made before it is needed, and a pool made by another process (the parent of a fork: a
//! `multiprocessing` worker, an `AsyncVectorEnv` child) is never used: each process builds its
//! own the first time it asks. rayon's global pool is never used.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use kestrel_optim::LocalEvaluator;
use pyo3::PyResult;

use crate::errors::{runtime_error, value_error};

/// The pools of the process that made them, by thread count.
struct Pools {
    pid: u32,
    by_threads: HashMap<usize, Arc<rayon::ThreadPool>>,
}

static POOLS: Mutex<Option<Pools>> = Mutex::new(None);

/// The thread count a `threads=None` argument means: one per core.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// This process's pool of `threads` workers (`None`: one per core), built on first use.
pub fn pool(threads: Option<usize>) -> PyResult<Arc<rayon::ThreadPool>> {
    let threads = threads.unwrap_or_else(default_threads);
    if threads == 0 {
        return Err(value_error("threads must be at least 1 (got 0)"));
    }
    let pid = std::process::id();
    // The lock is only held for a lookup or a pool's construction, never while a pool runs.
    let mut pools = POOLS.lock().unwrap_or_else(|e| e.into_inner());
    if pools.as_ref().is_some_and(|p| p.pid != pid) {
        // Inherited across a fork: the pools' threads are not in this process. Dropping them
        // would signal threads that do not exist, so they are leaked instead.
        std::mem::forget(pools.take());
    }
    let pools = pools.get_or_insert_with(|| Pools {
        pid,
        by_threads: HashMap::new(),
    });
    if let Some(pool) = pools.by_threads.get(&threads) {
        return Ok(Arc::clone(pool));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("kestrel-rl-{i}"))
        .build()
        .map_err(|e| runtime_error(format!("cannot start {threads} worker threads: {e}")))?;
    let pool = Arc::new(pool);
    pools.by_threads.insert(threads, Arc::clone(&pool));
    Ok(pool)
}

/// A local evaluator on this process's pool of `threads` workers.
pub fn evaluator(threads: Option<usize>) -> PyResult<LocalEvaluator> {
    Ok(LocalEvaluator::from_pool(pool(threads)?))
}
