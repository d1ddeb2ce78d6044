//! The gradient study behind `kestrel gradient`: how fast each estimator's error falls with
//! the number of rollouts, under each scenario seeding.
//!
//! The lecture's claims are about rates: with fixed random seeds finite differences converge
//! like `N^-1/2`; without, like `N^-1/4` to `N^-2/5`, because the best `eps` has to trade
//! bias against noise. To see a rate, each row uses the best `eps` of a grid for its `N`.
//!
//! Where the objective has an exact gradient ([`Differentiable`]), the reference is the
//! analytic gradient on the held-out scenarios, the finite-difference reference on the same
//! scenarios is reported beside it with how far it is from it ([`ReferenceAgreement`]), and
//! the `analytic` estimator's rows give it the same rollout budget as the others, one
//! gradient counted at its measured cost in rollouts ([`AnalyticCost`]). Where it has none,
//! the analytic rows are skipped and the report says why ([`Skipped`]).
//!
//! The modules, one job each: [`config`](StudyConfig) what to run, `budget` how a budget
//! becomes scenarios, `reference` the reference gradients, `cost` the analytic gradient's
//! measured cost, `rows` the repetitions behind each row.

mod budget;
mod config;
mod cost;
mod reference;
mod rows;

pub use budget::{analytic_layout, fit_line, geometric_range, layout};
pub use config::StudyConfig;
pub use cost::AnalyticCost;
pub use reference::{Reference, ReferenceAgreement, analytic_reference, reference_gradient};

use crate::{Differentiable, Evaluator, Method, Objective, OptimError, ParamSpace, Seeding};
use crate::{SeedStreams, seeding::is_held_out_seed};
use kestrel_config::Valid;
use rows::Study;
use serde::{Deserialize, Serialize};

/// One (estimator, seeding, budget) result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyRow {
    /// Estimator.
    pub estimator: Method,
    /// Seeding.
    pub seeding: Seeding,
    /// Rollouts per estimate (for `analytic`: its gradients' cost in rollouts, rounded).
    pub n: usize,
    /// Scenarios per point that budget gave (for `analytic`: gradients per estimate).
    pub episodes: usize,
    /// The best eps (or sigma) of the grid for this budget (0 for `analytic`).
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

/// An estimator the study was asked for and did not run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Skipped {
    /// Estimator.
    pub estimator: Method,
    /// Why.
    pub reason: String,
}

/// Why the analytic estimator is skipped on an objective without an exact gradient.
pub const NOT_DIFFERENTIABLE: &str = "the objective has no exact gradient \
    (Objective::as_differentiable is None: its return is not differentiable in the \
    parameters, as with a quadruped's contacts); the reference is central differences";

/// The whole study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyReport {
    /// The reference gradient: analytic where the objective has an exact gradient, else
    /// central differences.
    pub reference: Reference,
    /// One row per (estimator, seeding, budget).
    pub rows: Vec<StudyRow>,
    /// One fit per (estimator, seeding) with at least two budgets.
    pub fits: Vec<StudyFit>,
    /// With an analytic reference: the central-difference reference on the same scenarios
    /// (what the reference is where no exact gradient exists).
    pub finite_difference_reference: Option<Reference>,
    /// With an analytic reference: how far the finite-difference one is from it.
    pub reference_agreement: Option<ReferenceAgreement>,
    /// With analytic rows: what one gradient counts for in rollouts, and what was measured.
    pub analytic_cost: Option<AnalyticCost>,
    /// Estimators asked for and not run, each with the reason.
    pub skipped: Vec<Skipped>,
}

/// Run the study at `theta`.
///
/// ```
/// use kestrel_config::Validate;
/// use kestrel_optim::prelude::*;
/// use kestrel_optim::study::{run_study, StudyConfig};
/// use kestrel_optim::testing::NoisyQuadratic;
///
/// let objective = NoisyQuadratic::new(vec![1.0], vec![1.0], 0.1);
/// let config = StudyConfig {
///     estimators: vec![Method::Central, Method::Analytic],
///     seedings: vec![Seeding::Fixed],
///     min_rollouts: 2, max_rollouts: 64, budgets: 3, repetitions: 4,
///     reference_episodes: 200,
///     ..StudyConfig::default()
/// }
/// .validated()
/// .unwrap();
/// let eval = LocalEvaluator::new(1).unwrap();
/// let report = run_study(&eval, &objective, &ParamSpace::unit(1), &[0.0], &config).unwrap();
/// assert_eq!(report.reference.estimator, Method::Analytic);
/// assert_eq!(report.rows.len(), 6);
/// assert!(report.rows.iter().all(|r| r.cosine > 0.9));
/// ```
pub fn run_study(
    eval: &dyn Evaluator,
    objective: &dyn Objective,
    space: &ParamSpace,
    theta: &[f64],
    config: &Valid<StudyConfig>,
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
    config: &Valid<StudyConfig>,
    mut progress: F,
) -> Result<StudyReport, OptimError>
where
    F: FnMut(&StudyRow),
{
    if config.estimators.contains(&Method::LrAction) && objective.as_exploring().is_none() {
        return Err(OptimError::NotExploring);
    }
    let differentiable = objective.as_differentiable();
    let references = references(eval, objective, differentiable, space, theta, config)?;
    let wants_analytic = config.estimators.contains(&Method::Analytic);
    let analytic_cost = match differentiable.filter(|_| wants_analytic) {
        Some(d) => Some(cost::measure(
            d,
            theta,
            &cost_seeds(config.seed),
            config.analytic_cost,
        )?),
        None => None,
    };
    let skipped = if wants_analytic && differentiable.is_none() {
        vec![Skipped {
            estimator: Method::Analytic,
            reason: NOT_DIFFERENTIABLE.into(),
        }]
    } else {
        Vec::new()
    };
    let study = Study {
        eval,
        objective,
        space,
        theta,
        config,
        seeds: SeedStreams::new(config.seed),
        reference: &references.reference,
        analytic_cost: analytic_cost.as_ref().map(|c| c.rollout_equivalents),
    };
    let mut rows = Vec::new();
    let mut fits = Vec::new();
    for &method in &config.estimators {
        if method == Method::Analytic && differentiable.is_none() {
            continue;
        }
        for &seeding in &config.seedings {
            let series = study.series(method, seeding, &mut progress)?;
            fits.extend(fit(&series, method, seeding));
            rows.extend(series);
        }
    }
    Ok(StudyReport {
        reference: references.reference,
        rows,
        fits,
        finite_difference_reference: references.finite_difference,
        reference_agreement: references.agreement,
        analytic_cost,
        skipped,
    })
}

/// The study's reference, and with an exact gradient the finite-difference one beside it.
struct References {
    reference: Reference,
    finite_difference: Option<Reference>,
    agreement: Option<ReferenceAgreement>,
}

fn references(
    eval: &dyn Evaluator,
    objective: &dyn Objective,
    differentiable: Option<&dyn Differentiable>,
    space: &ParamSpace,
    theta: &[f64],
    config: &StudyConfig,
) -> Result<References, OptimError> {
    let (episodes, seed) = (config.reference_episodes, config.seed);
    let central = reference_gradient(
        eval,
        objective,
        space,
        theta,
        episodes,
        config.reference_eps,
        seed,
    )?;
    Ok(match differentiable {
        Some(d) => {
            let analytic = analytic_reference(eval, d, space, theta, episodes, seed)?;
            let agreement =
                ReferenceAgreement::of(&analytic.scaled_gradient, &central.scaled_gradient);
            References {
                reference: analytic,
                finite_difference: Some(central),
                agreement: Some(agreement),
            }
        }
        None => References {
            reference: central,
            finite_difference: None,
            agreement: None,
        },
    })
}

/// The cost measurement's scenarios: held-out ones (never a repetition's), from a seed
/// stream of their own, so that they differ from the references' too.
fn cost_seeds(seed: u64) -> Vec<u64> {
    let seeds = SeedStreams::new(seed).selection_seeds(cost::SCENARIOS);
    debug_assert!(seeds.iter().all(|&s| is_held_out_seed(s)));
    seeds
}

/// The log-log fit of one series, where it has two usable rows.
fn fit(series: &[StudyRow], estimator: Method, seeding: Seeding) -> Option<StudyFit> {
    let fitted: Vec<&StudyRow> = series
        .iter()
        .filter(|r| r.rmse > 0.0 && r.rmse.is_finite())
        .collect();
    if fitted.len() < 2 {
        return None;
    }
    let x: Vec<f64> = fitted.iter().map(|r| (r.n as f64).ln()).collect();
    let y: Vec<f64> = fitted.iter().map(|r| r.rmse.ln()).collect();
    let (slope, intercept) = fit_line(&x, &y);
    Some(StudyFit {
        estimator,
        seeding,
        slope,
        intercept,
    })
}
