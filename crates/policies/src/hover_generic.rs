//! Both hover controller classes written once over any [`Scalar`]: in `f64` they are
//! [`HoverController`](crate::HoverController) and
//! [`IntegralHoverController`](crate::IntegralHoverController) (which call these functions),
//! in dual numbers they carry `d controls / d theta` through the observations' dependence on
//! the parameters, for the analytic gradient.

use kestrel_sim::autodiff::Scalar;
use kestrel_sim::helicopter::GenericObservation;

use crate::hover::HoverControllerConfig;
use crate::hover_class::{HoverClass, MAX_HOVER_PARAMS};

/// Where the integrated errors are among the lecture's features: z* - z, x* - x, y* - y.
pub(crate) const INTEGRATED_FEATURES: [usize; 3] = [0, 2, 6];

/// The lecture's 12 features (what th1..th12 multiply) of `obs`.
pub fn lecture_features<S: Scalar>(
    config: &HoverControllerConfig,
    obs: &GenericObservation<S>,
) -> [S; 12] {
    let [u, v, w] = obs.body_velocity;
    let [ex, ey, ez] = obs.body_position_error;
    let [p, q, r] = obs.body_rate;
    let n = rotation_vector_to_level(obs.quaternion_xyz);
    let pos = |e: S| (-e).clamp(-config.position_limit_m, config.position_limit_m);
    let vel = |e: S| e.clamp(-config.velocity_limit_m_s, config.velocity_limit_m_s);
    [
        pos(ez),
        w,
        pos(ex),
        vel(u),
        q,
        n[1],
        pos(ey),
        vel(v),
        p,
        n[0],
        r,
        n[2],
    ]
}

/// The rotation vector (axis times angle, body frame) that takes the attitude with
/// quaternion vector part `q_xyz` (w >= 0) back to level and facing north.
pub fn rotation_vector_to_level<S: Scalar>(q_xyz: [S; 3]) -> [S; 3] {
    let s = (q_xyz[0] * q_xyz[0] + q_xyz[1] * q_xyz[1] + q_xyz[2] * q_xyz[2]).sqrt();
    if s.re() < 1e-12 {
        return q_xyz.map(|c| c * -2.0);
    }
    let w = (-(s * s) + 1.0).max_of(0.0).sqrt();
    let angle = s.atan2(w) * 2.0;
    // The attitude's axis is the same in body and world axes; going back reverses it.
    q_xyz.map(|c| -c / s * angle)
}

/// One control period of the integrators: each integrated error advanced by `dt` times its
/// feature, then clamped to `+-limit` (anti-windup on the state, not on the control).
pub(crate) fn integrate<S: Scalar>(integrals: &mut [S; 3], lecture: &[S; 12], dt: f64, limit: f64) {
    for (i, &k) in integrals.iter_mut().zip(&INTEGRATED_FEATURES) {
        *i = (*i + lecture[k] * dt).clamp(-limit, limit);
    }
}

/// `out[controls[j]] += params[j] * features[j]`, in parameter order.
pub(crate) fn add_terms<S: Scalar>(
    out: &mut [S; 4],
    params: &[S],
    features: &[S],
    controls: &[usize],
) {
    for ((&theta, &feature), &control) in params.iter().zip(features).zip(controls) {
        out[control] += theta * feature;
    }
}

/// A hover controller of either class over scalar `S` (for the analytic gradient: its
/// parameters are dual variables).
#[derive(Clone, Debug)]
pub struct GenericHoverPolicy<S> {
    class: HoverClass,
    trims: [f64; 4],
    config: HoverControllerConfig,
    params: Vec<S>,
    integrals: [S; 3],
    dt: f64,
}

impl<S: Scalar> GenericHoverPolicy<S> {
    /// The controller of `config.class` with `params` (as many as the class has), its
    /// integrators (if any) at rest and stepped every `control_period_s`.
    ///
    /// # Panics
    /// If `params` has not the class's parameter count.
    pub fn new(params: Vec<S>, config: &HoverControllerConfig, control_period_s: f64) -> Self {
        assert_eq!(params.len(), config.class.dim(), "parameter count");
        assert!(params.len() <= MAX_HOVER_PARAMS);
        Self {
            class: config.class,
            trims: config.trims(),
            config: config.clone(),
            params,
            integrals: [S::constant(0.0); 3],
            dt: control_period_s,
        }
    }

    /// One control step: advances the integrators (if any) to `obs` and returns the
    /// controls before the clip to [-1, 1].
    pub fn unclipped(&mut self, obs: &GenericObservation<S>) -> [S; 4] {
        let lecture = lecture_features(&self.config, obs);
        let controls = self.class.controls();
        let mut out = self.trims.map(S::constant);
        add_terms(&mut out, &self.params[..12], &lecture, &controls[..12]);
        if self.class == HoverClass::Integral15 {
            let limit = self.config.integral_limit_m_s;
            integrate(&mut self.integrals, &lecture, self.dt, limit);
            add_terms(
                &mut out,
                &self.params[12..],
                &self.integrals,
                &controls[12..],
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{HoverPolicy, INTEGRAL_INITIAL, WEAK_BASELINE};
    use kestrel_sim::Policy;
    use kestrel_sim::helicopter::HoverObservation;

    fn observation(k: u32) -> HoverObservation {
        let t = f64::from(k);
        HoverObservation {
            body_velocity: [0.3 * (t * 0.3).sin(), -0.2, 0.1 * t.cos()],
            body_position_error: [1.5 * (t * 0.2).cos(), -12.0 * (t * 0.1).sin(), 0.4],
            body_rate: [0.05 * (t * 1.3).sin(), -0.02, 0.01],
            quaternion_xyz: [0.02 * (t * 0.6).sin(), 0.01, -0.03],
        }
    }

    #[test]
    fn in_f64_the_generic_controllers_are_the_controllers_bit_for_bit() {
        for (class, params) in [
            (HoverClass::Lecture12, &WEAK_BASELINE[..]),
            (HoverClass::Integral15, &INTEGRAL_INITIAL[..]),
        ] {
            let config = HoverControllerConfig {
                class,
                ..HoverControllerConfig::default()
            };
            let mut policy = HoverPolicy::new(params, config.clone(), 0.1);
            let mut generic = GenericHoverPolicy::new(params.to_vec(), &config, 0.1);
            for k in 0..60 {
                let o = observation(k);
                let clipped = generic.unclipped(&(&o).into()).map(|u| u.clamp(-1.0, 1.0));
                assert_eq!(policy.act(&o), clipped, "{class:?} step {k}");
            }
        }
    }
}
