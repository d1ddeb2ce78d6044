//! The gradient study behind `kestrel gradient`: how fast each estimator's error falls with
//! the number of rollouts, under each scenario seeding.
//!
//! The lecture's claims are about rates: with fixed random seeds finite differences converge
//! like `N^-1/2`; without, like `N^-1/4` to `N^-2/5`, because the best `eps` has to trade
//! bias against noise. To see a rate, each row uses the best `eps` of a grid for its `N`.

use crate::linalg::{cosine, norm};
use crate::{
    Estimator, EstimatorSettings, Evaluator, Job, Method, Objective, OptimError, ParamSpace,
    SeedStreams, Seeding,
};
use kestrel_config::KeyError;
use serde::{Deserialize, Serialize};

/// What to study. Every key has a default; unknown keys are rejected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// Estimators to compare (not `kohl-stone`, whose step is not a gradient estimate).
    /// Default: forward, central, regression, lr-action, lr-parameter.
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
    /// eps of the reference gradient, in scale units. Default 0.01.
    pub reference_eps: f64,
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
            seed: 0,
        }
    }
}

impl StudyConfig {
    /// Rollouts the study will run for an objective of `dim` parameters, reference
    /// included: size a study before starting it.
    ///
    /// ```
    /// use kestrel_optim::study::StudyConfig;
    /// let config = StudyConfig::default();
    /// assert!(config.planned_rollouts(12) > config.reference_episodes * 24);
    /// ```
    pub fn planned_rollouts(&self, dim: usize) -> usize {
        let budgets = geometric_range(self.min_rollouts, self.max_rollouts, self.budgets);
        let mut total = 2 * dim * self.reference_episodes;
        for &method in &self.estimators {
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

    /// Check the values; errors name the key under `gradient.`.
    pub fn validate(&self) -> Result<(), KeyError> {
        let key = |k: &str| format!("gradient.{k}");
        if self.estimators.is_empty() {
            return Err(KeyError::new(key("estimators"), "must not be empty"));
        }
        if self.estimators.contains(&Method::KohlStone) {
            return Err(KeyError::new(
                key("estimators"),
                "must not contain `kohl-stone` (its step is not a gradient estimate); use \
                 forward, central, regression, lr-action or lr-parameter",
            ));
        }
        if self.seedings.is_empty() {
            return Err(KeyError::new(key("seedings"), "must not be empty"));
        }
        if self.min_rollouts == 0 || self.min_rollouts > self.max_rollouts {
            return Err(KeyError::new(
                key("min_rollouts"),
                format!(
                    "must be at least 1 and at most max_rollouts {} (got {})",
                    self.max_rollouts, self.min_rollouts
                ),
            ));
        }
        if self.budgets == 0 {
            return Err(KeyError::new(key("budgets"), "must be at least 1"));
        }
        if self.repetitions < 2 {
            return Err(KeyError::new(key("repetitions"), "must be at least 2"));
        }
        for (name, grid) in [
            ("eps_grid", &self.eps_grid),
            ("action_sigmas", &self.action_sigmas),
        ] {
            if grid.is_empty() || grid.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(KeyError::new(
                    key(name),
                    "must be a non-empty list of values > 0",
                ));
            }
        }
        if self.reference_episodes < 2 {
            return Err(KeyError::new(
                key("reference_episodes"),
                "must be at least 2",
            ));
        }
        if !(self.reference_eps.is_finite() && self.reference_eps > 0.0) {
            return Err(KeyError::new(key("reference_eps"), "must be > 0"));
        }
        Ok(())
    }
}

/// The reference gradient every estimate is compared with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Always `central`.
    pub estimator: Method,
    /// Always `fixed` (on held-out scenarios no repetition uses).
    pub seeding: Seeding,
    /// Scenarios.
    pub episodes: usize,
    /// eps in scale units.
    pub eps: f64,
    /// Rollouts it took.
    pub rollouts: usize,
    /// Gradient in natural units.
    pub gradient: Vec<f64>,
    /// Gradient in scale units (what the RMSEs are measured in).
    pub scaled_gradient: Vec<f64>,
    /// Standard error of each scaled coordinate, from the spread over scenarios.
    pub standard_error: Vec<f64>,
    /// `sqrt(sum standard_error^2)`: RMSEs near this are limited by the reference itself.
    pub error_floor: f64,
}

/// One (estimator, seeding, budget) result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyRow {
    /// Estimator.
    pub estimator: Method,
    /// Seeding.
    pub seeding: Seeding,
    /// Rollouts per estimate.
    pub n: usize,
    /// Scenarios per point that budget gave.
    pub episodes: usize,
    /// The best eps (or sigma) of the grid for this budget.
    pub eps: f64,
    /// Root mean square over repetitions of the distance to the reference (scale units).
    pub rmse: f64,
    /// Mean over repetitions of the cosine to the reference.
    pub cosine: f64,
}

/// A least-squares fit of `ln rmse = intercept + slope ln n`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyFit {
    /// Estimator.
    pub estimator: Method,
    /// Seeding.
    pub seeding: Seeding,
    /// Fitted exponent (the lecture: -1/2 with fixed seeds).
    pub slope: f64,
    /// Fitted intercept.
    pub intercept: f64,
}

/// The whole study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyReport {
    /// The reference gradient.
    pub reference: Reference,
    /// One row per (estimator, seeding, budget).
    pub rows: Vec<StudyRow>,
    /// One fit per (estimator, seeding) with at least two budgets.
    pub fits: Vec<StudyFit>,
}

/// `count` integers spread geometrically from `min` to `max`, without duplicates.
///
/// ```
/// use kestrel_optim::study::geometric_range;
/// assert_eq!(geometric_range(10, 1000, 3), vec![10, 100, 1000]);
/// ```
pub fn geometric_range(min: usize, max: usize, count: usize) -> Vec<usize> {
    if count <= 1 || min >= max {
        return vec![min];
    }
    let ratio = (max as f64 / min as f64).powf(1.0 / (count - 1) as f64);
    let mut out: Vec<usize> = (0..count)
        .map(|i| (min as f64 * ratio.powi(i as i32)).round() as usize)
        .collect();
    out.dedup();
    out
}

/// Scenarios per point and perturbations for a budget of `budget` rollouts per estimate.
///
/// The perturbation count stays at its default and the scenarios grow with the budget,
/// except for lr-parameter: its error has a part from the random directions, which only
/// more pairs reduce, and a part from the scenarios, which only more scenarios reduce, so
/// both grow as `sqrt(budget / 2)`. A configured `perturbations` is kept fixed.
pub fn layout(
    method: Method,
    dim: usize,
    budget: usize,
    perturbations: Option<usize>,
) -> (usize, usize) {
    let perturbations = match (method, perturbations) {
        (_, Some(p)) => p,
        (Method::LrParameter, None) => ((budget as f64 / 2.0).sqrt().round() as usize).max(1),
        (_, None) => method.default_perturbations(dim),
    };
    let per_episode = method.rollouts_per_estimate(dim, 1, perturbations).max(1);
    let episodes = ((budget as f64 / per_episode as f64).round() as usize).max(1);
    (episodes, perturbations)
}

/// Least-squares line through `(x, y)`: `(slope, intercept)`.
pub fn fit_line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let slope = if sxx == 0.0 { 0.0 } else { sxy / sxx };
    (slope, my - slope * mx)
}

/// Central differences with `episodes` fixed held-out scenarios, with per-coordinate
/// standard errors from the spread of the per-scenario differences.
pub fn reference_gradient(
    eval: &dyn Evaluator,
    objective: &dyn Objective,
    space: &ParamSpace,
    theta: &[f64],
    episodes: usize,
    eps: f64,
    seed: u64,
) -> Result<Reference, OptimError> {
    space.check("theta", theta)?;
    let n = space.dim();
    let seeds = SeedStreams::new(seed).held_out_seeds(episodes);
    let mut points = Vec::with_capacity(2 * n * n);
    let mut widths = vec![0.0; n];
    for j in 0..n {
        let h = eps * space.scale()[j];
        let plus = space.clamp_coord(j, theta[j] + h);
        let minus = space.clamp_coord(j, theta[j] - h);
        widths[j] = plus - minus;
        for v in [plus, minus] {
            let mut p = theta.to_vec();
            p[j] = v;
            points.extend_from_slice(&p);
        }
    }
    let jobs: Vec<Job> = (0..2 * n)
        .flat_map(|point| seeds.iter().map(move |&seed| Job { point, seed }))
        .collect();
    let results = eval.rollouts(objective, &points, &jobs)?;
    let mut gradient = vec![0.0; n];
    let mut scaled = vec![0.0; n];
    let mut standard_error = vec![0.0; n];
    for j in 0..n {
        if widths[j] == 0.0 {
            continue;
        }
        let per_scenario: Vec<f64> = (0..episodes)
            .map(|k| {
                let plus = results[(2 * j) * episodes + k].episode_return;
                let minus = results[(2 * j + 1) * episodes + k].episode_return;
                (plus - minus) / widths[j]
            })
            .collect();
        let mean = per_scenario.iter().sum::<f64>() / episodes as f64;
        let var =
            per_scenario.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / (episodes - 1) as f64;
        gradient[j] = mean;
        scaled[j] = mean * space.scale()[j];
        standard_error[j] = (var / episodes as f64).sqrt() * space.scale()[j];
    }
    Ok(Reference {
        estimator: Method::Central,
        seeding: Seeding::Fixed,
        episodes,
        eps,
        rollouts: jobs.len(),
        gradient,
        scaled_gradient: scaled,
        error_floor: norm(&standard_error),
        standard_error,
    })
}

/// Run the study at `theta`.
///
/// ```
/// use kestrel_optim::prelude::*;
/// use kestrel_optim::study::{run_study, StudyConfig};
/// use kestrel_optim::testing::NoisyQuadratic;
///
/// let objective = NoisyQuadratic::new(vec![1.0], vec![1.0], 0.1);
/// let config = StudyConfig {
///     estimators: vec![Method::Central],
///     seedings: vec![Seeding::Fixed],
///     min_rollouts: 2, max_rollouts: 64, budgets: 3, repetitions: 4,
///     reference_episodes: 200,
///     ..StudyConfig::default()
/// };
/// let eval = LocalEvaluator::new(1).unwrap();
/// let report = run_study(&eval, &objective, &ParamSpace::unit(1), &[0.0], &config).unwrap();
/// assert_eq!(report.rows.len(), 3);
/// assert!(report.rows.iter().all(|r| r.cosine > 0.9));
/// ```
pub fn run_study(
    eval: &dyn Evaluator,
    objective: &dyn Objective,
    space: &ParamSpace,
    theta: &[f64],
    config: &StudyConfig,
) -> Result<StudyReport, OptimError> {
    run_study_with_progress(eval, objective, space, theta, config, |_| {})
}

/// [`run_study`], calling `progress` with each row as it is finished (a long study on a
/// real task takes minutes; the CLI shows them).
pub fn run_study_with_progress<F>(
    eval: &dyn Evaluator,
    objective: &dyn Objective,
    space: &ParamSpace,
    theta: &[f64],
    config: &StudyConfig,
    mut progress: F,
) -> Result<StudyReport, OptimError>
where
    F: FnMut(&StudyRow),
{
    config.validate()?;
    if config.estimators.contains(&Method::LrAction) && objective.as_exploring().is_none() {
        return Err(OptimError::NotExploring);
    }
    let reference = reference_gradient(
        eval,
        objective,
        space,
        theta,
        config.reference_episodes,
        config.reference_eps,
        config.seed,
    )?;
    let study = Study {
        eval,
        objective,
        space,
        theta,
        config,
        seeds: SeedStreams::new(config.seed),
        reference: &reference,
    };
    let mut rows = Vec::new();
    let mut fits = Vec::new();
    for &method in &config.estimators {
        for &seeding in &config.seedings {
            let series = study.series(method, seeding, &mut progress)?;
            let fitted: Vec<&StudyRow> = series
                .iter()
                .filter(|r| r.rmse > 0.0 && r.rmse.is_finite())
                .collect();
            if fitted.len() >= 2 {
                let x: Vec<f64> = fitted.iter().map(|r| (r.n as f64).ln()).collect();
                let y: Vec<f64> = fitted.iter().map(|r| r.rmse.ln()).collect();
                let (slope, intercept) = fit_line(&x, &y);
                fits.push(StudyFit {
                    estimator: method,
                    seeding,
                    slope,
                    intercept,
                });
            }
            rows.extend(series);
        }
    }
    Ok(StudyReport {
        reference,
        rows,
        fits,
    })
}

/// What every row of one study shares.
struct Study<'a> {
    eval: &'a dyn Evaluator,
    objective: &'a dyn Objective,
    space: &'a ParamSpace,
    theta: &'a [f64],
    config: &'a StudyConfig,
    seeds: SeedStreams,
    reference: &'a Reference,
}

impl Study<'_> {
    /// The best row of each budget for one estimator and seeding, in budget order, each
    /// passed to `progress` as it is finished.
    fn series(
        &self,
        method: Method,
        seeding: Seeding,
        progress: &mut dyn FnMut(&StudyRow),
    ) -> Result<Vec<StudyRow>, OptimError> {
        let config = self.config;
        let dim = self.space.dim();
        let budgets = geometric_range(config.min_rollouts, config.max_rollouts, config.budgets);
        let mut layouts: Vec<(usize, usize)> = budgets
            .iter()
            .map(|&b| layout(method, dim, b, config.perturbations))
            .collect();
        layouts.dedup();
        let grid = match method {
            Method::LrAction => &config.action_sigmas,
            _ => &config.eps_grid,
        };
        let mut rows = Vec::with_capacity(layouts.len());
        for (episodes, perturbations) in layouts {
            let mut best: Option<StudyRow> = None;
            for &eps in grid {
                let settings = EstimatorSettings {
                    method,
                    seeding,
                    episodes,
                    eps,
                    perturbations,
                    sigma: eps,
                };
                let row = self.row(settings)?;
                if best.as_ref().is_none_or(|b| row.rmse < b.rmse) {
                    best = Some(row);
                }
            }
            let best = best.expect("grids are non-empty");
            progress(&best);
            rows.push(best);
        }
        Ok(rows)
    }

    /// One estimator setting's RMSE and mean cosine against the reference over the
    /// repetitions, each with fresh seeds.
    fn row(&self, settings: EstimatorSettings) -> Result<StudyRow, OptimError> {
        let reference = &self.reference.scaled_gradient;
        let (method, seeding, episodes, eps) = (
            settings.method,
            settings.seeding,
            settings.episodes,
            settings.eps,
        );
        let n = method.rollouts_per_estimate(self.space.dim(), episodes, settings.perturbations);
        let mut estimator = Estimator::new(settings);
        let mut sq = 0.0;
        let mut cos = 0.0;
        for r in 0..self.config.repetitions {
            let seeds = self.seeds.repetition(r as u64);
            let est = estimator.estimate(
                self.eval,
                self.objective,
                self.space,
                self.theta,
                &seeds,
                0,
                false,
            )?;
            let scaled = self.space.to_scaled(&est.gradient);
            sq += scaled
                .iter()
                .zip(reference)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>();
            cos += cosine(&scaled, reference);
        }
        let repetitions = self.config.repetitions as f64;
        Ok(StudyRow {
            estimator: method,
            seeding,
            n,
            episodes,
            eps,
            rmse: (sq / repetitions).sqrt(),
            cosine: cos / repetitions,
        })
    }
}
