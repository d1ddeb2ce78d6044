//! The 15-parameter hover controller: the lecture's 12 plus integral action on the
//! body-frame position error, the standard answer to a steady wind.
//!
//! ```text
//! i_z <- clip(i_z + dt f1(z* - z), +-L)     u_collective += th13 i_z
//! i_x <- clip(i_x + dt f2(x* - x), +-L)     u_elevator   += th14 i_x
//! i_y <- clip(i_y + dt f3(y* - y), +-L)     u_aileron    += th15 i_y
//! ```
//! A steady wind needs a steady tilt, and the lecture's class can only hold one with a
//! steady position error (its only term that does not vanish at rest). The integrals grow
//! until they supply that tilt, and the error goes to zero.
//!
//! # Anti-windup
//! Each integral is clamped to `+-L` metre-seconds (`policy.integral_limit_m_s`), so a large
//! transient (a gust, a start away from the target) cannot charge the integrator with more
//! than it can discharge. The clamp is on the integrator's state, not on the control it
//! adds: the integrals are then functions of the observations alone, and the controls
//! stay linear in the 15 parameters, with the features (proportional terms and integrals)
//! as their gradient. That keeps the action-space likelihood-ratio score exact
//! (`kestrel_tasks::hover` explores this class too). Clamping the integral's control
//! contribution instead would make the integrator depend on the parameters.

use kestrel_sim::Policy;
use kestrel_sim::helicopter::{HoverAction, HoverObservation};

use crate::hover::{HOVER_PARAM_CONTROL, HoverController, HoverControllerConfig};
use crate::hover_generic;

/// Which control each parameter drives: the lecture's 12, then collective, elevator and
/// aileron for the three integrals.
pub const INTEGRAL_PARAM_CONTROL: [usize; 15] = {
    let mut c = [0; 15];
    let mut j = 0;
    while j < 12 {
        c[j] = HOVER_PARAM_CONTROL[j];
        j += 1;
    }
    c[12] = 3;
    c[13] = 1;
    c[14] = 0;
    c
};

/// The 15-parameter controller; see the [module docs](self).
///
/// ```
/// use kestrel_policies::{IntegralHoverController, HoverControllerConfig, Policy};
/// use kestrel_sim::helicopter::HoverObservation;
///
/// let mut params = [0.0; 15];
/// params[13] = 0.01; // elevator per metre-second of forward error
/// let mut c = IntegralHoverController::new(params, HoverControllerConfig::default(), 0.1);
/// // Two metres behind the target for one second: the integral is 2 m s.
/// let behind = HoverObservation { body_position_error: [-2.0, 0.0, 0.0], ..Default::default() };
/// for _ in 0..10 {
///     c.act(&behind);
/// }
/// assert!((c.integrals()[1] - 2.0).abs() < 1e-12);
/// c.reset();
/// assert_eq!(c.integrals(), [0.0; 3]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct IntegralHoverController {
    proportional: HoverController,
    gains: [f64; 3],
    /// Integrated z, x, y errors, m s.
    integrals: [f64; 3],
    dt: f64,
    limit: f64,
}

impl IntegralHoverController {
    /// A controller with parameters `params` (th1..th15), `config`'s trims, bounds and
    /// integral limit, integrating once per `control_period_s`.
    pub fn new(params: [f64; 15], config: HoverControllerConfig, control_period_s: f64) -> Self {
        let mut lecture = [0.0; 12];
        lecture.copy_from_slice(&params[..12]);
        let limit = config.integral_limit_m_s;
        Self {
            proportional: HoverController::new(lecture, config),
            gains: [params[12], params[13], params[14]],
            integrals: [0.0; 3],
            dt: control_period_s,
            limit,
        }
    }

    /// The integrated (z, x, y) position errors, m s.
    pub fn integrals(&self) -> [f64; 3] {
        self.integrals
    }

    /// Integrates one control period of `obs`'s position error, then returns the controls
    /// before the clip to [-1, 1] and writes into `features` what each parameter multiplies
    /// (the gradient of those controls with respect to the parameters).
    pub fn advance(&mut self, obs: &HoverObservation, features: &mut [f64; 15]) -> HoverAction {
        let lecture = self.proportional.features(obs);
        hover_generic::integrate(&mut self.integrals, &lecture, self.dt, self.limit);
        features[..12].copy_from_slice(&lecture);
        features[12..].copy_from_slice(&self.integrals);
        let mut out = self.proportional.unclipped(obs);
        for ((gain, integral), &control) in self
            .gains
            .iter()
            .zip(self.integrals)
            .zip(&INTEGRAL_PARAM_CONTROL[12..])
        {
            out[control] += gain * integral;
        }
        out
    }
}

impl Policy<HoverObservation, HoverAction> for IntegralHoverController {
    fn reset(&mut self) {
        self.integrals = [0.0; 3];
    }

    fn act(&mut self, obs: &HoverObservation) -> HoverAction {
        let mut features = [0.0; 15];
        self.advance(obs, &mut features).map(|u| u.clamp(-1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WEAK_BASELINE;

    fn observation(k: u32) -> HoverObservation {
        let t = f64::from(k);
        HoverObservation {
            body_velocity: [0.3 * (t * 0.3).sin(), -0.2, 0.1 * t.cos()],
            body_position_error: [1.5 * (t * 0.2).cos(), -0.8, 0.4 * (t * 0.9).sin()],
            body_rate: [0.05 * (t * 1.3).sin(), -0.02, 0.01],
            quaternion_xyz: [0.02 * (t * 0.6).sin(), 0.01, -0.03],
        }
    }

    fn with_integral(gains: [f64; 3]) -> [f64; 15] {
        let mut p = [0.0; 15];
        p[..12].copy_from_slice(&WEAK_BASELINE);
        p[12..].copy_from_slice(&gains);
        p
    }

    #[test]
    fn with_zero_integral_gains_it_is_the_lecture_controller() {
        let config = HoverControllerConfig::default();
        let mut integral = IntegralHoverController::new(with_integral([0.0; 3]), config, 0.1);
        let mut lecture = HoverController::weak_baseline();
        for k in 0..50 {
            let o = observation(k);
            assert_eq!(integral.act(&o), lecture.act(&o));
        }
    }

    #[test]
    fn over_a_history_the_controls_are_linear_in_the_parameters() {
        // What lr-action's score rests on: for a fixed observation history, the controls'
        // gradient with respect to all 15 parameters is the features, every step.
        let config = HoverControllerConfig::default();
        let base = with_integral([-0.004, 0.002, 0.003]);
        let mut c = IntegralHoverController::new(base, config.clone(), 0.1);
        let mut moved: Vec<IntegralHoverController> = (0..15)
            .map(|j| {
                let mut p = base;
                p[j] += 1e-3;
                IntegralHoverController::new(p, config.clone(), 0.1)
            })
            .collect();
        let mut features = [0.0; 15];
        let mut ignored = [0.0; 15];
        for k in 0..80 {
            let o = observation(k);
            let u = c.advance(&o, &mut features);
            for (j, m) in moved.iter_mut().enumerate() {
                let du = m.advance(&o, &mut ignored);
                let control = INTEGRAL_PARAM_CONTROL[j];
                let slope = (du[control] - u[control]) / 1e-3;
                assert!((slope - features[j]).abs() < 1e-9, "step {k} param {j}");
            }
        }
    }

    #[test]
    fn the_integrals_are_clamped_and_reset() {
        let config = HoverControllerConfig {
            integral_limit_m_s: 3.0,
            ..HoverControllerConfig::default()
        };
        let mut c = IntegralHoverController::new(with_integral([0.0, 0.01, 0.0]), config, 0.1);
        let far = HoverObservation {
            body_position_error: [-50.0, 4.0, 0.0],
            ..Default::default()
        };
        for _ in 0..100 {
            c.act(&far);
        }
        // x: the 10 m position saturation, integrated for 10 s, clamped at 3 m s.
        assert_eq!(c.integrals(), [0.0, 3.0, -3.0]);
        c.reset();
        assert_eq!(c.integrals(), [0.0; 3]);
    }
}
