//! One module per command; each turns validated arguments into a result.

pub mod backend;
pub mod bench;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod eval;
pub mod export;
pub mod gait;
pub mod gradient;
pub mod hover;
pub mod inspect;
pub mod replay;
pub mod search;

use std::sync::Arc;

use crate::cli::Command;
use backend::Backend;

/// Runs `command` where `backend` says: this process, or its part of an MPI job.
pub fn run(command: &Command, backend: &Backend) -> anyhow::Result<()> {
    match backend {
        Backend::Local => run_local(command),
        #[cfg(feature = "mpi")]
        Backend::Mpi(mpi) if mpi.is_root() => distributed::run_root(command, mpi),
        #[cfg(feature = "mpi")]
        Backend::Mpi(mpi) => distributed::run_worker(command, mpi),
    }
}

/// Runs `command` in this process alone.
pub fn run_local(command: &Command) -> anyhow::Result<()> {
    match command {
        Command::Hover(args) => hover::run(args),
        Command::Gait(args) => gait::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Gradient(args) => gradient::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Replay(args) => replay::run(&args.run_dir, args.out.as_deref())
            .map(|page| println!("{}", page.display())),
        Command::Export(args) => export::run(args).map(|files| {
            for file in files {
                println!("{}", file.display());
            }
        }),
    }
}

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

pub use kestrel_run::{build_task, check_input_files, task_error};
