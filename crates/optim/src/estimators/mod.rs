//! Gradient estimators: what a search calls once per iteration to decide where to step.
//!
//! Every estimator evaluates a set of points around `theta` (or explores from it) on the
//! scenarios its [`Seeding`] prescribes and returns a gradient of the expected episode return
//! in natural parameter units. Point 0 of every batch is `theta` itself, scored on the
//! iteration's scenarios for the search's history.

mod analytic;
mod finite_difference;
mod kohl_stone;
mod likelihood_ratio;

use crate::{
    Evaluator, EvaluatorError, ExploredRollout, Objective, OptimError, ParamSpace, RolloutCounts,
    SeedStreams, Seeding,
};
use kestrel_config::KeyError;
use serde::{Deserialize, Serialize};

/// A gradient estimator (the config's `search.method`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Forward differences: `n + 1` points, `(U(theta + h e_j) - U(theta)) / h`.
    Forward,
    /// Central differences: `2n` points, `(U(theta + h e_j) - U(theta - h e_j)) / 2h`.
    #[default]
    Central,
    /// Least squares over `m >= n` random perturbations (the lecture's "generic points"):
    /// solve `U(theta_i) - U(theta) = (theta_i - theta)^T g`.
    Regression,
    /// Action-space likelihood ratio (REINFORCE) with per-step reward-to-go and a
    /// leave-one-out per-step baseline; needs an [`ExploringObjective`](crate::ExploringObjective).
    LrAction,
    /// Parameter-space likelihood ratio: Gaussian perturbations of theta in antithetic pairs.
    LrParameter,
    /// Kohl & Stone's search (ICRA 2004): random `+eps / 0 / -eps` policies, group averages.
    KohlStone,
    /// The exact gradient of each scenario's return (the lecture's "analytical" row), averaged
    /// over the scenarios; needs a [`Differentiable`](crate::Differentiable) objective.
    Analytic,
}

impl Method {
    /// All methods.
    pub const ALL: [Method; 7] = [
        Method::Forward,
        Method::Central,
        Method::Regression,
        Method::LrAction,
        Method::LrParameter,
        Method::KohlStone,
        Method::Analytic,
    ];

    /// The config name (`forward`, `central`, `regression`, `lr-action`, `lr-parameter`,
    /// `kohl-stone`, `analytic`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Forward => "forward",
            Method::Central => "central",
            Method::Regression => "regression",
            Method::LrAction => "lr-action",
            Method::LrParameter => "lr-parameter",
            Method::KohlStone => "kohl-stone",
            Method::Analytic => "analytic",
        }
    }

    /// The default perturbation count for `dim` parameters: regression `2 dim` points,
    /// kohl-stone 15 policies (the paper's t), lr-parameter `dim` antithetic pairs, lr-action
    /// 4 explorations per scenario; unused by forward, central and analytic.
    pub fn default_perturbations(self, dim: usize) -> usize {
        match self {
            Method::Forward | Method::Central | Method::Analytic => 0,
            Method::Regression => 2 * dim.max(1),
            Method::LrAction => 4,
            Method::LrParameter => dim.max(1),
            Method::KohlStone => 15,
        }
    }

    /// Rollouts per estimate for `dim` parameters, `episodes` scenarios and `perturbations`,
    /// not counting the extra scoring of `theta` that forward and regression do not need.
    pub fn rollouts_per_estimate(self, dim: usize, episodes: usize, perturbations: usize) -> usize {
        episodes
            * match self {
                Method::Forward => dim + 1,
                Method::Central => 2 * dim,
                Method::Regression => perturbations + 1,
                Method::LrAction => perturbations,
                Method::LrParameter => 2 * perturbations,
                Method::KohlStone => perturbations,
                Method::Analytic => 1,
            }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything an estimator needs to know besides the objective.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EstimatorSettings {
    /// Which estimator.
    pub method: Method,
    /// Which scenarios.
    pub seeding: Seeding,
    /// Scenarios per evaluated point (for lr-action: scenarios, each explored
    /// `perturbations` times).
    pub episodes: usize,
    /// Finite-difference / Kohl & Stone perturbation, in scale units.
    pub eps: f64,
    /// Regression points m, Kohl & Stone policies t, lr-parameter antithetic pairs,
    /// lr-action explorations per scenario.
    pub perturbations: usize,
    /// Exploration standard deviation: in scale units for lr-parameter, in action units for
    /// lr-action.
    pub sigma: f64,
}

impl EstimatorSettings {
    /// Settings for `method` with `perturbations` at its default for `dim` parameters.
    ///
    /// ```
    /// use kestrel_optim::{EstimatorSettings, Method, Seeding};
    /// let s = EstimatorSettings::new(Method::Regression, Seeding::Fixed, 4, 0.05, 0.1, 3);
    /// assert_eq!(s.perturbations, 6);
    /// assert!(s.validate(3).is_ok());
    /// ```
    pub fn new(
        method: Method,
        seeding: Seeding,
        episodes: usize,
        eps: f64,
        sigma: f64,
        dim: usize,
    ) -> Self {
        Self {
            method,
            seeding,
            episodes,
            eps,
            perturbations: method.default_perturbations(dim),
            sigma,
        }
    }

    /// Check the settings for an objective of `dim` parameters; errors name the config key.
    pub fn validate(&self, dim: usize) -> Result<(), KeyError> {
        if dim == 0 {
            return Err(KeyError::new(
                "objective",
                "must have at least one parameter",
            ));
        }
        if self.episodes == 0 {
            return Err(KeyError::new("episodes", "must be at least 1"));
        }
        let uses_eps = matches!(
            self.method,
            Method::Forward | Method::Central | Method::Regression | Method::KohlStone
        );
        if uses_eps && !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(KeyError::new(
                "eps",
                format!("must be > 0 (got {})", self.eps),
            ));
        }
        let uses_sigma = matches!(self.method, Method::LrAction | Method::LrParameter);
        if uses_sigma && !(self.sigma.is_finite() && self.sigma > 0.0) {
            return Err(KeyError::new(
                "sigma",
                format!("must be > 0 (got {})", self.sigma),
            ));
        }
        let p = self.perturbations;
        match self.method {
            Method::Regression if p < dim => Err(KeyError::new(
                "perturbations",
                format!("must be at least the parameter count {dim} for regression (got {p})"),
            )),
            Method::LrAction if p < 2 => Err(KeyError::new(
                "perturbations",
                format!(
                    "must be at least 2 for lr-action (explorations per scenario, for the \
                     leave-one-out baseline; got {p})"
                ),
            )),
            Method::LrParameter | Method::KohlStone if p < 1 => Err(KeyError::new(
                "perturbations",
                format!("must be at least 1 for {} (got {p})", self.method),
            )),
            _ => Ok(()),
        }
    }

    /// Rollouts per estimate (see [`Method::rollouts_per_estimate`]).
    pub fn rollouts(&self, dim: usize) -> usize {
        self.method
            .rollouts_per_estimate(dim, self.episodes, self.perturbations)
    }
}

/// One gradient estimate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Estimated gradient of the expected return, natural units (`dU/dtheta_j`).
    pub gradient: Vec<f64>,
    /// Mean return of theta on the iteration's scenarios, if it was scored.
    pub center_return: Option<f64>,
    /// Rollouts this estimate ran.
    pub counts: RolloutCounts,
}

/// A gradient estimator with its reusable buffers.
///
/// ```
/// use kestrel_optim::prelude::*;
/// use kestrel_optim::testing::NoisyQuadratic;
///
/// let objective = NoisyQuadratic::new(vec![1.0, -2.0], vec![1.0, 1.0], 0.0);
/// let space = ParamSpace::unit(2);
/// let settings = EstimatorSettings::new(Method::Central, Seeding::Fixed, 1, 0.01, 0.1, 2);
/// let mut estimator = Estimator::new(settings);
/// let eval = LocalEvaluator::new(1).unwrap();
/// let est = estimator
///     .estimate(&eval, &objective, &space, &[0.0, 0.0], &SeedStreams::new(1), 0, false)
///     .unwrap();
/// // The gradient of -(x - 1)^2 - (y + 2)^2 at 0 is (2, -4).
/// assert!((est.gradient[0] - 2.0).abs() < 1e-9 && (est.gradient[1] + 4.0).abs() < 1e-9);
/// ```
#[derive(Clone, Debug)]
pub struct Estimator {
    settings: EstimatorSettings,
    explored: Vec<ExploredRollout>,
    reward_to_go: Vec<Vec<f64>>,
    gradients: Vec<f64>,
}

/// What every estimator is given for one estimate.
pub(crate) struct Context<'a> {
    pub eval: &'a dyn Evaluator,
    pub objective: &'a dyn Objective,
    pub space: &'a ParamSpace,
    pub theta: &'a [f64],
    pub seeds: &'a SeedStreams,
    pub iteration: u64,
    pub settings: &'a EstimatorSettings,
    pub score_center: bool,
}

impl Context<'_> {
    /// Mean return of each point of `points` (row-major, point 0 = theta) on the iteration's
    /// scenarios; point 0 is only run when `need_center` or the center is to be scored.
    pub fn point_means(
        &self,
        points: &[f64],
        need_center: bool,
    ) -> Result<(Vec<f64>, RolloutCounts), EvaluatorError> {
        let dim = self.space.dim();
        let n_points = points.len() / dim;
        let plan = self.seeds.scenario_plan(
            self.settings.seeding,
            self.iteration,
            n_points,
            self.settings.episodes,
        );
        let run_center = need_center || self.score_center;
        self.eval
            .point_means(self.objective, points, n_points, &|p| {
                if p == 0 && !run_center {
                    &[]
                } else {
                    plan.seeds_for(p)
                }
            })
    }

    /// `theta + delta`, clamped into the bounds, appended to `points`; returns the actual
    /// displacement (perturbations respect bounds, and the estimators use what was actually
    /// evaluated).
    pub fn push_perturbed(&self, points: &mut Vec<f64>, delta: &[f64], actual: &mut [f64]) {
        for j in 0..self.theta.len() {
            let v = self.space.clamp_coord(j, self.theta[j] + delta[j]);
            actual[j] = v - self.theta[j];
            points.push(v);
        }
    }
}

impl Estimator {
    /// An estimator with `settings` (validate them first with
    /// [`EstimatorSettings::validate`]).
    pub fn new(settings: EstimatorSettings) -> Self {
        Self {
            settings,
            explored: Vec::new(),
            reward_to_go: Vec::new(),
            gradients: Vec::new(),
        }
    }

    /// The settings.
    pub fn settings(&self) -> &EstimatorSettings {
        &self.settings
    }

    /// Estimate the gradient at `theta` for iteration `iteration` of the run with seed
    /// streams `seeds`. With `score_center`, theta is also scored on the iteration's
    /// scenarios (`Estimate::center_return`).
    #[allow(clippy::too_many_arguments)]
    pub fn estimate(
        &mut self,
        eval: &dyn Evaluator,
        objective: &dyn Objective,
        space: &ParamSpace,
        theta: &[f64],
        seeds: &SeedStreams,
        iteration: u64,
        score_center: bool,
    ) -> Result<Estimate, OptimError> {
        let dim = objective.dim();
        if space.dim() != dim {
            return Err(OptimError::Dimension {
                what: "the parameter space".into(),
                got: space.dim(),
                dim,
            });
        }
        space.check("theta", theta)?;
        self.settings.validate(dim)?;
        let ctx = Context {
            eval,
            objective,
            space,
            theta,
            seeds,
            iteration,
            settings: &self.settings,
            score_center,
        };
        let estimate = match self.settings.method {
            Method::Forward => finite_difference::forward(&ctx),
            Method::Central => finite_difference::central(&ctx),
            Method::Regression => finite_difference::regression(&ctx),
            Method::LrParameter => likelihood_ratio::parameter(&ctx),
            Method::KohlStone => kohl_stone::estimate(&ctx),
            Method::Analytic => {
                let differentiable = objective
                    .as_differentiable()
                    .ok_or(OptimError::NotDifferentiable)?;
                analytic::estimate(&ctx, differentiable, &mut self.gradients)
            }
            Method::LrAction => {
                let exploring = objective.as_exploring().ok_or(OptimError::NotExploring)?;
                likelihood_ratio::action(
                    &ctx,
                    exploring,
                    &mut self.explored,
                    &mut self.reward_to_go,
                )
            }
        }?;
        // A fixed parameter is never stepped, whatever a method's estimate says of it.
        let mut estimate = estimate;
        for (j, g) in estimate.gradient.iter_mut().enumerate() {
            if space.is_fixed(j) {
                *g = 0.0;
            }
        }
        Ok(estimate)
    }
}
