//! kestrel-run: a kestrel policy search as a run, for any face (the `kestrel` command, the
//! Python package, a program of your own).
//!
//! A run is a directory: config.toml and checkpoint.toml from the start, history.csv after
//! every iteration, then params.toml, trajectory.csv, the caller's own files (the CLI's
//! plots) and, last, summary.json ([`dir`]). [`run`] starts one from a [`RunSpec`] (a new
//! run, or the resumption of an unfinished one from its [`checkpoint`]), searches with a
//! checkpoint after every iteration, tells an [`Observer`] what it does, and stops cleanly
//! between iterations when the caller raises its [`StopToken`]. It installs no signal
//! handler and prints nothing: the face decides what a signal or Ctrl-C means and what the
//! user sees.
//!
//! ```no_run
//! use kestrel_optim::LocalEvaluator;
//! use kestrel_run::{Outcome, RunError, RunSpec, StopToken};
//! use kestrel_tasks::HoverTask;
//!
//! let spec = RunSpec::New {
//!     config: "configs/hover.toml".into(),
//!     overrides: Vec::new(),
//!     out: Some("runs/hover".into()),
//!     force: false,
//! };
//! let local = |_: &HoverTask| {
//!     let pool = LocalEvaluator::new(4).map_err(RunError::failed)?;
//!     Ok(Box::new(pool) as Box<_>)
//! };
//! match kestrel_run::run::<HoverTask>(&spec, &local, &mut (), &StopToken::new()) {
//!     Ok(Outcome::Completed { dir }) => println!("{}", dir.join("params.toml").display()),
//!     Ok(Outcome::Stopped { dir, .. }) => println!("resumable: {}", dir.display()),
//!     Err(e) => eprintln!("error: {e}"),
//! }
//! ```

#![warn(missing_docs)]

pub mod checkpoint;
pub mod dir;
mod error;
mod finish;
mod observer;
mod recorder;
mod spec;
mod start;

use std::path::{Path, PathBuf};
use std::time::Instant;

use kestrel_optim::{Control, Evaluator, Finish, IterationRecord, SearchState};
use kestrel_tasks::Task;

pub(crate) use error::cannot_write;
pub use error::{InputError, RunError};
pub use observer::{Finished, Observer, Started, StopToken, failed, progress_line, workers};
pub use spec::RunSpec;
pub use start::{build_task, check_input_files, task_error};

use start::Prepared;

/// How a run ended, when it did not fail.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The run directory is complete.
    Completed {
        /// The run directory.
        dir: PathBuf,
    },
    /// Stopped by the caller's [`StopToken`]; the checkpoint in `dir` holds the iterations
    /// done, and [`RunSpec::Resume`] continues the run.
    Stopped {
        /// The run directory.
        dir: PathBuf,
        /// Iterations completed and saved.
        iterations_done: u64,
        /// Iterations configured.
        iterations: u64,
    },
}

/// Makes the evaluator a run's batches go through, once the run's task is built (from its
/// config or from the checkpoint). A distributed evaluator (MPI ranks, Ray actors) builds
/// the same task in its other processes from `task.config()`, and addresses the objectives
/// by their place in `task.objectives()`.
pub type EvaluatorFactory<'a, T> = dyn Fn(&T) -> Result<Box<dyn Evaluator>, RunError> + 'a;

/// Runs `spec` for task `T`: its batches on the evaluator `evaluator_for` makes, its
/// progress told to `observer`, stopping between iterations once `stop` is raised.
pub fn run<T: Task>(
    spec: &RunSpec,
    evaluator_for: &EvaluatorFactory<'_, T>,
    observer: &mut dyn Observer<T>,
    stop: &StopToken,
) -> Result<Outcome, RunError> {
    let started = Instant::now();
    let mut run = match spec {
        RunSpec::New {
            config,
            overrides,
            out,
            force,
        } => start::start::<T>(config, overrides, out.as_deref(), *force)?,
        RunSpec::Resume {
            dir,
            config,
            overrides,
        } => start::resume::<T>(dir, config.as_deref(), overrides)?,
    };
    let evaluator = evaluator_for(&run.task)?;
    let evaluator = evaluator.as_ref();
    let checkpoint = run.recorder.checkpoint();
    let seconds_before = checkpoint.seconds();
    observer.started(&Started {
        dir: &run.dir,
        search: run.task.search_config(),
        resumed_at: checkpoint.resumed_at.last().copied(),
        first_iteration: run.search.state().iteration,
        evaluator,
    });
    for note in run.task.notes() {
        observer.warning(&note);
    }
    let finish = search(&mut run, evaluator, observer, stop);
    observer.search_ended();
    let total = run.task.search_config().iterations;
    let stopped = |iterations_done| Outcome::Stopped {
        dir: run.dir.clone(),
        iterations_done,
        iterations: total,
    };
    if finish? == Finish::Stopped {
        // Rewritten synced: the checkpoint a user resumes from must survive a power loss too.
        run.recorder.write_synced()?;
        return Ok(stopped(run.search.state().iteration));
    }
    let results = finish::evaluate(&run, evaluator, observer)?;
    // A stop during the evaluation: stop before writing results (a resume redoes it).
    if stop.is_raised() {
        return Ok(stopped(total));
    }
    let wall_seconds = seconds_before + started.elapsed().as_secs_f64();
    finish::write(&run, evaluator, &results, observer, wall_seconds)?;
    Ok(Outcome::Completed { dir: run.dir })
}

/// The search itself: iterations until done, a failure, or a stop.
fn search<T: Task>(
    run: &mut Prepared<T>,
    evaluator: &dyn Evaluator,
    observer: &mut dyn Observer<T>,
    stop: &StopToken,
) -> Result<Finish, RunError> {
    let Prepared {
        task,
        dir,
        search,
        recorder,
    } = run;
    if stop.is_raised() {
        return Ok(Finish::Stopped);
    }
    let mut failure: Option<RunError> = None;
    let mut on_iteration = |record: &IterationRecord, state: &SearchState| {
        let outcome = non_finite(task.param_names(), record, state, dir)
            .map_or_else(|| recorder.record(record, state), Err);
        if let Err(e) = outcome {
            failure = Some(e);
            return Control::Stop;
        }
        observer.iteration(record, state);
        if stop.is_raised() {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let finish = search.run(evaluator, task.objective(), &mut on_iteration);
    match failure {
        Some(e) => Err(e),
        None => finish.map_err(RunError::from),
    }
}

/// A non-finite parameter would poison every later iteration and params.toml: the search
/// stops before it reaches the checkpoint, which keeps the last finite state.
fn non_finite(
    names: &[&str],
    record: &IterationRecord,
    state: &SearchState,
    dir: &Path,
) -> Option<RunError> {
    let j = state.theta.iter().position(|v| !v.is_finite())?;
    Some(RunError::failed(format!(
        "iteration {} of the search produced a non-finite parameter (`{}` = {}): the step is \
         too large for this task (see search.step_rule and search.step_size). {} keeps the \
         checkpoint of the {} iterations before; params.toml and summary.json are not written",
        record.iteration + 1,
        names.get(j).copied().unwrap_or("?"),
        state.theta[j],
        dir.display(),
        record.iteration
    )))
}

// The README's examples run as doctests, so that what crates.io shows compiles.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
