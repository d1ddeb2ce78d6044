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
use crate::commands::backend::workers;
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

/// Makes the evaluator a run's batches go through, once the run's task is built (from
/// `--config` or from the checkpoint). A distributed evaluator (MPI ranks, Ray actors)
/// builds the same task in its other processes from `task.config()`, and addresses the
/// objectives by their place in `task.objectives()`.
pub type EvaluatorFactory<'a, T> = dyn Fn(&T) -> anyhow::Result<Box<dyn Evaluator>> + 'a;

/// Runs `kestrel <task>` for task `T` on the local rayon pool (`--threads`).
pub fn run<T: CliTask>(args: &SearchArgs) -> anyhow::Result<()> {
    run_with::<T>(args, &|_| {
        Ok(Box::new(LocalEvaluator::from_pool(thread_pool(
            args.threads,
        )?)))
    })
}

/// [`run`] with the evaluator `evaluator_for` makes.
pub fn run_with<T: CliTask>(
    args: &SearchArgs,
    evaluator_for: &EvaluatorFactory<'_, T>,
) -> anyhow::Result<()> {
    if args.print_config {
        return start::print_config::<T>(args);
    }
    let started = Instant::now();
    // Install first: from here on a signal stops the run cleanly instead of killing it.
    let interrupt = Interrupt::install().map_err(|e| {
        anyhow::anyhow!("cannot install the SIGINT/SIGTERM/SIGUSR1/SIGUSR2 handlers: {e}")
    })?;
    let mut run = match &args.resume {
        Some(dir) => start::resume::<T>(dir, args)?,
        None => start::start::<T>(args)?,
    };
    let evaluator = evaluator_for(&run.task)?;
    let evaluator = evaluator.as_ref();
    if !args.quiet {
        eprintln!("{}", run.banner(T::NAME, &workers(evaluator)));
    }
    let seconds_before = run.recorder.checkpoint().seconds();
    let finish = search(&mut run, evaluator, &interrupt, args.quiet)?;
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
    let results = finish::evaluate(&run, evaluator)?;
    // A signal during the evaluation: stop before writing results (a resume redoes it).
    if let Some(stop) = interrupted(total) {
        return Err(stop.into());
    }
    let wall_seconds = seconds_before + started.elapsed().as_secs_f64();
    finish::write(&run, evaluator, &results, wall_seconds)?;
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

#[cfg(test)]
mod tests {
    //! The driver with a task of its own: nothing in it is hover's or gait's.
    use super::*;
    use kestrel_config::{ConfigFile, ConfigKind, KeyError};
    use kestrel_optim::{Objective, ParamSpace, Rollout, RolloutStatus, SearchConfig};
    use kestrel_tasks::scene::Scene;
    use kestrel_tasks::{EpisodeLength, TaskError};
    use serde::{Deserialize, Serialize};

    #[derive(Clone, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct ToyConfig {
        task: ConfigKind,
        search: SearchConfig,
        initial: Vec<f64>,
    }

    impl ConfigFile for ToyConfig {
        // A stand-in: the driver only needs the config's kind to match the task's.
        const KIND: ConfigKind = ConfigKind::Gait;
        fn kind(&self) -> ConfigKind {
            self.task
        }
        fn validate(&self) -> Result<(), KeyError> {
            self.search.validate_for(2)
        }
    }

    /// Maximise -(x - 1)^2 - (y - 1)^2; beyond |x| > 3 the "simulation" blows up: NaN,
    /// reported as diverged with a finite penalty, as a task must.
    struct Parabola;

    impl Objective for Parabola {
        fn dim(&self) -> usize {
            2
        }
        fn rollout(&self, p: &[f64], _seed: u64) -> Rollout {
            if p[0].abs() > 3.0 {
                Rollout::new(-100.0, RolloutStatus::Diverged, 1)
            } else {
                Rollout::completed(-(p[0] - 1.0).powi(2) - (p[1] - 1.0).powi(2), 1)
            }
        }
    }

    struct Toy {
        config: ToyConfig,
        space: ParamSpace,
    }

    #[derive(Clone, Debug, Serialize)]
    struct ToyScore {
        objective: f64,
    }

    impl std::fmt::Display for ToyScore {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "objective {}", self.objective)
        }
    }

    #[derive(Serialize)]
    struct ToyEvaluation {
        objective: f64,
        initial_objective: f64,
    }

    impl std::fmt::Display for ToyEvaluation {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "toy: {}", self.objective)
        }
    }

    impl kestrel_tasks::Evaluation for ToyEvaluation {
        fn objectives(&self) -> [f64; 2] {
            [self.initial_objective, self.objective]
        }
    }

    struct ToyWatched(Vec<ToyScore>, Scene);

    impl kestrel_tasks::Watched for ToyWatched {
        type Row = ToyScore;
        fn rows(&self) -> &[ToyScore] {
            &self.0
        }
        fn scene(&self) -> &Scene {
            &self.1
        }
    }

    impl Task for Toy {
        const NAME: &'static str = "gait";
        type Config = ToyConfig;
        type Score = ToyScore;
        type Evaluation = ToyEvaluation;
        type Watched = ToyWatched;

        fn new(config: ToyConfig) -> Result<Self, TaskError> {
            Ok(Self {
                config,
                space: ParamSpace::unit(2),
            })
        }
        fn config(&self) -> &ToyConfig {
            &self.config
        }
        fn search_config(&self) -> &SearchConfig {
            &self.config.search
        }
        fn held_out_episodes(&self) -> usize {
            2
        }
        fn episode_length(&self) -> EpisodeLength {
            EpisodeLength::Steps(1)
        }
        fn param_names(&self) -> &'static [&'static str] {
            &["x", "y"]
        }
        fn space(&self) -> &ParamSpace {
            &self.space
        }
        fn initial(&self) -> &[f64] {
            &self.config.initial
        }
        fn objective(&self) -> &dyn Objective {
            &Parabola
        }
        fn objectives(&self) -> Vec<&dyn Objective> {
            vec![&Parabola]
        }
        fn score(&self, evaluator: &dyn Evaluator, params: &[f64], seeds: &[u64]) -> ToyScore {
            ToyScore {
                objective: evaluator.evaluate(&Parabola, params, seeds).mean_return,
            }
        }
        fn evaluate(
            &self,
            evaluator: &dyn Evaluator,
            initial: &[f64],
            theta: &[f64],
            seeds: &[u64],
        ) -> ToyEvaluation {
            ToyEvaluation {
                objective: self.score(evaluator, theta, seeds).objective,
                initial_objective: self.score(evaluator, initial, seeds).objective,
            }
        }
        fn watch(&self, params: &[f64], _seed: u64) -> Result<ToyWatched, TaskError> {
            let objective = Parabola.rollout(params, 0).episode_return;
            let scene = Scene {
                title: "toy".into(),
                ground_z: 0.0,
                ground_half_width: 1.0,
                grid_m: 1.0,
                bodies: Vec::new(),
                frames: Vec::new(),
            };
            Ok(ToyWatched(vec![ToyScore { objective }], scene))
        }
    }

    impl CliTask for Toy {
        const PLOT: &'static str = "toy.svg";
        fn plot(_: &ToyWatched) -> Result<String, PlotError> {
            Ok("<svg/>".into())
        }
    }

    #[test]
    fn a_task_of_its_own_runs_and_counts_diverged_rollouts() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let config = dir.join("toy.toml");
        // Central differences at x = 2.99 with eps 0.05 put one point beyond 3.
        std::fs::write(
            &config,
            "task = \"gait\"\ninitial = [2.99, 0.0]\n[search]\niterations = 5\nstep_rule = \
             \"fixed\"\nstep_size = 0.1\n",
        )
        .unwrap();
        let out = dir.join("run");
        let args = SearchArgs {
            config: Some(config),
            out: Some(out.clone()),
            resume: None,
            overrides: Vec::new(),
            threads: Some(2),
            force: false,
            quiet: true,
            print_config: false,
        };
        run::<Toy>(&args).unwrap();
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["task"], "gait");
        assert_eq!(summary["iterations"], 5);
        assert!(
            summary["diverged_rollouts"].as_u64().unwrap() > 0,
            "{summary}"
        );
        assert_eq!(summary["failed_rollouts"], summary["diverged_rollouts"]);
        let params = std::fs::read_to_string(out.join("params.toml")).unwrap();
        assert!(params.contains("task = \"gait\"") && params.contains("\nx = "));
        assert!(out.join("toy.svg").exists() && out.join("trajectory.csv").exists());
        // A completed run resumes to nothing.
        let resume = SearchArgs {
            config: None,
            out: None,
            resume: Some(out.clone()),
            ..args
        };
        let err = run::<Toy>(&resume).unwrap_err();
        assert!(err.downcast_ref::<InputError>().is_some(), "{err}");
    }
}
