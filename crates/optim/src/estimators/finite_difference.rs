//! Forward, central and least-squares ("generic points") finite differences.

use super::{Context, Estimate};
use crate::EvaluatorError;
use crate::linalg::least_squares;
use crate::seeding::Stream;
use rand_distr::{Distribution, StandardNormal};

fn center_of(means: &[f64], scored: bool) -> Option<f64> {
    scored.then(|| means[0])
}

/// Each parameter's place among those differenced: `None` for a fixed one, which costs no
/// rollouts.
fn free_slots(ctx: &Context<'_>) -> Vec<Option<usize>> {
    let mut next = 0;
    (0..ctx.theta.len())
        .map(|j| {
            (!ctx.space.is_fixed(j)).then(|| {
                next += 1;
                next - 1
            })
        })
        .collect()
}

/// Forward differences; where `theta + h` would leave the bounds, a backward difference.
pub fn forward(ctx: &Context<'_>) -> Result<Estimate, EvaluatorError> {
    let n = ctx.theta.len();
    let mut points = ctx.theta.to_vec();
    let mut steps = vec![0.0; n];
    let free = free_slots(ctx);
    for j in (0..n).filter(|&j| free[j].is_some()) {
        let h = ctx.settings.eps * ctx.space.scale()[j];
        let mut p = ctx.theta.to_vec();
        let up = ctx.space.clamp_coord(j, ctx.theta[j] + h);
        p[j] = if up - ctx.theta[j] >= 0.5 * h {
            up
        } else {
            ctx.space.clamp_coord(j, ctx.theta[j] - h)
        };
        steps[j] = p[j] - ctx.theta[j];
        points.extend_from_slice(&p);
    }
    let (means, counts) = ctx.point_means(&points, true)?;
    let gradient = (0..n)
        .map(|j| match free[j] {
            Some(slot) if steps[j] != 0.0 => (means[slot + 1] - means[0]) / steps[j],
            _ => 0.0,
        })
        .collect();
    Ok(Estimate {
        gradient,
        center_return: Some(means[0]),
        counts,
    })
}

/// Central differences, each side clamped into the bounds.
pub fn central(ctx: &Context<'_>) -> Result<Estimate, EvaluatorError> {
    let n = ctx.theta.len();
    let mut points = ctx.theta.to_vec();
    let mut widths = vec![0.0; n];
    let free = free_slots(ctx);
    for j in (0..n).filter(|&j| free[j].is_some()) {
        let h = ctx.settings.eps * ctx.space.scale()[j];
        let plus = ctx.space.clamp_coord(j, ctx.theta[j] + h);
        let minus = ctx.space.clamp_coord(j, ctx.theta[j] - h);
        widths[j] = plus - minus;
        for v in [plus, minus] {
            let mut p = ctx.theta.to_vec();
            p[j] = v;
            points.extend_from_slice(&p);
        }
    }
    let (means, counts) = ctx.point_means(&points, false)?;
    let gradient = (0..n)
        .map(|j| match free[j] {
            Some(slot) if widths[j] != 0.0 => {
                (means[1 + 2 * slot] - means[2 + 2 * slot]) / widths[j]
            }
            _ => 0.0,
        })
        .collect();
    Ok(Estimate {
        gradient,
        center_return: center_of(&means, ctx.score_center),
        counts,
    })
}

/// Least squares over `m` Gaussian perturbations of size `eps` (per coordinate, in scale
/// units): random directions are "generic points" with probability 1, so the system has full
/// rank once `m >= n`.
pub fn regression(ctx: &Context<'_>) -> Result<Estimate, EvaluatorError> {
    let n = ctx.theta.len();
    let m = ctx.settings.perturbations;
    let mut rng = ctx.seeds.rng(Stream::Perturbation, ctx.iteration);
    let mut points = ctx.theta.to_vec();
    let mut design = vec![0.0; m * n];
    let mut delta = vec![0.0; n];
    for i in 0..m {
        for (d, s) in delta.iter_mut().zip(ctx.space.scale()) {
            let z: f64 = StandardNormal.sample(&mut rng);
            *d = ctx.settings.eps * s * z;
        }
        ctx.push_perturbed(&mut points, &delta, &mut design[i * n..(i + 1) * n]);
    }
    let (means, counts) = ctx.point_means(&points, true)?;
    let rhs: Vec<f64> = (0..m).map(|i| means[i + 1] - means[0]).collect();
    Ok(Estimate {
        gradient: least_squares(&design, m, n, &rhs),
        center_return: Some(means[0]),
        counts,
    })
}
