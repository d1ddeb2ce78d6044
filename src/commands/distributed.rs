//! The commands over MPI (feature `mpi`): rank 0 runs the command as one process would,
//! with an evaluator over every rank; the other ranks build the same task from the config
//! rank 0 broadcasts and run their block of every batch.
//!
//! Rank 0 alone reads `--config` and `--resume`, owns the run directory, the checkpoints,
//! the progress and the signals. The other ranks read only the files the config names
//! (the URDF), at the same paths, and check that they hold what rank 0's hold.

use kestrel_config::{ConfigFile, Valid};
use kestrel_mpi::{Mpi, RankFailure, Session};
use kestrel_optim::{Evaluator, LocalEvaluator, Objective};
use kestrel_tasks::{GaitTask, HoverTask, Task};
use serde::{Deserialize, Serialize};

use crate::checkpoint::InputFile;
use crate::cli::{Command, SearchArgs};
use crate::commands::backend::Evaluators;
use crate::commands::search::{self, CliTask};
use crate::commands::{eval, gradient, thread_pool};
use crate::error::InputError;

/// Rank 0 of an MPI job: runs `command` as one process would, its batches over every rank.
pub fn run_root(command: &Command, mpi: &Mpi) -> anyhow::Result<()> {
    // Dropped last, whatever the command's outcome: it releases the workers.
    let session = Session::root(mpi);
    match command {
        Command::Hover(args) => search_on::<HoverTask>(args, &session),
        Command::Gait(args) => search_on::<GaitTask>(args, &session),
        Command::Eval(args) => eval::run_with(args, &session),
        Command::Gradient(args) => gradient::run_with(args, &session),
        Command::Bench(args) => crate::commands::bench::run_mpi(args, &session),
        other => crate::commands::run_local(other),
    }
}

/// Any other rank: serves rank 0's command.
pub fn run_worker(command: &Command, mpi: &Mpi) -> anyhow::Result<()> {
    crate::interrupt::ignore_forwarded()
        .map_err(|e| anyhow::anyhow!("cannot install the SIGUSR1/SIGUSR2 handlers: {e}"))?;
    match command {
        Command::Hover(args) => serve_task::<HoverTask>(mpi, args.threads),
        Command::Gait(args) => serve_task::<GaitTask>(mpi, args.threads),
        Command::Gradient(args) => serve_task::<HoverTask>(mpi, args.threads),
        Command::Eval(args) => match kestrel_config::file::peek_kind(&args.config) {
            Ok(kestrel_config::ConfigKind::Hover) => serve_task::<HoverTask>(mpi, args.threads),
            Ok(kestrel_config::ConfigKind::Gait) => serve_task::<GaitTask>(mpi, args.threads),
            Ok(other) => {
                refuse(
                    mpi,
                    format!("kestrel eval cannot score a {} config", other.name()),
                );
                Ok(())
            }
            Err(e) => {
                refuse(mpi, e.to_string());
                Ok(())
            }
        },
        Command::Bench(args) => crate::commands::bench::serve(args, mpi),
        // Rank 0 alone runs the commands that have no batches.
        Command::Inspect(_) | Command::Replay(_) | Command::Export(_) => Ok(()),
    }
}

fn search_on<T: CliTask>(args: &SearchArgs, session: &Session<'_>) -> anyhow::Result<()> {
    search::run_with::<T>(args, &|task| session.for_task(task, args.threads))
}

/// What rank 0 sends the workers of a task's command.
#[derive(Serialize, Deserialize)]
struct Setup {
    /// The task's config, complete (as a checkpoint keeps it).
    config: toml::Value,
    /// The files it names, fingerprinted on rank 0.
    inputs: Vec<InputFile>,
}

/// Rank 0: sends the task's config to the workers and makes the evaluator over every rank,
/// rank 0's own block on `threads` threads.
impl Evaluators for Session<'_> {
    fn for_task<T: Task>(
        &self,
        task: &T,
        threads: Option<u16>,
    ) -> anyhow::Result<Box<dyn Evaluator>> {
        evaluator_for(self, task, threads)
    }
}

fn evaluator_for<T: Task>(
    session: &Session<'_>,
    task: &T,
    threads: Option<u16>,
) -> anyhow::Result<Box<dyn Evaluator>> {
    let config = toml::Value::try_from(task.config())?;
    let inputs = task
        .config()
        .input_files()
        .into_iter()
        .map(|(key, path)| InputFile::read(&key, &path).map_err(|e| read_error(&key, &path, e)))
        .collect::<Result<Vec<_>, _>>()?;
    let setup = toml::to_string(&Setup { config, inputs })?;
    session
        .setup(setup.as_bytes())
        .map_err(|failures| setup_error(&failures))?;
    let local = LocalEvaluator::from_pool(thread_pool(threads)?);
    Ok(Box::new(session.evaluator(local, &task.objectives())))
}

fn read_error(key: &str, path: &std::path::Path, e: std::io::Error) -> InputError {
    InputError::new(format!(
        "`{key}` names {}: cannot read it: {e}",
        path.display()
    ))
}

/// The workers that could not build the task, as one input error: every rank needs the
/// same files at the same paths.
fn setup_error(failures: &[RankFailure]) -> InputError {
    let each: Vec<String> = failures
        .iter()
        .map(|f| format!("{}: {}", f.rank, f.message))
        .collect();
    InputError::new(format!(
        "{} of the MPI ranks could not build the task: {}. Every rank reads the files the \
         config names from the same path (a shared file system, or a copy at that path on \
         every node), with the same content as rank 0's",
        failures.len(),
        each.join("; ")
    ))
}

/// A worker of a `T` command: builds the task from rank 0's setup and serves its batches
/// until rank 0 ends the command.
pub fn serve_task<T: Task>(mpi: &Mpi, threads: Option<u16>) -> anyhow::Result<()> {
    let Some(setup) = kestrel_mpi::receive_setup(mpi) else {
        return Ok(());
    };
    serve_built(mpi, build::<T>(&setup, threads), T::objectives);
    Ok(())
}

/// A worker after rank 0's setup: tells rank 0 whether it could build what `built` holds;
/// if so, serves the objectives `objectives` takes from it on its pool until rank 0 ends the
/// command, and if not, waits for that end.
pub fn serve_built<S>(
    mpi: &Mpi,
    built: anyhow::Result<(S, LocalEvaluator)>,
    objectives: impl for<'s> Fn(&'s S) -> Vec<&'s dyn Objective>,
) {
    match built {
        Ok((source, local)) => {
            kestrel_mpi::report_setup(mpi, Ok(()));
            kestrel_mpi::serve(&objectives(&source), &local);
        }
        Err(e) => {
            kestrel_mpi::report_setup(mpi, Err(format!("{e:#}")));
            kestrel_mpi::wait_for_stop(mpi);
        }
    }
}

/// A worker of a command it cannot take part in (its config unreadable here): refuses
/// rank 0's setup with `why`, if one comes.
pub fn refuse(mpi: &Mpi, why: String) {
    if kestrel_mpi::receive_setup(mpi).is_some() {
        kestrel_mpi::report_setup(mpi, Err(why));
        kestrel_mpi::wait_for_stop(mpi);
    }
}

fn build<T: Task>(setup: &[u8], threads: Option<u16>) -> anyhow::Result<(T, LocalEvaluator)> {
    let setup: Setup = toml::from_str(std::str::from_utf8(setup)?)?;
    for input in &setup.inputs {
        check_same_file(input)?;
    }
    let config: T::Config = setup.config.try_into()?;
    let task = T::new(Valid::new(config)?)?;
    Ok((task, LocalEvaluator::from_pool(thread_pool(threads)?)))
}

/// The file `input` names must hold here what it holds on rank 0.
fn check_same_file(input: &InputFile) -> anyhow::Result<()> {
    let here = InputFile::read(&input.key, &input.path).map_err(|e| {
        anyhow::anyhow!(
            "`{}` names {}, which cannot be read on this node: {e}",
            input.key,
            input.path.display()
        )
    })?;
    anyhow::ensure!(
        here.bytes == input.bytes && here.fnv1a64 == input.fnv1a64,
        "`{}` names {}, which differs from rank 0's file ({} bytes here, {} there)",
        input.key,
        input.path.display(),
        here.bytes,
        input.bytes
    );
    Ok(())
}
