//! What a study runs: [`StudyConfig`], its defaults, checks and size.

use super::budget::{geometric_range, layout};
use super::cost;
use crate::{Method, Seeding};
use kestrel_config::{KeyError, Validate};
use serde::{Deserialize, Serialize};

/// What to study. Every key has a default; unknown keys are rejected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// Estimators to compare (not `kohl-stone`, whose step is not a gradient estimate).
    /// Default: forward, central, regression, lr-action, lr-parameter, analytic (skipped,
    /// with the reason in the report, for an objective without an exact gradient).
    pub estimators: Vec<Method>,
    /// Seedings to compare. Default: all three.
    pub seedings: Vec<Seeding>,
    /// Smallest rollout budget per estimate. Default 24.
    pub min_rollouts: usize,
    /// Largest rollout budget per estimate. Default 768.
    pub max_rollouts: usize,
    /// Budgets in the geometric range. Default 6.
    pub budgets: usize,
    /// Repetitions per (estimator, seeding, budget, eps), each with fresh seeds. Default 16.
    pub repetitions: usize,
    /// Perturbation sizes tried, in scale units (`eps` of the finite differences, `sigma`
    /// of lr-parameter). Default [0.003, 0.01, 0.03, 0.1, 0.3].
    pub eps_grid: Vec<f64>,
    /// Action exploration standard deviations tried for lr-action. Default [0.1].
    pub action_sigmas: Vec<f64>,
    /// Perturbations per estimate (regression m, lr-parameter pairs, lr-action
    /// explorations per scenario); default each method's own default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perturbations: Option<usize>,
    /// Scenarios of the reference gradient. Default 2000.
    pub reference_episodes: usize,
    /// eps of the finite-difference reference gradient, in scale units. Default 0.01.
    pub reference_eps: f64,
    /// What one analytic gradient counts for in rollouts when the analytic estimator is
    /// given a rollout budget. Unset (the default): the cost the study measures at theta
    /// (one thread, gradients against rollouts of the same scenarios, the median of
    /// interleaved rounds). Setting it makes the analytic rows independent of the
    /// machine's load; the measured cost is reported either way.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub analytic_cost: Option<f64>,
    /// Master seed. Default 0.
    pub seed: u64,
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            estimators: vec![
                Method::Forward,
                Method::Central,
                Method::Regression,
                Method::LrAction,
                Method::LrParameter,
                Method::Analytic,
            ],
            seedings: Seeding::ALL.to_vec(),
            min_rollouts: 24,
            max_rollouts: 768,
            budgets: 6,
            repetitions: 16,
            eps_grid: vec![0.003, 0.01, 0.03, 0.1, 0.3],
            action_sigmas: vec![0.1],
            perturbations: None,
            reference_episodes: 2000,
            reference_eps: 0.01,
            analytic_cost: None,
            seed: 0,
        }
    }
}

impl StudyConfig {
    /// Rollouts the study will run for an objective of `dim` parameters, the
    /// finite-difference reference included: size a study before starting it. With
    /// `differentiable` (the objective has an exact gradient), the analytic estimator's
    /// cost measurement is counted too; its gradients (the analytic reference's and the
    /// analytic rows') are not rollouts and come on top.
    ///
    /// ```
    /// use kestrel_optim::study::StudyConfig;
    /// let config = StudyConfig::default();
    /// assert!(config.planned_rollouts(12, false) > config.reference_episodes * 24);
    /// ```
    pub fn planned_rollouts(&self, dim: usize, differentiable: bool) -> usize {
        let budgets = geometric_range(self.min_rollouts, self.max_rollouts, self.budgets);
        let mut total = 2 * dim * self.reference_episodes;
        for &method in &self.estimators {
            if method == Method::Analytic {
                if differentiable {
                    total += cost::ROUNDS * cost::SCENARIOS;
                }
                continue;
            }
            let grid = match method {
                Method::LrAction => self.action_sigmas.len(),
                _ => self.eps_grid.len(),
            };
            let mut layouts: Vec<(usize, usize)> = budgets
                .iter()
                .map(|&b| layout(method, dim, b, self.perturbations))
                .collect();
            layouts.dedup();
            let per_seeding: usize = layouts
                .iter()
                .map(|&(k, p)| method.rollouts_per_estimate(dim, k, p))
                .sum();
            total += per_seeding * grid * self.repetitions * self.seedings.len();
        }
        total
    }
}

impl Validate for StudyConfig {
    /// Check the values; errors name the key relative to the study's section (a
    /// gradient config's `[gradient]`).
    fn validate(&self) -> Result<(), KeyError> {
        if self.estimators.is_empty() {
            return Err(KeyError::new("estimators", "must not be empty"));
        }
        if self.estimators.contains(&Method::KohlStone) {
            return Err(KeyError::new(
                "estimators",
                "must not contain `kohl-stone` (its step is not a gradient estimate); use \
                 forward, central, regression, lr-action, lr-parameter or analytic",
            ));
        }
        if self.seedings.is_empty() {
            return Err(KeyError::new("seedings", "must not be empty"));
        }
        if self.min_rollouts == 0 || self.min_rollouts > self.max_rollouts {
            return Err(KeyError::new(
                "min_rollouts",
                format!(
                    "must be at least 1 and at most max_rollouts {} (got {})",
                    self.max_rollouts, self.min_rollouts
                ),
            ));
        }
        if self.budgets == 0 {
            return Err(KeyError::new("budgets", "must be at least 1"));
        }
        if self.repetitions < 2 {
            return Err(KeyError::new("repetitions", "must be at least 2"));
        }
        for (name, grid) in [
            ("eps_grid", &self.eps_grid),
            ("action_sigmas", &self.action_sigmas),
        ] {
            if grid.is_empty() || grid.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(KeyError::new(
                    name,
                    "must be a non-empty list of values > 0",
                ));
            }
        }
        if self.reference_episodes < 2 {
            return Err(KeyError::new("reference_episodes", "must be at least 2"));
        }
        if !(self.reference_eps.is_finite() && self.reference_eps > 0.0) {
            return Err(KeyError::new("reference_eps", "must be > 0"));
        }
        if let Some(c) = self.analytic_cost.filter(|c| !(c.is_finite() && *c > 0.0)) {
            return Err(KeyError::new(
                "analytic_cost",
                format!("must be > 0 rollouts per gradient (got {c}); unset, it is measured"),
            ));
        }
        Ok(())
    }
}
