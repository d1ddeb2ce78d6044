//! Kohl & Stone's policy-gradient search (ICRA 2004), as `aibo-gait.md` describes it.

use super::{Context, Estimate};
use crate::EvaluatorError;
use crate::seeding::Stream;
use rand::RngExt;

/// `t` random policies, each parameter at `+eps`, `0` or `-eps` with probability 1/3; per
/// parameter the three group averages; `A_j = 0` if `Avg(0)` beats both others, else
/// `Avg(+eps) - Avg(-eps)`.
///
/// Returned as a gradient in natural units, `A_j / (2 eps scale_j)` (a central difference of
/// group means), so the step rules apply unchanged; with the normalised rule the step is
/// Kohl & Stone's `eta * A / |A|` in units of eps.
pub fn estimate(ctx: &Context<'_>) -> Result<Estimate, EvaluatorError> {
    let n = ctx.theta.len();
    let t = ctx.settings.perturbations;
    let mut rng = ctx.seeds.rng(Stream::Perturbation, ctx.iteration);
    let mut points = ctx.theta.to_vec();
    let mut signs = vec![0i8; t * n];
    let mut delta = vec![0.0; n];
    let mut actual = vec![0.0; n];
    for i in 0..t {
        for j in 0..n {
            let s = rng.random_range(0..3u8) as i8 - 1;
            signs[i * n + j] = s;
            // A fixed parameter's sign is drawn all the same, so that the others' draws do
            // not depend on which are fixed.
            let size = if ctx.space.is_fixed(j) {
                0.0
            } else {
                ctx.settings.eps
            };
            delta[j] = f64::from(s) * size * ctx.space.scale()[j];
        }
        ctx.push_perturbed(&mut points, &delta, &mut actual);
    }
    let (means, counts) = ctx.point_means(&points, false)?;
    let gradient = (0..n)
        .map(|j| {
            if ctx.space.is_fixed(j) {
                return 0.0;
            }
            let mut sum = [0.0; 3];
            let mut count = [0usize; 3];
            for i in 0..t {
                let g = (signs[i * n + j] + 1) as usize;
                sum[g] += means[i + 1];
                count[g] += 1;
            }
            let avg = |g: usize| (count[g] > 0).then(|| sum[g] / count[g] as f64);
            let (minus, zero, plus) = (avg(0), avg(1), avg(2));
            match (minus, plus) {
                (Some(minus), Some(plus)) => {
                    if zero.is_some_and(|z| z > plus && z > minus) {
                        0.0
                    } else {
                        (plus - minus) / (2.0 * ctx.settings.eps * ctx.space.scale()[j])
                    }
                }
                // With no policy on one side there is no direction to compare.
                _ => 0.0,
            }
        })
        .collect();
    Ok(Estimate {
        gradient,
        center_return: ctx.score_center.then(|| means[0]),
        counts,
    })
}
