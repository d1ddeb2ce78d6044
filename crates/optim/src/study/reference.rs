//! The reference gradient every estimate is compared with: analytic where the objective has
//! an exact gradient, central differences otherwise, both on held-out scenarios that no
//! repetition uses; and how far the finite-difference one is from the analytic one.

use crate::linalg::{cosine, norm};
use crate::{
    Differentiable, Evaluator, Job, Method, Objective, OptimError, ParamSpace, SeedStreams, Seeding,
};
use serde::{Deserialize, Serialize};

/// The reference gradient every estimate is compared with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// `analytic` where the objective has an exact gradient, else `central`.
    pub estimator: Method,
    /// Always `fixed` (on held-out scenarios no repetition uses).
    pub seeding: Seeding,
    /// Scenarios.
    pub episodes: usize,
    /// eps in scale units (0 for the analytic reference, which perturbs nothing).
    pub eps: f64,
    /// Rollouts it took (for the analytic reference: its gradients, one episode each).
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

impl Reference {
    /// A reference from each scenario's gradient (natural units, scenario-major).
    fn of_scenarios(
        estimator: Method,
        eps: f64,
        rollouts: usize,
        space: &ParamSpace,
        per_scenario: &[Vec<f64>],
    ) -> Self {
        let n = space.dim();
        let episodes = per_scenario.len();
        let mut gradient = vec![0.0; n];
        let mut scaled = vec![0.0; n];
        let mut standard_error = vec![0.0; n];
        for j in 0..n {
            // Sums in scenario order, whatever evaluated them.
            let mean = per_scenario.iter().map(|g| g[j]).sum::<f64>() / episodes as f64;
            let var = per_scenario
                .iter()
                .map(|g| (g[j] - mean).powi(2))
                .sum::<f64>()
                / (episodes - 1) as f64;
            gradient[j] = mean;
            scaled[j] = mean * space.scale()[j];
            standard_error[j] = (var / episodes as f64).sqrt() * space.scale()[j];
        }
        Self {
            estimator,
            seeding: Seeding::Fixed,
            episodes,
            eps,
            rollouts,
            gradient,
            scaled_gradient: scaled,
            error_floor: norm(&standard_error),
            standard_error,
        }
    }
}

/// How far one reference is from another (the finite-difference one from the analytic
/// one), in scale units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceAgreement {
    /// Cosine between the two.
    pub cosine: f64,
    /// `|other - reference| / |reference|`.
    pub relative_error: f64,
    /// `|other - reference|`, comparable with the references' error floors.
    pub difference: f64,
    /// The largest `|other_j - reference_j| / |reference_j|` over the coordinates.
    pub max_coordinate_relative_error: f64,
}

impl ReferenceAgreement {
    /// How far `other` is from `reference`.
    ///
    /// ```
    /// use kestrel_optim::study::ReferenceAgreement;
    /// let a = ReferenceAgreement::of(&[1.0, 0.0], &[1.0, 0.1]);
    /// assert!((a.relative_error - 0.1).abs() < 1e-12);
    /// ```
    pub fn of(reference: &[f64], other: &[f64]) -> Self {
        let diff: Vec<f64> = other.iter().zip(reference).map(|(o, r)| o - r).collect();
        let difference = norm(&diff);
        let max_coordinate_relative_error = diff
            .iter()
            .zip(reference)
            .map(|(d, r)| d.abs() / r.abs())
            .fold(0.0, f64::max);
        Self {
            cosine: cosine(other, reference),
            relative_error: difference / norm(reference),
            difference,
            max_coordinate_relative_error,
        }
    }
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
    let per_scenario: Vec<Vec<f64>> = (0..episodes)
        .map(|k| {
            (0..n)
                .map(|j| {
                    if widths[j] == 0.0 {
                        return 0.0;
                    }
                    let plus = results[(2 * j) * episodes + k].episode_return;
                    let minus = results[(2 * j + 1) * episodes + k].episode_return;
                    (plus - minus) / widths[j]
                })
                .collect()
        })
        .collect();
    Ok(Reference::of_scenarios(
        Method::Central,
        eps,
        jobs.len(),
        space,
        &per_scenario,
    ))
}

/// The mean of each scenario's exact gradient on the same `episodes` held-out scenarios
/// [`reference_gradient`] uses, with per-coordinate standard errors from their spread.
pub fn analytic_reference(
    eval: &dyn Evaluator,
    objective: &dyn Differentiable,
    space: &ParamSpace,
    theta: &[f64],
    episodes: usize,
    seed: u64,
) -> Result<Reference, OptimError> {
    space.check("theta", theta)?;
    let n = space.dim();
    let seeds = SeedStreams::new(seed).held_out_seeds(episodes);
    let mut gradients = Vec::new();
    let rollouts = eval.gradients(objective, theta, &seeds, &mut gradients)?;
    let per_scenario: Vec<Vec<f64>> = gradients.chunks(n).map(<[f64]>::to_vec).collect();
    Ok(Reference::of_scenarios(
        Method::Analytic,
        0.0,
        rollouts.len(),
        space,
        &per_scenario,
    ))
}
