//! Likelihood-ratio estimators: in parameter space (Gaussian over theta) and in action space
//! (REINFORCE over an exploring policy).

use super::{Context, Estimate};
use crate::EvaluatorError;
use crate::seeding::Stream;
use crate::{ExploreJob, ExploredRollout, ExploringObjective, RolloutCounts, Seeding};
use rand_distr::{Distribution, StandardNormal};

/// Parameter-space likelihood ratio with antithetic pairs.
///
/// With `theta' = theta + sigma s * z`, `z ~ N(0, I)`, the gradient of the smoothed objective
/// `E_z U(theta')` is `E[U(theta') z / (sigma s)]`; pairing `z` with `-z` gives
/// `E[(U(theta + d) - U(theta - d)) z / (2 sigma s)]`, the same expectation with the common
/// part of the two returns (the baseline) cancelled. For a quadratic U the smoothed and true
/// gradients coincide. Perturbed points are clamped into the bounds, which biases the
/// estimate for parameters within a few sigma of a bound.
pub fn parameter(ctx: &Context<'_>) -> Result<Estimate, EvaluatorError> {
    let n = ctx.theta.len();
    let pairs = ctx.settings.perturbations;
    let sigma = ctx.settings.sigma;
    let mut rng = ctx.seeds.rng(Stream::Perturbation, ctx.iteration);
    let mut points = ctx.theta.to_vec();
    let mut zs = vec![0.0; pairs * n];
    let mut delta = vec![0.0; n];
    let mut actual = vec![0.0; n];
    for i in 0..pairs {
        for j in 0..n {
            let z: f64 = StandardNormal.sample(&mut rng);
            zs[i * n + j] = z;
            delta[j] = sigma * ctx.space.scale()[j] * z;
        }
        ctx.push_perturbed(&mut points, &delta, &mut actual);
        let minus: Vec<f64> = delta.iter().map(|d| -d).collect();
        ctx.push_perturbed(&mut points, &minus, &mut actual);
    }
    let (means, counts) = ctx.point_means(&points, false)?;
    let mut gradient = vec![0.0; n];
    for i in 0..pairs {
        let diff = means[1 + 2 * i] - means[2 + 2 * i];
        for j in 0..n {
            gradient[j] += diff * zs[i * n + j];
        }
    }
    for (j, g) in gradient.iter_mut().enumerate() {
        *g /= 2.0 * sigma * ctx.space.scale()[j] * pairs as f64;
    }
    Ok(Estimate {
        gradient,
        center_return: ctx.score_center.then(|| means[0]),
        counts,
    })
}

/// Action-space likelihood ratio (REINFORCE): `episodes` scenarios, each explored
/// `perturbations` times.
///
/// `g = 1/M sum_i sum_t score_t^i (G_t^i - b_t^i)` with `G_t` the reward-to-go (rewards
/// before `t` do not depend on `u_t` and only add variance) and `b_t^i` the mean reward-to-go
/// at step `t` of the *other* rollouts of its group. Leaving rollout `i` out keeps the
/// estimate exactly unbiased, since `b_t^i` is independent of rollout `i`'s exploration
/// noise. Under `common` and `fixed` seeding a group is the explorations of one scenario, so
/// the baseline also removes that scenario's difficulty; under `independent` all rollouts form
/// one group. Episodes that end early contribute zero reward-to-go after their end.
pub fn action(
    ctx: &Context<'_>,
    objective: &dyn ExploringObjective,
    explored: &mut Vec<ExploredRollout>,
    reward_to_go: &mut Vec<Vec<f64>>,
) -> Result<Estimate, EvaluatorError> {
    let n = ctx.theta.len();
    let k = ctx.settings.episodes;
    let p = ctx.settings.perturbations;
    let plan = ctx
        .seeds
        .scenario_plan(ctx.settings.seeding, ctx.iteration, 1 + p, k);
    let exploration = ctx.seeds.exploration_seeds(ctx.iteration, k * p);
    let jobs: Vec<ExploreJob> = (0..k * p)
        .map(|idx| ExploreJob {
            scenario_seed: plan.seeds_for(1 + idx % p)[idx / p],
            exploration_seed: exploration[idx],
        })
        .collect();
    ctx.eval
        .explore(objective, ctx.theta, &jobs, ctx.settings.sigma, explored)?;
    let mut counts = RolloutCounts::default();
    for rollout in explored.iter() {
        counts.record(rollout.status, rollout.steps() as u64);
    }
    let center_return = if ctx.score_center {
        let e = ctx
            .eval
            .evaluate(ctx.objective, ctx.theta, plan.seeds_for(0))?;
        counts += e.counts;
        Some(e.mean_return)
    } else {
        None
    };

    fill_reward_to_go(explored, reward_to_go);
    let group = match ctx.settings.seeding {
        Seeding::Independent => k * p,
        Seeding::Common | Seeding::Fixed => p,
    };
    let mut gradient = vec![0.0; n];
    let mut sums = Vec::new();
    for start in (0..jobs.len()).step_by(group) {
        add_group(
            &explored[start..start + group],
            &reward_to_go[start..start + group],
            &mut sums,
            &mut gradient,
        );
    }
    let m = jobs.len() as f64;
    for g in &mut gradient {
        *g /= m;
    }
    Ok(Estimate {
        gradient,
        center_return,
        counts,
    })
}

/// Each rollout's reward-to-go `G_t = sum_{t' >= t} r_t'`, into buffers kept between calls.
fn fill_reward_to_go(explored: &[ExploredRollout], reward_to_go: &mut Vec<Vec<f64>>) {
    reward_to_go.resize_with(explored.len(), Vec::new);
    for (rtg, rollout) in reward_to_go.iter_mut().zip(explored) {
        rtg.clear();
        rtg.resize(rollout.steps(), 0.0);
        let mut acc = 0.0;
        for t in (0..rollout.steps()).rev() {
            acc += rollout.rewards[t];
            rtg[t] = acc;
        }
    }
}

/// Adds one group's `sum_i sum_t (G_t^i - b_t^i) score_t^i` to `gradient`, with the
/// leave-one-out per-step baseline `b_t^i` = the mean reward-to-go of the group's other
/// members at step t (zero past an episode's end). `sums` is a reusable buffer.
fn add_group(
    members: &[ExploredRollout],
    reward_to_go: &[Vec<f64>],
    sums: &mut Vec<f64>,
    gradient: &mut [f64],
) {
    let horizon = members
        .iter()
        .map(ExploredRollout::steps)
        .max()
        .unwrap_or(0);
    sums.clear();
    sums.resize(horizon, 0.0);
    for rtg in reward_to_go {
        for (s, g) in sums.iter_mut().zip(rtg) {
            *s += g;
        }
    }
    let others = (members.len() - 1) as f64;
    for (rollout, rtg) in members.iter().zip(reward_to_go) {
        for (t, (&g, &s)) in rtg.iter().zip(sums.iter()).enumerate() {
            let advantage = g - (s - g) / others;
            for (acc, score) in gradient.iter_mut().zip(rollout.score(t)) {
                *acc += advantage * score;
            }
        }
    }
}
