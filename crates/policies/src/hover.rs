//! The lecture's 12-parameter hover controller.
//!
//! ```text
//! u_collective = th1 f1(z* - z) + th2 z'
//! u_elevator   = th3 f2(x* - x) + th4 f4(x') + th5 q + th6 n_y
//! u_aileron    = th7 f3(y* - y) + th8 f5(y') + th9 p + th10 n_x
//! u_rudder     = th11 r + th12 n_z
//! ```
//! Positions and rates in the body frame, `n` the rotation vector (body frame) that brings
//! the helicopter back to level and facing north, `f_i` saturations (clip to a bound).
//! Fixed trims are added, and each control is clipped to [-1, 1].

use kestrel_config::KeyError;
use kestrel_config::check::{positive, within};
use kestrel_sim::Policy;
use kestrel_sim::helicopter::{HoverAction, HoverObservation};
use serde::{Deserialize, Serialize};

use crate::hover_class::HoverClass;
use crate::hover_generic;

/// The parameters' names, th1 to th12 in order.
pub const HOVER_PARAM_NAMES: [&str; 12] = [
    "collective_z",
    "collective_w",
    "elevator_x",
    "elevator_u",
    "elevator_q",
    "elevator_pitch",
    "aileron_y",
    "aileron_v",
    "aileron_p",
    "aileron_roll",
    "rudder_r",
    "rudder_yaw",
];

/// Which control each parameter drives: 0 aileron, 1 elevator, 2 rudder, 3 collective.
pub const HOVER_PARAM_CONTROL: [usize; 12] = [3, 3, 1, 1, 1, 1, 0, 0, 0, 0, 2, 2];

/// The published weak baseline (Abbeel, Coates and Ng) mapped onto th1..th12.
pub const WEAK_BASELINE: [f64; 12] = [
    -0.0513, 0.1348, // collective
    0.0185, -0.0322, 0.0, -0.3952, // elevator
    0.0196, -0.0367, 0.0, 0.37375, // aileron
    0.0, 0.09845, // rudder
];

/// Each parameter's typical magnitude: the unit in which searches perturb and step it.
/// Position gains are a few hundredths (an error of metres must not saturate the controls),
/// attitude gains a few tenths.
pub const HOVER_PARAM_SCALE: [f64; 12] = [
    0.05, 0.1, // collective
    0.02, 0.03, 0.05, 0.4, // elevator
    0.02, 0.03, 0.05, 0.4, // aileron
    0.05, 0.1, // rudder
];

/// Fixed offsets and saturation bounds: the parts of the controller that are not searched.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HoverControllerConfig {
    /// Collective trim (hover collective is about 9.81 / 42.15 = 0.233).
    pub trim_collective: f64,
    /// Aileron trim (offsets the tail rotor's side thrust).
    pub trim_aileron: f64,
    /// Elevator trim.
    pub trim_elevator: f64,
    /// Rudder trim.
    pub trim_rudder: f64,
    /// Bound of the position-error saturations f1, f2, f3, m.
    pub position_limit_m: f64,
    /// Bound of the velocity saturations f4, f5, m/s.
    pub velocity_limit_m_s: f64,
    /// The controller class: the lecture's 12 parameters, or 15 with integral action.
    pub class: HoverClass,
    /// Anti-windup of the `integral15` class: each integrated position error is clamped to
    /// this many metre-seconds.
    pub integral_limit_m_s: f64,
}

impl Default for HoverControllerConfig {
    fn default() -> Self {
        Self {
            trim_collective: 0.23,
            trim_aileron: 0.02,
            trim_elevator: 0.0,
            trim_rudder: 0.0,
            position_limit_m: 10.0,
            velocity_limit_m_s: 5.0,
            class: HoverClass::default(),
            integral_limit_m_s: 20.0,
        }
    }
}

impl HoverControllerConfig {
    /// Check the trims (in [-1, 1]) and saturation bounds (> 0); keys are relative to
    /// `[policy]`.
    pub fn validate(&self) -> Result<(), KeyError> {
        for (key, v) in [
            ("trim_collective", self.trim_collective),
            ("trim_aileron", self.trim_aileron),
            ("trim_elevator", self.trim_elevator),
            ("trim_rudder", self.trim_rudder),
        ] {
            within(key, v, -1.0, 1.0)?;
        }
        positive("position_limit_m", self.position_limit_m)?;
        positive("velocity_limit_m_s", self.velocity_limit_m_s)?;
        positive("integral_limit_m_s", self.integral_limit_m_s)
    }

    /// The trims in control order (aileron, elevator, rudder, collective).
    pub fn trims(&self) -> HoverAction {
        [
            self.trim_aileron,
            self.trim_elevator,
            self.trim_rudder,
            self.trim_collective,
        ]
    }
}

/// The lecture's hover controller; see the [module docs](self).
///
/// ```
/// use kestrel_policies::HoverController;
/// use kestrel_sim::helicopter::HoverObservation;
///
/// let controller = HoverController::weak_baseline();
/// let at_hover = controller.action(&HoverObservation::default());
/// // At the target the controls are the trims: aileron 0.02, collective 0.23.
/// assert_eq!(at_hover, [0.02, 0.0, 0.0, 0.23]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct HoverController {
    params: [f64; 12],
    config: HoverControllerConfig,
}

impl HoverController {
    /// A controller with parameters `params` (th1..th12) and `config`'s trims and bounds.
    pub fn new(params: [f64; 12], config: HoverControllerConfig) -> Self {
        Self { params, config }
    }

    /// The published weak baseline with the published trims.
    pub fn weak_baseline() -> Self {
        Self::new(WEAK_BASELINE, HoverControllerConfig::default())
    }

    /// The controller's fixed settings.
    pub fn config(&self) -> &HoverControllerConfig {
        &self.config
    }

    /// What each parameter multiplies: the control is the trim plus the sum of
    /// `params[j] * features[j]` over the parameters j that drive it
    /// ([`HOVER_PARAM_CONTROL`]), before clipping. Being linear in the parameters, this is
    /// also the gradient of the unclipped controls with respect to them.
    pub fn features(&self, obs: &HoverObservation) -> [f64; 12] {
        hover_generic::lecture_features(&self.config, &obs.into())
    }

    /// The controls for `obs`, each clipped to [-1, 1].
    pub fn action(&self, obs: &HoverObservation) -> HoverAction {
        self.unclipped(obs).map(|u| u.clamp(-1.0, 1.0))
    }

    /// The controls before the clip to [-1, 1]: trims plus `theta_j * features_j`.
    pub fn unclipped(&self, obs: &HoverObservation) -> HoverAction {
        let mut out = self.config.trims();
        for ((theta, feature), control) in self
            .params
            .iter()
            .zip(self.features(obs))
            .zip(HOVER_PARAM_CONTROL)
        {
            out[control] += theta * feature;
        }
        out
    }
}

/// The rotation vector (axis times angle, body frame) that takes the attitude with
/// quaternion vector part `q_xyz` (w >= 0) back to level and facing north.
pub fn rotation_vector_to_level(q_xyz: [f64; 3]) -> [f64; 3] {
    hover_generic::rotation_vector_to_level(q_xyz)
}

impl Policy<HoverObservation, HoverAction> for HoverController {
    fn act(&mut self, obs: &HoverObservation) -> HoverAction {
        self.action(obs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published weak baseline in its own form (quaternion terms, not rotation vector).
    fn published_weak_baseline(o: &HoverObservation) -> HoverAction {
        let [u, v, w] = o.body_velocity;
        let [ex, ey, ez] = o.body_position_error;
        let [qx, qy, qz] = o.quaternion_xyz;
        [
            -0.0196 * ey - 0.0367 * v - 0.7475 * qx + 0.02,
            -0.0185 * ex - 0.0322 * u + 0.7904 * qy,
            -0.1969 * qz,
            0.0513 * ez + 0.1348 * w + 0.23,
        ]
    }

    #[test]
    fn mapped_weak_baseline_matches_the_published_formula_near_hover() {
        let c = HoverController::weak_baseline();
        for k in 0..200 {
            let t = f64::from(k);
            let o = HoverObservation {
                body_velocity: [
                    0.5 * (t * 0.3).sin(),
                    -0.4 * (t * 0.7).cos(),
                    0.3 * (t * 1.1).sin(),
                ],
                body_position_error: [
                    2.0 * (t * 0.2).cos(),
                    -1.5 * (t * 0.5).sin(),
                    (t * 0.9).cos(),
                ],
                body_rate: [
                    0.2 * (t * 1.3).sin(),
                    -0.1 * t.cos(),
                    0.05 * (t * 0.4).sin(),
                ],
                quaternion_xyz: [
                    0.04 * (t * 0.6).sin(),
                    0.03 * (t * 0.8).cos(),
                    -0.05 * (t * 0.1).sin(),
                ],
            };
            let (ours, theirs) = (c.action(&o), published_weak_baseline(&o));
            for i in 0..4 {
                // Only the small-angle approximation n = -2 q separates the two.
                assert!(
                    (ours[i] - theirs[i]).abs() < 1e-4,
                    "{k} {i}: {ours:?} vs {theirs:?}"
                );
            }
        }
    }

    #[test]
    fn rotation_vector_is_exact_for_large_angles() {
        // A 90 degree roll right: q = (sin 45, 0, 0); back to level is -90 degrees about x.
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let n = rotation_vector_to_level([s, 0.0, 0.0]);
        assert!((n[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{n:?}");
        assert_eq!(rotation_vector_to_level([0.0; 3]), [0.0, 0.0, 0.0]);
    }

    #[test]
    fn saturations_and_clipping() {
        let c = HoverController::new([1.0; 12], HoverControllerConfig::default());
        let far = HoverObservation {
            body_position_error: [0.0, 0.0, -20.0],
            ..Default::default()
        };
        // f1 clips the 20 m error at 10 m; the control is then clipped to 1.
        assert_eq!(c.features(&far)[0], 10.0);
        assert_eq!(c.action(&far)[3], 1.0);
        assert!((c.unclipped(&far)[3] - 10.23).abs() < 1e-12);
    }

    #[test]
    fn features_are_the_gradient_of_the_controls() {
        let c = HoverController::weak_baseline();
        let o = HoverObservation {
            body_velocity: [0.1, -0.2, 0.3],
            body_position_error: [1.0, 2.0, -0.5],
            body_rate: [0.05, 0.02, -0.03],
            quaternion_xyz: [0.01, -0.02, 0.03],
        };
        let base = c.unclipped(&o);
        let features = c.features(&o);
        for j in 0..12 {
            let mut p = WEAK_BASELINE;
            p[j] += 1e-3;
            let moved = HoverController::new(p, c.config().clone()).unclipped(&o);
            let control = HOVER_PARAM_CONTROL[j];
            assert!(((moved[control] - base[control]) / 1e-3 - features[j]).abs() < 1e-9);
        }
    }
}
