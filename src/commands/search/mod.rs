//! The search command every task shares (`kestrel hover`, `kestrel gait`): start or resume
//! a run, search with a checkpoint after every iteration, stop cleanly on a signal, and write
//! the run directory.
//!
//! A task plugs in through [`CliTask`]: a [`Task`] and the plot of its watched episode.
//! Everything about run directories, checkpoints, resuming, signals and failed rollouts
//! lives here, once, in three jobs: [`start`] (a new or resumed run), [`recorder`] (what
//! each iteration leaves on disk), [`finish`] (the held-out evaluation and the results).

mod finish;
mod recorder;
mod start;

use std::time::Instant;

use kestrel_optim::{Control, Evaluator, Finish, IterationRecord, LocalEvaluator, SearchState};
use kestrel_tasks::Task;

use crate::cli::SearchArgs;
use crate::commands::thread_pool;
use crate::error::{InputError, Interrupted, Signal};
use crate::interrupt::Interrupt;
use crate::plots::PlotError;
use crate::progress::Progress;
use start::Prepared;

/// What the command line adds to a task: the plot of its watched episode.
pub trait CliTask: Task {
    /// The plot's file name in the run directory.
    const PLOT: &'static str;

    /// The watched episode's plot, SVG.
    fn plot(watched: &Self::Watched) -> Result<String, PlotError>;
}

/// Runs `kestrel <task>` for task `T`.
pub fn run<T: CliTask>(args: &SearchArgs) -> anyhow::Result<()> {
    if args.print_config {
        return start::print_config::<T>(args);
    }
    let started = Instant::now();
    // Install first: from here on a signal stops the run cleanly instead of killing it.
    let interrupt = Interrupt::install()
        .map_err(|e| anyhow::anyhow!("cannot install the SIGINT/SIGTERM handlers: {e}"))?;
    let mut run = match &args.resume {
        Some(dir) => start::resume::<T>(dir, args)?,
        None => start::start::<T>(args)?,
    };
    let evaluator = LocalEvaluator::from_pool(thread_pool(args.threads)?);
    if !args.quiet {
        eprintln!("{}", run.banner(T::NAME, evaluator.threads()));
    }
    let seconds_before = run.recorder.checkpoint().seconds();
    let finish = search(&mut run, &evaluator, &interrupt, args.quiet)?;
    let total = run.task.search_config().iterations;
    let interrupted = |iterations_done| {
        interrupt.requested().map(|signal| Interrupted {
            signal,
            dir: run.dir.clone(),
            resume_command: format!("kestrel {} --resume {}", T::NAME, run.dir.display()),
            iterations_done,
            iterations: total,
        })
    };
    if let (Finish::Stopped, Some(stop)) = (finish, interrupted(run.search.state().iteration)) {
        // Rewritten synced: the checkpoint a user resumes from must survive a power loss too.
        run.recorder.write_synced()?;
        return Err(stop.into());
    }
    let results = finish::evaluate(&run, &evaluator)?;
    // A signal during the evaluation: stop before writing results (a resume redoes it).
    if let Some(stop) = interrupted(total) {
        return Err(stop.into());
    }
    let wall_seconds = seconds_before + started.elapsed().as_secs_f64();
    finish::write(&run, &evaluator, &results, wall_seconds)?;
    if !args.quiet {
        finish::report(&run, &results, started.elapsed().as_secs_f64());
    }
    Ok(())
}

/// The search itself: iterations until done, a failure, or a signal.
fn search<T: CliTask>(
    run: &mut Prepared<T>,
    evaluator: &dyn Evaluator,
    interrupt: &Interrupt,
    quiet: bool,
) -> anyhow::Result<Finish> {
    let Prepared {
        task,
        dir,
        search,
        recorder,
        ..
    } = run;
    let total = task.search_config().iterations;
    let mut progress = Progress::new(total, search.state().iteration, quiet);
    let session = Instant::now();
    let mut failure: Option<anyhow::Error> = None;
    let mut on_iteration = |record: &IterationRecord, state: &SearchState| {
        let outcome = non_finite(task.param_names(), record, state, dir)
            .map_or_else(|| recorder.record(record, state), Err);
        if let Err(e) = outcome {
            failure = Some(e);
            return Control::Stop;
        }
        progress.update(record, session.elapsed().as_secs_f64());
        if interrupt.requested().is_some() {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let finish = interrupt.while_watching(quiet, signal_note, || {
        if interrupt.requested().is_some() {
            Ok(Finish::Stopped)
        } else {
            search.run(evaluator, task.objective(), &mut on_iteration)
        }
    })?;
    progress.finish();
    match failure {
        Some(e) => Err(e),
        None => Ok(finish),
    }
}

/// A non-finite parameter would poison every later iteration and params.toml: the search
/// stops before it reaches the checkpoint, which keeps the last finite state.
fn non_finite(
    names: &[&str],
    record: &IterationRecord,
    state: &SearchState,
    dir: &std::path::Path,
) -> Option<anyhow::Error> {
    let j = state.theta.iter().position(|v| !v.is_finite())?;
    Some(anyhow::anyhow!(
        "iteration {} of the search produced a non-finite parameter (`{}` = {}): the step is \
         too large for this task (see search.step_rule and search.step_size). {} keeps the \
         checkpoint of the {} iterations before; params.toml and summary.json are not written",
        record.iteration + 1,
        names.get(j).copied().unwrap_or("?"),
        state.theta[j],
        dir.display(),
        record.iteration
    ))
}

fn signal_note(signal: Signal) -> String {
    format!(
        "{} received: finishing the iteration in flight, then saving the checkpoint (press \
         Ctrl-C again to stop at once, losing that iteration)",
        signal.name()
    )
}

/// The search's own checks on a config, located like the config's own.
fn check_iterations(
    iterations: u64,
    source: &kestrel_config::ConfigSource,
) -> Result<(), InputError> {
    if iterations == 0 {
        return Err(source
            .error("search.iterations", "must be at least 1 (got 0)")
            .into());
    }
    Ok(())
}
