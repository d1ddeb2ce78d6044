//! The search loop: estimate, step, record, repeat; checkpointable at every iteration.

use crate::step::scaled_step;
use crate::{
    AdamState, Estimator, Evaluator, Objective, OptimError, ParamSpace, RolloutCounts,
    SearchConfig, SeedStreams,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The complete state of a search between iterations: checkpoint it (it is serde
/// serialisable) and [`Search::resume`] it to continue exactly where it was. Together with
/// the config and the parameter space it determines the rest of the run, because every seed
/// is derived from (master seed, iteration) and nothing else.
///
/// Store it in a format that round-trips `f64` exactly (TOML; JSON through `serde_json`
/// with its `float_roundtrip` feature): a checkpoint one bit off resumes a different run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchState {
    /// Current parameters.
    pub theta: Vec<f64>,
    /// Adam's moments (empty unless the step rule is Adam).
    pub adam: AdamState,
    /// Iterations completed.
    pub iteration: u64,
    /// Rollouts run so far, with failures.
    pub counts: RolloutCounts,
}

/// One row of the search's history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// Index of this iteration (0-based).
    pub iteration: u64,
    /// Mean return of theta (before this iteration's step) on this iteration's scenarios.
    pub objective: f64,
    /// Norm of the estimated gradient in scale units.
    pub gradient_norm: f64,
    /// Norm of the step actually taken (after clamping) in scale units.
    pub step_norm: f64,
    /// Rollouts run so far in the whole run.
    pub rollouts: u64,
    /// Seconds since this `Search` value was created or resumed, plus any
    /// [`Search::with_seconds_offset`].
    pub seconds: f64,
    /// Rollouts of this iteration that the task ended early (crash, fall).
    pub terminated: u64,
    /// Rollouts of this iteration that diverged (NaN etc.).
    pub diverged: u64,
}

/// What the per-iteration callback asks of the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop after this iteration (the state stays valid for a checkpoint).
    Stop,
}

/// How [`Search::run`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finish {
    /// All configured iterations ran.
    Completed,
    /// The callback asked to stop.
    Stopped,
}

/// A policy search over one objective.
///
/// ```
/// use kestrel_optim::prelude::*;
/// use kestrel_optim::testing::NoisyQuadratic;
///
/// let objective = NoisyQuadratic::new(vec![1.0, -1.0], vec![1.0, 1.0], 0.1);
/// let config = SearchConfig { iterations: 30, ..SearchConfig::default() };
/// let mut search = Search::new(config, ParamSpace::unit(2), vec![0.0, 0.0]).unwrap();
/// let eval = LocalEvaluator::new(2).unwrap();
/// search.run(&eval, &objective, |record, _state| {
///     assert!(record.objective.is_finite());
///     Control::Continue
/// }).unwrap();
/// let theta = &search.state().theta;
/// assert!((theta[0] - 1.0).abs() < 0.2 && (theta[1] + 1.0).abs() < 0.2);
/// ```
#[derive(Clone, Debug)]
pub struct Search {
    config: SearchConfig,
    space: ParamSpace,
    seeds: SeedStreams,
    state: SearchState,
    estimator: Estimator,
    history: Vec<IterationRecord>,
    started: Instant,
    seconds_offset: f64,
}

impl Search {
    /// A search from `initial` (which must lie within the bounds).
    pub fn new(
        config: SearchConfig,
        space: ParamSpace,
        initial: Vec<f64>,
    ) -> Result<Self, OptimError> {
        let state = SearchState {
            theta: initial,
            adam: AdamState::default(),
            iteration: 0,
            counts: RolloutCounts::default(),
        };
        Self::resume(config, space, state)
    }

    /// Continue a search from a checkpointed `state`, with the config and space the run
    /// started with.
    pub fn resume(
        config: SearchConfig,
        space: ParamSpace,
        state: SearchState,
    ) -> Result<Self, OptimError> {
        let dim = space.dim();
        config.validate_for(dim)?;
        space.check("initial parameters", &state.theta)?;
        Ok(Self {
            seeds: SeedStreams::new(config.seed),
            estimator: Estimator::new(config.estimator_settings(dim)),
            config,
            space,
            state,
            history: Vec::new(),
            started: Instant::now(),
            seconds_offset: 0.0,
        })
    }

    /// Count history `seconds` from `seconds` instead of 0: a resumed run passes the time
    /// its checkpoint had recorded, so that its history continues the original's clock.
    /// (Time is kept out of [`SearchState`] so that a resumed state is byte-identical.)
    pub fn with_seconds_offset(mut self, seconds: f64) -> Self {
        self.seconds_offset = seconds;
        self
    }

    /// The state, for checkpoints.
    pub fn state(&self) -> &SearchState {
        &self.state
    }

    /// The config.
    pub fn config(&self) -> &SearchConfig {
        &self.config
    }

    /// The parameter space.
    pub fn space(&self) -> &ParamSpace {
        &self.space
    }

    /// The run's seed streams (for held-out seeds: `search.seeds().held_out_seeds(n)`).
    pub fn seeds(&self) -> &SeedStreams {
        &self.seeds
    }

    /// The rows recorded by this `Search` value (a resumed search starts a new history).
    pub fn history(&self) -> &[IterationRecord] {
        &self.history
    }

    /// Whether every configured iteration has run.
    pub fn is_finished(&self) -> bool {
        self.state.iteration >= self.config.iterations
    }

    /// Run one iteration: estimate at theta, step, record.
    pub fn step(
        &mut self,
        eval: &dyn Evaluator,
        objective: &dyn Objective,
    ) -> Result<IterationRecord, OptimError> {
        let iteration = self.state.iteration;
        let estimate = self.estimator.estimate(
            eval,
            objective,
            &self.space,
            &self.state.theta,
            &self.seeds,
            iteration,
            true,
        )?;
        let mut scaled = self.space.to_scaled(&estimate.gradient);
        // A task should score a diverged rollout with a finite penalty; if it did not, a
        // non-finite estimate must not poison theta: skip the step.
        if scaled.iter().any(|g| !g.is_finite()) {
            scaled.iter_mut().for_each(|g| *g = 0.0);
        }
        let dx = scaled_step(
            self.config.step_rule,
            self.config.scaled_step_size(),
            &self.config.adam(),
            &mut self.state.adam,
            &scaled,
        );
        let mut step_norm2 = 0.0;
        for (j, d) in dx.iter().enumerate() {
            let s = self.space.scale()[j];
            let old = self.state.theta[j];
            let new = self.space.clamp_coord(j, old + d * s);
            step_norm2 += ((new - old) / s).powi(2);
            self.state.theta[j] = new;
        }
        self.state.iteration += 1;
        self.state.counts += estimate.counts;
        let record = IterationRecord {
            iteration,
            objective: estimate.center_return.unwrap_or(f64::NAN),
            gradient_norm: crate::linalg::norm(&scaled),
            step_norm: step_norm2.sqrt(),
            rollouts: self.state.counts.rollouts,
            seconds: self.seconds_offset + self.started.elapsed().as_secs_f64(),
            terminated: estimate.counts.terminated,
            diverged: estimate.counts.diverged,
        };
        self.history.push(record.clone());
        Ok(record)
    }

    /// Run the remaining iterations, calling `callback` after each with its record and the
    /// new state (print progress, write a checkpoint); it may stop the search.
    pub fn run<F>(
        &mut self,
        eval: &dyn Evaluator,
        objective: &dyn Objective,
        mut callback: F,
    ) -> Result<Finish, OptimError>
    where
        F: FnMut(&IterationRecord, &SearchState) -> Control,
    {
        while !self.is_finished() {
            let record = self.step(eval, objective)?;
            if callback(&record, &self.state) == Control::Stop {
                return Ok(Finish::Stopped);
            }
        }
        Ok(Finish::Completed)
    }
}
