//! Step rules: how a gradient estimate becomes a change of theta.
//!
//! Rules act in scale units: with `x_j = theta_j / scale_j` the scaled gradient is
//! `g_j * scale_j`, the rule picks a step `dx`, and theta moves by `dx_j * scale_j`.

use serde::{Deserialize, Serialize};

/// A step rule (the config's `search.step_rule`). All ascend the expected return.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StepRule {
    /// `dx = step_size * g`.
    Fixed,
    /// `dx = step_size * g / |g|`: a step of fixed length whatever the gradient's size,
    /// robust to the return's units (and Kohl & Stone's rule).
    #[default]
    Normalised,
    /// Adam (Kingma & Ba 2015) on the scaled gradient, `step_size` its learning rate.
    Adam,
}

impl StepRule {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            StepRule::Fixed => "fixed",
            StepRule::Normalised => "normalised",
            StepRule::Adam => "adam",
        }
    }
}

/// Adam's hyper-parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdamParams {
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Denominator guard.
    pub epsilon: f64,
}

impl Default for AdamParams {
    fn default() -> Self {
        Self {
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
        }
    }
}

/// Adam's moments, part of the checkpointed search state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AdamState {
    /// First moment of the scaled gradient.
    pub m: Vec<f64>,
    /// Second moment of the scaled gradient.
    pub v: Vec<f64>,
    /// Steps taken.
    pub t: u64,
}

/// The step `dx` (scale units) for `scaled_gradient` under `rule`; updates `adam` when the
/// rule is Adam.
///
/// ```
/// use kestrel_optim::step::{scaled_step, AdamParams, AdamState, StepRule};
/// let mut adam = AdamState::default();
/// let dx = scaled_step(StepRule::Normalised, 0.5, &AdamParams::default(), &mut adam, &[3.0, 4.0]);
/// assert_eq!(dx, vec![0.3, 0.4]);
/// ```
pub fn scaled_step(
    rule: StepRule,
    step_size: f64,
    params: &AdamParams,
    adam: &mut AdamState,
    scaled_gradient: &[f64],
) -> Vec<f64> {
    match rule {
        StepRule::Fixed => scaled_gradient.iter().map(|g| step_size * g).collect(),
        StepRule::Normalised => {
            let norm = crate::linalg::norm(scaled_gradient);
            if norm == 0.0 || !norm.is_finite() {
                return vec![0.0; scaled_gradient.len()];
            }
            scaled_gradient
                .iter()
                .map(|g| step_size * g / norm)
                .collect()
        }
        StepRule::Adam => {
            let n = scaled_gradient.len();
            if adam.m.len() != n {
                adam.m = vec![0.0; n];
                adam.v = vec![0.0; n];
                adam.t = 0;
            }
            adam.t += 1;
            let t = adam.t as i32;
            let c1 = 1.0 - params.beta1.powi(t);
            let c2 = 1.0 - params.beta2.powi(t);
            (0..n)
                .map(|j| {
                    let g = scaled_gradient[j];
                    adam.m[j] = params.beta1 * adam.m[j] + (1.0 - params.beta1) * g;
                    adam.v[j] = params.beta2 * adam.v[j] + (1.0 - params.beta2) * g * g;
                    let m_hat = adam.m[j] / c1;
                    let v_hat = adam.v[j] / c2;
                    step_size * m_hat / (v_hat.sqrt() + params.epsilon)
                })
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_step_is_proportional_to_the_gradient() {
        let mut adam = AdamState::default();
        let dx = scaled_step(
            StepRule::Fixed,
            0.5,
            &AdamParams::default(),
            &mut adam,
            &[2.0, -4.0],
        );
        assert_eq!(dx, vec![1.0, -2.0]);
        assert_eq!(adam, AdamState::default());
    }

    #[test]
    fn normalised_step_of_a_zero_or_nan_gradient_is_zero() {
        let mut adam = AdamState::default();
        let p = AdamParams::default();
        assert_eq!(
            scaled_step(StepRule::Normalised, 1.0, &p, &mut adam, &[0.0, 0.0]),
            vec![0.0, 0.0]
        );
        assert_eq!(
            scaled_step(StepRule::Normalised, 1.0, &p, &mut adam, &[f64::NAN, 1.0]),
            vec![0.0, 0.0]
        );
    }

    #[test]
    fn adams_first_step_is_the_step_size_times_the_gradients_sign() {
        let mut adam = AdamState::default();
        let dx = scaled_step(
            StepRule::Adam,
            0.1,
            &AdamParams::default(),
            &mut adam,
            &[3.0, -0.01],
        );
        assert!(
            (dx[0] - 0.1).abs() < 1e-6 && (dx[1] + 0.1).abs() < 1e-4,
            "{dx:?}"
        );
        assert_eq!(adam.t, 1);
        // Moments carry over: a reversed gradient first slows the step down.
        let dx = scaled_step(
            StepRule::Adam,
            0.1,
            &AdamParams::default(),
            &mut adam,
            &[-3.0, 0.01],
        );
        assert!(dx[0].abs() < 0.1);
    }
}
