//! Steps that cannot make things worse: the first step scaled to the objective, and a step
//! that lowers theta's objective undone and retried at half the length.
//!
//! Both act on the step rule's step `dx` (scale units), so they work with every step rule
//! and estimator:
//!
//! - **The first step, scaled to the objective** (`search.first_step_gain = f`). A step
//!   rule's step size is in parameter units, but how far a step may go depends on the
//!   objective: the same 0.2 that is cautious from -100 in calm air runs a helicopter
//!   from -6000 in wind into its crash region. The gradient predicts the gain of a step,
//!   `g . dx`; if that exceeds `f |U(theta_0)|`, the first step is shortened until it does
//!   not, and every later step keeps the factor. For a cost (a return below zero) a
//!   predicted gain of `|U|` would remove the whole cost: no first-order model is good that
//!   far, and `f = 0.5` asks it for at most half.
//! - **Backtracking** (`search.backtracks = k`). After the step, the new theta is scored on
//!   the scenarios the old one was scored on this iteration. Under `fixed` seeding those
//!   are the search's only scenarios, the objective is exact, and a lower score is a worse
//!   point: the step is halved and tried again, up to `k` times; if every try is worse,
//!   theta stays. The next iteration starts from the step rule's full step again: a
//!   shrinking that persisted would slow every later iteration for one bad step (measured
//!   on hover: calm-air cost ratio 0.250 instead of 0.233 after 100 iterations). Under
//!   `common` and `independent` seeding the comparison is paired on the iteration's
//!   scenarios: it catches a step that is worse there, not one that is worse on average.
//!
//! Each try costs `episodes` rollouts (a central-difference estimate costs `2 n episodes`),
//! and under `fixed` seeding an accepted try's score is the next iteration's objective, which
//! that iteration then need not roll out again.

use crate::{Evaluator, EvaluatorError, Objective, ParamSpace, RolloutCounts};

/// The multiplier that makes the first step's predicted gain `g . dx` at most
/// `gain_fraction * |objective|` (1 if it already is, or if the prediction is not a gain).
///
/// ```
/// use kestrel_optim::backtrack::first_step_scale;
/// // g . dx = 3 * 1 + 4 * 1 = 7 predicted from a return of -10: allowed 5 at f = 0.5.
/// assert_eq!(first_step_scale(0.5, -10.0, &[3.0, 4.0], &[1.0, 1.0]), 5.0 / 7.0);
/// assert_eq!(first_step_scale(0.5, -100.0, &[3.0, 4.0], &[1.0, 1.0]), 1.0);
/// ```
pub fn first_step_scale(gain_fraction: f64, objective: f64, gradient: &[f64], dx: &[f64]) -> f64 {
    let predicted: f64 = gradient.iter().zip(dx).map(|(g, d)| g * d).sum();
    let allowed = gain_fraction * objective.abs();
    if predicted.is_finite() && allowed.is_finite() && predicted > allowed {
        allowed / predicted
    } else {
        1.0
    }
}

/// `theta + dx` (scale units) clamped into the bounds, and the length of the step actually
/// taken, in scale units.
pub(crate) fn moved(space: &ParamSpace, theta: &[f64], dx: &[f64]) -> (Vec<f64>, f64) {
    let mut norm2 = 0.0;
    let moved = theta
        .iter()
        .zip(dx)
        .enumerate()
        .map(|(j, (&old, d))| {
            let s = space.scale()[j];
            let new = space.clamp_coord(j, old + d * s);
            norm2 += ((new - old) / s).powi(2);
            new
        })
        .collect();
    (moved, norm2.sqrt())
}

/// Where a backtracking step ended.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Tried {
    /// The accepted point (theta itself if every try was worse).
    pub theta: Vec<f64>,
    /// Its step length, scale units (0 if none was accepted).
    pub step_norm: f64,
    /// The accepted point's score on the comparison scenarios, if one was accepted.
    pub objective: Option<f64>,
    /// Tries that were worse and halved.
    pub halvings: u32,
    /// Rollouts of the tries.
    pub counts: RolloutCounts,
}

/// What a backtracking step compares against.
pub(crate) struct Baseline<'a> {
    /// The current point.
    pub theta: &'a [f64],
    /// Its mean return on `seeds`.
    pub objective: f64,
    /// The scenarios it was scored on this iteration.
    pub seeds: &'a [u64],
}

/// Tries `theta + dx`, halving `dx` after each try that scores below the baseline, at most
/// `max_halvings` times.
pub(crate) fn backtrack(
    eval: &dyn Evaluator,
    objective: &dyn Objective,
    space: &ParamSpace,
    from: &Baseline<'_>,
    mut dx: Vec<f64>,
    max_halvings: u32,
) -> Result<Tried, EvaluatorError> {
    let mut counts = RolloutCounts::default();
    let mut halvings = 0;
    loop {
        let (trial, step_norm) = moved(space, from.theta, &dx);
        if step_norm == 0.0 {
            break;
        }
        let score = eval.evaluate(objective, &trial, from.seeds)?;
        counts += score.counts;
        // Not worse is good enough: a step along a flat ridge is still progress. NaN fails.
        if score.mean_return >= from.objective {
            return Ok(Tried {
                theta: trial,
                step_norm,
                objective: Some(score.mean_return),
                halvings,
                counts,
            });
        }
        if halvings == max_halvings {
            break;
        }
        halvings += 1;
        dx.iter_mut().for_each(|d| *d *= 0.5);
    }
    Ok(Tried {
        theta: from.theta.to_vec(),
        step_norm: 0.0,
        objective: None,
        halvings,
        counts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LocalEvaluator, Rollout};

    /// -(x - 1)^2, exact: any step beyond x = 2 is worse than x = 0.
    struct Parabola;

    impl Objective for Parabola {
        fn dim(&self) -> usize {
            1
        }
        fn rollout(&self, p: &[f64], _seed: u64) -> Rollout {
            Rollout::completed(-(p[0] - 1.0).powi(2), 1)
        }
    }

    fn try_from_zero(dx: f64, max_halvings: u32) -> Tried {
        let eval = LocalEvaluator::new(1).unwrap();
        let from = Baseline {
            theta: &[0.0],
            objective: -1.0,
            seeds: &[1, 2],
        };
        backtrack(
            &eval,
            &Parabola,
            &ParamSpace::unit(1),
            &from,
            vec![dx],
            max_halvings,
        )
        .unwrap()
    }

    #[test]
    fn a_worse_step_is_halved_until_it_is_not() {
        let t = try_from_zero(8.0, 5);
        // 8 and 4 are worse than 0; 2 is as good; it is taken.
        assert_eq!((t.theta.clone(), t.halvings), (vec![2.0], 2));
        assert_eq!(t.objective, Some(-1.0));
        assert_eq!(t.counts.rollouts, 3 * 2);
        let t = try_from_zero(0.5, 5);
        assert_eq!((t.theta, t.halvings, t.step_norm), (vec![0.5], 0, 0.5));
    }

    #[test]
    fn when_every_try_is_worse_theta_stays() {
        let t = try_from_zero(64.0, 2);
        assert_eq!((t.theta, t.halvings, t.step_norm), (vec![0.0], 2, 0.0));
        assert_eq!(t.objective, None);
        assert_eq!(t.counts.rollouts, 3 * 2);
    }
}
