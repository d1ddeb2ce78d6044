//! One module per command; each turns validated arguments into a result.

pub mod bench;
pub mod eval;
pub mod gait;
pub mod gradient;
pub mod hover;
pub mod inspect;
pub mod replay;
pub mod search;

use std::sync::Arc;

use kestrel_config::ConfigSource;
use kestrel_tasks::{Task, TaskError};

use crate::error::InputError;

/// A rayon pool of `threads` workers (all cores when `None`).
pub fn thread_pool(threads: Option<u16>) -> anyhow::Result<Arc<rayon::ThreadPool>> {
    let n = threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| anyhow::anyhow!("cannot start {n} worker threads: {e}"))?;
    Ok(Arc::new(pool))
}

/// The task for `config`, its config errors located in the config's `source`.
pub fn build_task<T: Task>(config: T::Config, source: &ConfigSource) -> Result<T, InputError> {
    T::new(config).map_err(|e| match e {
        TaskError::Config(e) => source.locate(e).into(),
        other => InputError::new(other.to_string()),
    })
}
