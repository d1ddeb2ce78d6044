//! The analytic estimator: the mean over the iteration's scenarios of each scenario's exact
//! return gradient, from a [`Differentiable`] objective.
//!
//! Under `fixed` and `common` seeding it is the exact gradient of the objective the search
//! scores (the mean return over the scenario set); under `independent` seeding it is the
//! pathwise gradient of the sampled scenarios, an unbiased estimate of the expected
//! return's gradient wherever the return is smooth in the parameters. One gradient runs one
//! episode (in dual numbers), so an estimate counts `episodes` rollouts.

use super::{Context, Estimate};
use crate::{Differentiable, EvaluatorError, RolloutCounts};

/// The analytic gradient at `theta`; `gradients` is a reusable buffer.
pub fn estimate(
    ctx: &Context<'_>,
    objective: &dyn Differentiable,
    gradients: &mut Vec<f64>,
) -> Result<Estimate, EvaluatorError> {
    let n = ctx.theta.len();
    let plan = ctx.seeds.scenario_plan(
        ctx.settings.seeding,
        ctx.iteration,
        1,
        ctx.settings.episodes,
    );
    let seeds = plan.seeds_for(0);
    let rollouts = ctx.eval.gradients(objective, ctx.theta, seeds, gradients)?;
    let k = rollouts.len() as f64;
    // Sums in seed order, whatever evaluated them.
    let mut gradient = vec![0.0; n];
    let mut total = 0.0;
    for (r, g) in rollouts.iter().zip(gradients.chunks(n)) {
        total += r.episode_return;
        for (sum, gj) in gradient.iter_mut().zip(g) {
            *sum += gj;
        }
    }
    gradient.iter_mut().for_each(|g| *g /= k);
    Ok(Estimate {
        gradient,
        // The gradient's episodes are theta's own: its return on them comes free.
        center_return: Some(total / k),
        counts: RolloutCounts::of(&rollouts),
    })
}
