//! One module per command; each turns validated arguments into a result.

pub mod backend;
pub mod bench;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod eval;
pub mod gait;
pub mod gradient;
pub mod hover;
pub mod inspect;
pub mod replay;
pub mod search;

use std::sync::Arc;

use kestrel_config::{ConfigFile, ConfigSource};
use kestrel_tasks::{Task, TaskError};

use crate::cli::Command;
use crate::error::InputError;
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

/// Checks that every file `config` names exists; the error points at the key naming it.
pub fn check_input_files<C: ConfigFile>(
    config: &C,
    source: &ConfigSource,
) -> Result<(), InputError> {
    for (key, file) in config.input_files() {
        if !file.is_file() {
            return Err(source
                .error(
                    &key,
                    format!(
                        "names {}, which is not a file (a relative path in a config file is \
                         relative to that file; given with --set, to the current directory)",
                        file.display()
                    ),
                )
                .into());
        }
    }
    Ok(())
}

/// The task for `config`, its config errors located in the config's `source`.
pub fn build_task<T: Task>(config: T::Config, source: &ConfigSource) -> Result<T, InputError> {
    T::new(config).map_err(|e| task_error(e, source))
}

/// A task's refusal as the user sees it: a config error located in `source`.
pub fn task_error(e: TaskError, source: &ConfigSource) -> InputError {
    match e {
        TaskError::Config(e) => source.locate(e).into(),
        other => InputError::new(other.to_string()),
    }
}
