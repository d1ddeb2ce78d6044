//! The search command every task shares (`kestrel hover`, `kestrel gait`): a kestrel-run
//! run with the terminal's face on it.
//!
//! A task plugs in through [`CliTask`]: a [`Task`] and the plot of its watched episode.
//! What a run is (its directory, checkpoints, resuming, stopping) is kestrel-run's; the CLI
//! adds the arguments, the signal handlers that raise the run's stop token, the progress
//! bar and the plots ([`face`]).

mod face;

use std::time::Instant;

use kestrel_optim::{Evaluator, LocalEvaluator};
use kestrel_run::{InputError, Outcome, RunError, RunSpec};
use kestrel_tasks::Task;

use crate::cli::SearchArgs;
use crate::commands::thread_pool;
use crate::error::{Interrupted, Signal};
use crate::interrupt::Interrupt;
use crate::plots::PlotError;
use face::Face;

/// What the command line adds to a task: the plot of its watched episode.
pub trait CliTask: Task {
    /// The plot's file name in the run directory.
    const PLOT: &'static str;

    /// The watched episode's plot, SVG.
    fn plot(watched: &Self::Watched) -> Result<String, PlotError>;
}

/// Makes the evaluator a run's batches go through, once the run's task is built (see
/// [`kestrel_run::EvaluatorFactory`]).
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
        return print_config::<T>(args);
    }
    // Install first: from here on a signal stops the run cleanly instead of killing it.
    let interrupt = Interrupt::install().map_err(|e| {
        anyhow::anyhow!("cannot install the SIGINT/SIGTERM/SIGUSR1/SIGUSR2 handlers: {e}")
    })?;
    let spec = spec(args, T::NAME)?;
    let factory = |task: &T| evaluator_for(task).map_err(run_error);
    let mut face = Face::<T>::new(args.quiet, Instant::now());
    let outcome = interrupt.while_watching(args.quiet, signal_note, || {
        kestrel_run::run::<T>(&spec, &factory, &mut face, &interrupt.token())
    });
    match outcome.map_err(from_run_error)? {
        Outcome::Completed { .. } => Ok(()),
        Outcome::Stopped {
            dir,
            iterations_done,
            iterations,
        } => {
            let signal = interrupt.requested().unwrap_or(Signal::Interrupt);
            Err(Interrupted {
                signal,
                resume_command: format!("kestrel {} --resume {}", T::NAME, dir.display()),
                dir,
                iterations_done,
                iterations,
            }
            .into())
        }
    }
}

/// The run `args` ask for.
fn spec(args: &SearchArgs, task: &str) -> Result<RunSpec, InputError> {
    Ok(match &args.resume {
        Some(dir) => RunSpec::Resume {
            dir: dir.clone(),
            config: args.config.clone(),
            overrides: args.overrides.clone(),
        },
        None => RunSpec::New {
            config: args.config.clone().ok_or_else(|| {
                InputError::new(format!(
                    "kestrel {task} needs --config FILE (or --resume DIR)"
                ))
            })?,
            overrides: args.overrides.clone(),
            out: args.out.clone(),
            force: args.force,
        },
    })
}

/// `--print-config`: the fully resolved config, and nothing run.
fn print_config<T: Task>(args: &SearchArgs) -> anyhow::Result<()> {
    let path = args
        .config
        .as_deref()
        .ok_or_else(|| InputError::new("--print-config needs --config FILE"))?;
    let (config, _) = kestrel_config::file::load::<T::Config>(path, &args.overrides)?;
    print!("{}", toml::to_string(&config)?);
    Ok(())
}

/// An evaluator the CLI could not make, as the run reports it: bad input stays bad input.
fn run_error(e: anyhow::Error) -> RunError {
    match e.downcast::<InputError>() {
        Ok(input) => RunError::Input(input),
        Err(e) => RunError::failed(format!("{e:#}")),
    }
}

/// A run's error as the CLI's: input errors keep exit code 2.
fn from_run_error(e: RunError) -> anyhow::Error {
    match e {
        RunError::Input(input) => input.into(),
        other => anyhow::anyhow!(other),
    }
}

fn signal_note(signal: Signal) -> String {
    format!(
        "{} received: finishing the iteration in flight, then saving the checkpoint (press \
         Ctrl-C again to stop at once, losing that iteration)",
        signal.name()
    )
}

#[cfg(test)]
mod tests {
    //! The driver with a task of its own: nothing in it is hover's or gait's.
    use super::*;
    use kestrel_config::{ConfigFile, ConfigKind, KeyError, Valid, Validate};
    use kestrel_optim::{
        EvaluatorError, Objective, ParamSpace, Rollout, RolloutStatus, SearchConfig,
    };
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
    }

    impl Validate for ToyConfig {
        fn validate(&self) -> Result<(), KeyError> {
            self.search.validate_for(2).map_err(|e| e.within("search"))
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
        config: Valid<ToyConfig>,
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

        fn new(config: Valid<ToyConfig>) -> Result<Self, TaskError> {
            Ok(Self {
                config,
                space: ParamSpace::unit(2),
            })
        }
        fn config(&self) -> &Valid<ToyConfig> {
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
        fn score(
            &self,
            evaluator: &dyn Evaluator,
            params: &[f64],
            seeds: &[u64],
        ) -> Result<ToyScore, EvaluatorError> {
            Ok(ToyScore {
                objective: evaluator.evaluate(&Parabola, params, seeds)?.mean_return,
            })
        }
        fn evaluate(
            &self,
            evaluator: &dyn Evaluator,
            initial: &[f64],
            theta: &[f64],
            seeds: &[u64],
        ) -> Result<ToyEvaluation, EvaluatorError> {
            Ok(ToyEvaluation {
                objective: self.score(evaluator, theta, seeds)?.objective,
                initial_objective: self.score(evaluator, initial, seeds)?.objective,
            })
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
