//! What a search optimises: the [`Objective`] and [`ExploringObjective`] traits and the
//! outcome of one rollout.

use serde::{Deserialize, Serialize};

/// How a rollout ended.
///
/// The task scores every rollout, failures included; the status only tells the search (and
/// its history) how often rollouts failed, so that a search that silently drifts into a
/// crashing region is visible.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RolloutStatus {
    /// The episode ran to its horizon.
    #[default]
    Completed,
    /// The task ended the episode early (a crash, a fall) and scored it.
    Terminated,
    /// The simulation produced nonsense (NaN, a body leaving the world); the task scored it
    /// with its failure penalty.
    Diverged,
}

/// Task-defined measurements of one rollout (a hover's squared position error, a gait's
/// speed and foot slip): what held-out scores average besides the return. Each task names
/// its slots; unused slots are 0.
pub type Metrics = [f64; Rollout::METRICS];

/// One rollout's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rollout {
    /// Sum of rewards over the episode (higher is better; costs are negative returns).
    pub episode_return: f64,
    /// How the episode ended.
    pub status: RolloutStatus,
    /// Control steps simulated.
    pub steps: u64,
    /// The task's measurements (all 0 for an objective that has none).
    pub metrics: Metrics,
}

impl Rollout {
    /// Slots in [`Rollout::metrics`].
    pub const METRICS: usize = 12;

    /// A rollout that ended as `status`, with no measurements.
    pub fn new(episode_return: f64, status: RolloutStatus, steps: u64) -> Self {
        Self {
            episode_return,
            status,
            steps,
            metrics: [0.0; Self::METRICS],
        }
    }

    /// A rollout that ran to its horizon.
    ///
    /// ```
    /// use kestrel_optim::{Rollout, RolloutStatus};
    /// let r = Rollout::completed(-1.5, 100);
    /// assert_eq!(r.status, RolloutStatus::Completed);
    /// ```
    pub fn completed(episode_return: f64, steps: u64) -> Self {
        Self::new(episode_return, RolloutStatus::Completed, steps)
    }

    /// The same rollout with `metrics` recorded.
    pub fn with_metrics(mut self, metrics: Metrics) -> Self {
        self.metrics = metrics;
        self
    }
}

/// A task to be searched: parameters and a scenario seed in, episode return out.
///
/// `rollout` must be a pure function of `(params, scenario_seed)`: the whole crate's
/// reproducibility (any thread count, checkpoint and resume) rests on it.
///
/// ```
/// use kestrel_optim::{Objective, Rollout};
///
/// /// Maximise -(x - 1)^2: no randomness at all.
/// struct Parabola;
/// impl Objective for Parabola {
///     fn dim(&self) -> usize { 1 }
///     fn rollout(&self, params: &[f64], _seed: u64) -> Rollout {
///         Rollout::completed(-(params[0] - 1.0).powi(2), 1)
///     }
/// }
/// assert_eq!(Parabola.rollout(&[1.0], 7).episode_return, 0.0);
/// ```
pub trait Objective: Sync {
    /// Number of parameters.
    fn dim(&self) -> usize;

    /// Run one episode of the deterministic policy `params` on scenario `scenario_seed`.
    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout;

    /// This objective as an [`ExploringObjective`], if it is one.
    ///
    /// The action-space likelihood-ratio estimator (`lr-action`) needs per-step scores, which
    /// only an exploring objective can give; a search chooses its estimator at run time from
    /// a config, so the capability is discovered at run time too. Implementors of
    /// [`ExploringObjective`] override this to return `Some(self)`.
    fn as_exploring(&self) -> Option<&dyn ExploringObjective> {
        None
    }

    /// This objective as a [`Differentiable`] one, if it is one: the `analytic` estimator
    /// needs it, and discovers it at run time as `lr-action` does its exploring objective.
    /// Implementors of [`Differentiable`] override this to return `Some(self)`.
    fn as_differentiable(&self) -> Option<&dyn Differentiable> {
        None
    }
}

/// A reference to an objective is an objective (so `&dyn Objective` and borrowed tasks can be
/// searched directly).
impl<T: Objective + ?Sized> Objective for &T {
    fn dim(&self) -> usize {
        (**self).dim()
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        (**self).rollout(params, scenario_seed)
    }

    fn as_exploring(&self) -> Option<&dyn ExploringObjective> {
        (**self).as_exploring()
    }

    fn as_differentiable(&self) -> Option<&dyn Differentiable> {
        (**self).as_differentiable()
    }
}

/// An objective whose return has an exact gradient with respect to the parameters for a
/// fixed scenario: the lecture's "analytical, deterministic, known dynamics" row, for the
/// `analytic` estimator and for users' own gradient-based optimisers.
///
/// `gradient` runs the same episode as [`Objective::rollout`] (same return, to rounding) and
/// writes `d return / d params` into `out` (natural units, `dim()` entries). Where the
/// return is not differentiable (a crash scored with a constant penalty), `out` is the
/// derivative of the smooth part and the rollout's status says what happened.
///
/// ```
/// use kestrel_optim::{Differentiable, Objective, Rollout};
///
/// struct Parabola;
/// impl Objective for Parabola {
///     fn dim(&self) -> usize { 1 }
///     fn rollout(&self, p: &[f64], _seed: u64) -> Rollout {
///         Rollout::completed(-(p[0] - 1.0).powi(2), 1)
///     }
///     fn as_differentiable(&self) -> Option<&dyn Differentiable> { Some(self) }
/// }
/// impl Differentiable for Parabola {
///     fn gradient(&self, p: &[f64], seed: u64, out: &mut [f64]) -> Rollout {
///         out[0] = -2.0 * (p[0] - 1.0);
///         self.rollout(p, seed)
///     }
/// }
/// let mut g = [0.0];
/// Parabola.gradient(&[3.0], 0, &mut g);
/// assert_eq!(g, [-4.0]);
/// ```
pub trait Differentiable: Objective {
    /// One episode of `params` on `scenario_seed`: its rollout, and the return's gradient in
    /// `out`.
    fn gradient(&self, params: &[f64], scenario_seed: u64, out: &mut [f64]) -> Rollout;
}

/// An objective whose policy can explore with Gaussian noise on its actions, for the
/// action-space likelihood-ratio estimator (REINFORCE).
///
/// `explore` runs the policy `u_t = mu_theta(s_t) + sigma * xi_t` with `xi_t ~ N(0, I)` drawn
/// from `exploration_seed`, on scenario `scenario_seed`, and records for every control step
/// the reward `r_t` (the consequence of `u_t`, so it must not depend on later actions) and the
/// score `grad_theta log pi_theta(u_t | s_t) = (J_mu(s_t))^T xi_t / sigma`.
///
/// ```
/// use kestrel_optim::{ExploredRollout, ExploringObjective, Objective, Rollout, ScenarioRng};
///
/// /// One-step bandit: action u = theta + sigma xi, reward -(u - 2)^2.
/// struct Bandit;
/// impl Objective for Bandit {
///     fn dim(&self) -> usize { 1 }
///     fn rollout(&self, p: &[f64], _seed: u64) -> Rollout {
///         Rollout::completed(-(p[0] - 2.0).powi(2), 1)
///     }
///     fn as_exploring(&self) -> Option<&dyn ExploringObjective> { Some(self) }
/// }
/// impl ExploringObjective for Bandit {
///     fn explore(&self, p: &[f64], _s: u64, e: u64, sigma: f64, out: &mut ExploredRollout) {
///         out.clear(1);
///         let xi = ScenarioRng::new(e).normal();
///         let u = p[0] + sigma * xi;
///         out.push_step(-(u - 2.0).powi(2), &[xi / sigma]);
///     }
/// }
/// let mut out = ExploredRollout::default();
/// Bandit.explore(&[0.0], 1, 2, 0.1, &mut out);
/// assert_eq!(out.steps(), 1);
/// ```
pub trait ExploringObjective: Objective {
    /// Run one exploring episode, filling `out` (call [`ExploredRollout::clear`] first, then
    /// [`ExploredRollout::push_step`] per step; set `out.status` if the episode failed).
    fn explore(
        &self,
        params: &[f64],
        scenario_seed: u64,
        exploration_seed: u64,
        sigma: f64,
        out: &mut ExploredRollout,
    );
}

/// Per-step rewards and scores of one exploring rollout.
///
/// Buffers are kept between rollouts: the evaluator hands each worker the same
/// `ExploredRollout` every iteration, so once warm an exploring rollout allocates nothing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExploredRollout {
    /// Reward of each control step.
    pub rewards: Vec<f64>,
    /// Score vectors, row-major: `steps x dim`.
    pub scores: Vec<f64>,
    /// How the episode ended.
    pub status: RolloutStatus,
    dim: usize,
}

impl ExploredRollout {
    /// Empty the buffers (keeping their capacity) for a rollout with `dim` parameters.
    pub fn clear(&mut self, dim: usize) {
        self.rewards.clear();
        self.scores.clear();
        self.status = RolloutStatus::Completed;
        self.dim = dim;
    }

    /// Record one control step.
    ///
    /// # Panics
    /// If `score.len()` differs from the `dim` given to [`clear`](Self::clear).
    pub fn push_step(&mut self, reward: f64, score: &[f64]) {
        assert_eq!(
            score.len(),
            self.dim,
            "score length must equal the parameter count"
        );
        self.rewards.push(reward);
        self.scores.extend_from_slice(score);
    }

    /// Number of recorded steps.
    pub fn steps(&self) -> usize {
        self.rewards.len()
    }

    /// Parameter count the buffers were cleared for.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Score vector of step `t`.
    pub fn score(&self, t: usize) -> &[f64] {
        &self.scores[t * self.dim..(t + 1) * self.dim]
    }

    /// Sum of the recorded rewards.
    pub fn episode_return(&self) -> f64 {
        self.rewards.iter().sum()
    }
}
