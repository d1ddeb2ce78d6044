//! The search loop: estimate, step, record, repeat; checkpointable at every iteration.

use crate::backtrack::{Baseline, Tried, backtrack, first_step_scale, moved};
use crate::best::{Basis, BestIterate, Chosen, Keep, keep_better, selection_score};
use crate::step::scaled_step;
use crate::{
    AdamState, Estimator, Evaluator, EvaluatorError, Objective, OptimError, ParamSpace,
    RolloutCounts, ScenarioPlan, SearchConfig, SeedStreams, Seeding,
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
    /// The multiplier on the step rule's steps: 1 unless the first step was scaled to the
    /// objective (`first_step_gain`, see [`crate::backtrack`]).
    #[serde(default = "unit_scale")]
    pub step_scale: f64,
    /// theta's mean return on the scenarios the next iteration scores it on, where that is
    /// already known (`fixed` seeding, after a backtracking step was accepted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<f64>,
    /// The best iterate evaluated so far, when the run keeps the best (`keep = "best"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best: Option<BestIterate>,
}

fn unit_scale() -> f64 {
    1.0
}

impl SearchState {
    /// The state of a search that has not started, at `theta`.
    pub fn at(theta: Vec<f64>) -> Self {
        Self {
            theta,
            adam: AdamState::default(),
            iteration: 0,
            counts: RolloutCounts::default(),
            step_scale: 1.0,
            objective: None,
            best: None,
        }
    }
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
    /// Times this iteration's step was halved because it made theta's objective worse
    /// (`backtracks`); a step halved `backtracks` times and still worse is not taken.
    #[serde(default)]
    pub halvings: u32,
    /// The multiplier on the step rule's step that was tried last: the state's
    /// [`step_scale`](SearchState::step_scale), halved `halvings` times.
    #[serde(default = "unit_scale")]
    pub step_scale: f64,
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
        Self::resume(config, space, SearchState::at(initial))
    }

    /// Continue a search from a checkpointed `state`, with the config and space the run
    /// started with.
    pub fn resume(
        config: SearchConfig,
        space: ParamSpace,
        state: SearchState,
    ) -> Result<Self, OptimError> {
        let dim = space.dim();
        if dim == 0 {
            return Err(OptimError::invalid(
                "objective",
                "must have at least one parameter",
            ));
        }
        // A search is configured by its `[search]` section: its keys are named there.
        config
            .validate_for(dim)
            .map_err(|e| OptimError::from(e.within("search")))?;
        space.check("initial parameters", &state.theta)?;
        if let Some(best) = &state.best {
            space.check("best parameters", &best.theta)?;
        }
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

    /// Run one iteration: estimate at theta, keep theta if it is the best yet, step (with
    /// backtracking if configured), record.
    pub fn step(
        &mut self,
        eval: &dyn Evaluator,
        objective: &dyn Objective,
    ) -> Result<IterationRecord, OptimError> {
        let iteration = self.state.iteration;
        let known = self.state.objective.take();
        let estimate = self.estimator.estimate(
            eval,
            objective,
            &self.space,
            &self.state.theta,
            &self.seeds,
            iteration,
            known.is_none(),
        )?;
        let mut counts = estimate.counts;
        let center = known.or(estimate.center_return).unwrap_or(f64::NAN);
        counts += self.consider(eval, objective, center)?;
        let mut scaled = self.space.to_scaled(&estimate.gradient);
        // A task should score a diverged rollout with a finite penalty; if it did not, a
        // non-finite estimate must not poison theta: skip the step.
        if scaled.iter().any(|g| !g.is_finite()) {
            scaled.iter_mut().for_each(|g| *g = 0.0);
        }
        let mut dx = scaled_step(
            self.config.step_rule,
            self.config.scaled_step_size(),
            &self.config.adam(),
            &mut self.state.adam,
            &scaled,
        );
        if let (0, Some(gain)) = (iteration, self.config.first_step_gain) {
            self.state.step_scale *= first_step_scale(gain, center, &scaled, &dx);
        }
        // The schedule's multiplier joins the state's (first-step) one for this step only.
        let step_scale = self.state.step_scale * self.config.step_fraction(iteration);
        dx.iter_mut().for_each(|d| *d *= step_scale);
        let tried = self.take_step(eval, objective, center, dx)?;
        counts += tried.counts;
        self.state.theta = tried.theta;
        self.state.iteration += 1;
        self.state.counts += counts;
        let record = IterationRecord {
            iteration,
            objective: center,
            gradient_norm: crate::linalg::norm(&scaled),
            step_norm: tried.step_norm,
            rollouts: self.state.counts.rollouts,
            seconds: self.seconds_offset + self.started.elapsed().as_secs_f64(),
            terminated: counts.terminated,
            diverged: counts.diverged,
            halvings: tried.halvings,
            step_scale: step_scale * 0.5f64.powi(tried.halvings as i32),
        };
        self.history.push(record.clone());
        Ok(record)
    }

    /// Keeps theta as the best iterate if it is (`keep = "best"`): under `fixed` seeding by
    /// `center`, its score on the search's scenarios; otherwise by its score on the
    /// selection set, whose rollouts are returned.
    fn consider(
        &mut self,
        eval: &dyn Evaluator,
        objective: &dyn Objective,
        center: f64,
    ) -> Result<RolloutCounts, EvaluatorError> {
        if self.config.keep == Keep::Last {
            return Ok(RolloutCounts::default());
        }
        let (score, counts) = match Basis::of(self.config.seeding) {
            Basis::Search => (center, RolloutCounts::default()),
            Basis::Selection => selection_score(
                eval,
                objective,
                &self.config,
                &self.seeds,
                &self.state.theta,
            )?,
        };
        let candidate = BestIterate {
            theta: self.state.theta.clone(),
            iteration: self.state.iteration,
            objective: score,
        };
        keep_better(&mut self.state.best, candidate);
        Ok(counts)
    }

    /// Moves theta by `dx` (scale units): straight, or with backtracking against `center`,
    /// theta's score on this iteration's scenarios.
    fn take_step(
        &mut self,
        eval: &dyn Evaluator,
        objective: &dyn Objective,
        center: f64,
        dx: Vec<f64>,
    ) -> Result<Tried, EvaluatorError> {
        if self.config.backtracks == 0 || !center.is_finite() {
            let (theta, step_norm) = moved(&self.space, &self.state.theta, &dx);
            return Ok(Tried {
                theta,
                step_norm,
                objective: None,
                halvings: 0,
                counts: RolloutCounts::default(),
            });
        }
        let plan = self.center_plan(self.state.iteration);
        let from = Baseline {
            theta: &self.state.theta,
            objective: center,
            seeds: plan.seeds_for(0),
        };
        let tried = backtrack(
            eval,
            objective,
            &self.space,
            &from,
            dx,
            self.config.backtracks,
        )?;
        // Only under `fixed` seeding are the next iteration's scenarios these ones; if no try
        // was taken, theta and its score are as they were.
        if self.config.seeding == Seeding::Fixed {
            self.state.objective = Some(tried.objective.unwrap_or(center));
        }
        Ok(tried)
    }

    /// The scenarios theta is scored on at `iteration` (the estimate's point 0).
    fn center_plan(&self, iteration: u64) -> ScenarioPlan {
        self.seeds
            .scenario_plan(self.config.seeding, iteration, 1, self.config.episodes)
    }

    /// The iterate the run ends with (`keep`): the best evaluated, the final iterate
    /// included (scored here where it has not been: on the search's scenarios under `fixed`
    /// seeding, on the selection set otherwise), or the last.
    pub fn chosen(
        &self,
        eval: &dyn Evaluator,
        objective: &dyn Objective,
    ) -> Result<Chosen, EvaluatorError> {
        let last = |objective| BestIterate {
            theta: self.state.theta.clone(),
            iteration: self.state.iteration,
            objective,
        };
        if self.config.keep == Keep::Last {
            return Ok(Chosen {
                iterate: last(f64::NAN),
                keep: Keep::Last,
                basis: None,
                episodes: 0,
                counts: RolloutCounts::default(),
            });
        }
        let basis = Basis::of(self.config.seeding);
        let (score, counts, episodes) = match (basis, self.state.objective) {
            (Basis::Search, Some(known)) => (known, RolloutCounts::default(), self.config.episodes),
            (Basis::Search, None) => {
                let plan = self.center_plan(self.state.iteration);
                let e = eval.evaluate(objective, &self.state.theta, plan.seeds_for(0))?;
                (e.mean_return, e.counts, self.config.episodes)
            }
            (Basis::Selection, _) => {
                let (score, counts) = selection_score(
                    eval,
                    objective,
                    &self.config,
                    &self.seeds,
                    &self.state.theta,
                )?;
                (score, counts, self.config.selection_episodes())
            }
        };
        let mut best = self.state.best.clone();
        keep_better(&mut best, last(score));
        Ok(Chosen {
            // Nothing scored finite: the last iterate, as without bookkeeping.
            iterate: best.unwrap_or_else(|| last(score)),
            keep: Keep::Best,
            basis: Some(basis),
            episodes,
            counts,
        })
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
