//! What one analytic gradient costs in rollouts, measured as `kestrel bench` measures
//! `hover_analytic_gradient_cost`: on one thread, a batch of rollouts of theta and a batch
//! of gradients on the same scenarios, back to back, in interleaved rounds; the cost is the
//! median of the rounds' ratios, so that a neighbour's load falls on both batches alike.

use std::time::Instant;

use crate::{Differentiable, Evaluator, LocalEvaluator, OptimError};
use serde::{Deserialize, Serialize};

/// Rounds of the measurement.
pub const ROUNDS: usize = 5;
/// Scenarios per batch: enough that one batch takes long against the clock's resolution.
pub const SCENARIOS: usize = 48;

/// One analytic gradient's cost in rollouts of the same scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnalyticCost {
    /// Rollouts one gradient counts for in the analytic rows: the configured
    /// `analytic_cost`, or else the measured median.
    pub rollout_equivalents: f64,
    /// The measured median of the rounds' ratios (what `kestrel bench` reports as
    /// `hover_analytic_gradient_cost`).
    pub measured_rollout_equivalents: f64,
    /// Each round's ratio, in order.
    pub rounds: Vec<f64>,
    /// Scenarios per batch.
    pub scenarios: usize,
    /// Median seconds of one rollout (one thread).
    pub rollout_seconds: f64,
    /// Median seconds of one gradient (one thread).
    pub gradient_seconds: f64,
}

/// Measures the cost at `theta` on `seeds` (each round runs all of them), using
/// `configured` in the rows where given.
pub fn measure(
    objective: &dyn Differentiable,
    theta: &[f64],
    seeds: &[u64],
    configured: Option<f64>,
) -> Result<AnalyticCost, OptimError> {
    // One thread, as bench measures it: the CPU cost of each, without a pool's idle tail.
    let one = LocalEvaluator::new(1)?;
    let mut gradients = Vec::new();
    let (mut ratios, mut rollout_s, mut gradient_s) = (vec![], vec![], vec![]);
    for _ in 0..ROUNDS {
        let start = Instant::now();
        std::hint::black_box(one.evaluate(objective, theta, seeds)?);
        // A clock tick at least: an objective of nanoseconds must not divide by zero.
        let rollouts = start.elapsed().as_secs_f64().max(1e-9);
        let start = Instant::now();
        std::hint::black_box(one.gradients(objective, theta, seeds, &mut gradients)?);
        let grads = start.elapsed().as_secs_f64();
        ratios.push(grads / rollouts);
        rollout_s.push(rollouts / seeds.len() as f64);
        gradient_s.push(grads / seeds.len() as f64);
    }
    let measured = median(&ratios);
    Ok(AnalyticCost {
        rollout_equivalents: configured.unwrap_or(measured),
        measured_rollout_equivalents: measured,
        rounds: ratios,
        scenarios: seeds.len(),
        rollout_seconds: median(&rollout_s),
        gradient_seconds: median(&gradient_s),
    })
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let mid = v.len() / 2;
    if v.len() % 2 == 1 {
        v[mid]
    } else {
        (v[mid - 1] + v[mid]) / 2.0
    }
}
