//! The [`Task`] trait: what the command line, the Python package and a distributed
//! evaluator drive, whichever task it is.

use std::fmt::{Debug, Display};

use kestrel_config::{ConfigFile, Valid};
use kestrel_optim::{Evaluator, EvaluatorError, Objective, ParamSpace, SearchConfig, SeedStreams};
use serde::Serialize;

use crate::TaskError;
use crate::scene::Scene;

/// A task: built once from its config, it is searched, scored and watched.
///
/// Everything a task does is a pure function of its config, the parameters and a scenario
/// seed, so every process that builds the same config (an MPI rank, a Ray actor) runs the
/// same rollouts.
pub trait Task: Sized + Sync {
    /// The task's name: its command (`kestrel hover`), its configs' `task`, its params.toml's
    /// `task`.
    const NAME: &'static str;
    /// Its whole config file.
    type Config: ConfigFile + Clone;
    /// The held-out metrics of one parameter vector (what `kestrel eval` reports).
    type Score: Serialize + Clone + Debug + Display;
    /// The held-out evaluation of a finished run (summary.json's `eval`).
    type Evaluation: Evaluation;
    /// One episode recorded for trajectory.csv, the plots and the replay.
    type Watched: Watched;

    /// Builds the task from a config checked where it was built (read by
    /// [`kestrel_config::file::load`], or [`Valid::new`]): loads the robot, once. What is
    /// left to refuse is what the config alone cannot say (a robot file that does not load).
    ///
    /// A config that has not been checked does not reach it:
    ///
    /// ```compile_fail
    /// use kestrel_tasks::{HoverConfig, HoverTask, Task};
    ///
    /// let mut config = HoverConfig::default();
    /// config.env.substeps = 0;
    /// let task = HoverTask::new(config);
    /// ```
    ///
    /// ```
    /// use kestrel_config::Validate;
    /// use kestrel_tasks::HoverConfig;
    ///
    /// let mut config = HoverConfig::default();
    /// config.env.substeps = 0;
    /// assert_eq!(config.validated().unwrap_err().key, "env.substeps");
    /// ```
    fn new(config: Valid<Self::Config>) -> Result<Self, TaskError>;

    /// The config it was built from.
    fn config(&self) -> &Valid<Self::Config>;

    /// The config's `[search]`.
    fn search_config(&self) -> &SearchConfig;

    /// Held-out episodes a run is evaluated on (the config's `eval.episodes`).
    fn held_out_episodes(&self) -> usize;

    /// How long one episode is.
    fn episode_length(&self) -> EpisodeLength;

    /// The parameters' names, in vector order.
    fn param_names(&self) -> &'static [&'static str];

    /// The parameter space: scales (the unit of perturbations and steps) and bounds.
    fn space(&self) -> &ParamSpace;

    /// The initial parameters: the task's default with the config's `[initial]` applied.
    fn initial(&self) -> &[f64];

    /// What the search optimises.
    fn objective(&self) -> &dyn Objective;

    /// Every objective whose rollouts this task's batches run (the search's first, then the
    /// held-out variants, such as a robustness sweep's), in an order every process that
    /// builds the same config agrees on: what a distributed evaluator numbers them by.
    fn objectives(&self) -> Vec<&dyn Objective>;

    /// Scores `params` on `seeds`; an evaluator that cannot run the batch is an error.
    fn score(
        &self,
        evaluator: &dyn Evaluator,
        params: &[f64],
        seeds: &[u64],
    ) -> Result<Self::Score, EvaluatorError>;

    /// The held-out evaluation of a run: `initial` and `theta` on the same `seeds`, plus
    /// whatever else the task reports about the final parameters.
    fn evaluate(
        &self,
        evaluator: &dyn Evaluator,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
    ) -> Result<Self::Evaluation, EvaluatorError>;

    /// Runs and records one episode of `params` on scenario `seed`.
    fn watch(&self, params: &[f64], seed: u64) -> Result<Self::Watched, TaskError>;

    /// What a run should tell its user about how the task was set up: e.g. parameters the
    /// robot leaves no choice of, held fixed rather than searched. Told as warnings when a
    /// run starts; none by default.
    fn notes(&self) -> Vec<String> {
        Vec::new()
    }

    /// The robot's name, where the task has a robot worth naming in a summary.
    fn robot_name(&self) -> Option<&str> {
        None
    }

    /// The first `episodes` held-out scenario seeds of the config's master seed: never a
    /// seed the search uses.
    fn held_out_seeds(&self, episodes: usize) -> Vec<u64> {
        SeedStreams::new(self.search_config().seed).held_out_seeds(episodes)
    }

    /// [`score`](Self::score) on the first `episodes` held-out seeds, as `kestrel eval`
    /// reports it.
    fn score_report(
        &self,
        evaluator: &dyn Evaluator,
        params: &[f64],
        episodes: usize,
    ) -> Result<ScoreReport<Self::Score>, EvaluatorError> {
        let seeds = self.held_out_seeds(episodes);
        Ok(ScoreReport {
            task: Self::NAME,
            episodes,
            length: self.episode_length(),
            score: self.score(evaluator, params, &seeds)?,
        })
    }
}

/// A finished run's held-out evaluation.
pub trait Evaluation: Serialize + Display {
    /// The mean held-out return of the initial and of the final parameters.
    fn objectives(&self) -> [f64; 2];
}

/// A recorded episode.
pub trait Watched {
    /// One control step of trajectory.csv.
    type Row: Serialize;

    /// The rows, one per control step.
    fn rows(&self) -> &[Self::Row];

    /// The episode as a replay scene.
    fn scene(&self) -> &Scene;
}

/// How long one episode is: in control steps (hover) or seconds (gait).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum EpisodeLength {
    /// Control steps.
    #[serde(rename = "episode_steps")]
    Steps(u32),
    /// Seconds.
    #[serde(rename = "episode_s")]
    Seconds(f32),
}

impl Display for EpisodeLength {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EpisodeLength::Steps(n) => write!(f, "{n} steps"),
            EpisodeLength::Seconds(s) => write!(f, "{s} s"),
        }
    }
}

/// A score on held-out episodes, as `kestrel eval --json` prints it: `{task, episodes,
/// episode_steps | episode_s, objective, ...the task's metrics}`.
#[derive(Clone, Debug, Serialize)]
pub struct ScoreReport<S> {
    /// The task's name.
    pub task: &'static str,
    /// Held-out episodes.
    pub episodes: usize,
    /// Episode length.
    #[serde(flatten)]
    pub length: EpisodeLength,
    /// The score.
    #[serde(flatten)]
    pub score: S,
}

impl<S: Display> Display for ScoreReport<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}, {} held-out episodes of {}: {}",
            self.task, self.episodes, self.length, self.score
        )
    }
}
