//! How a rollout budget becomes an estimate's layout, and the log-log fit of the rates.

use crate::Method;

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
/// both grow as `sqrt(budget / 2)`. A configured `perturbations` is kept fixed. (The
/// analytic estimator's budget is in rollout-equivalents: see [`analytic_layout`].)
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

/// The analytic estimator's scenarios for a budget of `budget` rollouts, one gradient
/// costing `cost` rollouts, and what they cost in rollouts (rounded): the scenarios are
/// rounded to the nearest whole number, at least 1, as [`layout`] rounds the others'.
///
/// ```
/// use kestrel_optim::study::analytic_layout;
/// assert_eq!(analytic_layout(240, 6.5), (37, 241));
/// assert_eq!(analytic_layout(2, 6.5), (1, 7));
/// ```
pub fn analytic_layout(budget: usize, cost: f64) -> (usize, usize) {
    let episodes = ((budget as f64 / cost).round() as usize).max(1);
    (episodes, (episodes as f64 * cost).round() as usize)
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
