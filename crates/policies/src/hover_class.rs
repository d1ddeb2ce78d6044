//! The hover controller classes a search can tune (`policy.class`), with what a search
//! needs of each: parameter names, scales, default initial point, and one controller type
//! that flies either.

use kestrel_sim::Policy;
use kestrel_sim::helicopter::{HoverAction, HoverObservation};
use serde::{Deserialize, Serialize};

use crate::hover::{
    HOVER_PARAM_CONTROL, HOVER_PARAM_NAMES, HOVER_PARAM_SCALE, HoverController,
    HoverControllerConfig, WEAK_BASELINE,
};
use crate::hover_integral::{INTEGRAL_PARAM_CONTROL, IntegralHoverController};

/// Which hover controller is searched (the config's `policy.class`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HoverClass {
    /// The lecture's 12 parameters ([`HoverController`]).
    #[default]
    #[serde(rename = "lecture12")]
    Lecture12,
    /// The 12 plus integral action on the body-frame position error
    /// ([`IntegralHoverController`]).
    #[serde(rename = "integral15")]
    Integral15,
}

/// The `integral15` class's parameter names: the lecture's, then the three integral gains.
pub const INTEGRAL_PARAM_NAMES: [&str; 15] = [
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
    "collective_iz",
    "elevator_ix",
    "aileron_iy",
];

/// The `integral15` class's scales: the lecture's, then each integral gain's, its
/// proportional gain's scale over 5 s (an integral that catches up with the proportional
/// term in about 5 s).
pub const INTEGRAL_PARAM_SCALE: [f64; 15] = [
    0.05, 0.1, 0.02, 0.03, 0.05, 0.4, 0.02, 0.03, 0.05, 0.4, 0.05, 0.1, // the lecture's
    0.01, 0.004, 0.004, // integral gains
];

/// The `integral15` class's default initial point: the weak baseline with integral gains
/// of its proportional gains over 10 s, a slow integrator that the baseline flies stably.
pub const INTEGRAL_INITIAL: [f64; 15] = [
    -0.0513, 0.1348, 0.0185, -0.0322, 0.0, -0.3952, 0.0196, -0.0367, 0.0, 0.37375, 0.0,
    0.09845, // the weak baseline
    -0.00513, 0.00185, 0.00196, // its position gains / 10 s
];

impl HoverClass {
    /// The config name (`lecture12`, `integral15`).
    pub fn name(self) -> &'static str {
        match self {
            HoverClass::Lecture12 => "lecture12",
            HoverClass::Integral15 => "integral15",
        }
    }

    /// The parameters' names, in vector order.
    pub fn names(self) -> &'static [&'static str] {
        match self {
            HoverClass::Lecture12 => &HOVER_PARAM_NAMES,
            HoverClass::Integral15 => &INTEGRAL_PARAM_NAMES,
        }
    }

    /// The number of parameters.
    pub fn dim(self) -> usize {
        self.names().len()
    }

    /// Each parameter's search scale.
    pub fn scale(self) -> &'static [f64] {
        match self {
            HoverClass::Lecture12 => &HOVER_PARAM_SCALE,
            HoverClass::Integral15 => &INTEGRAL_PARAM_SCALE,
        }
    }

    /// The default initial point: the weak baseline (with slow integrators for
    /// `integral15`).
    pub fn default_initial(self) -> &'static [f64] {
        match self {
            HoverClass::Lecture12 => &WEAK_BASELINE,
            HoverClass::Integral15 => &INTEGRAL_INITIAL,
        }
    }

    /// Which control each parameter drives: 0 aileron, 1 elevator, 2 rudder, 3 collective.
    pub fn controls(self) -> &'static [usize] {
        match self {
            HoverClass::Lecture12 => &HOVER_PARAM_CONTROL,
            HoverClass::Integral15 => &INTEGRAL_PARAM_CONTROL,
        }
    }
}

/// A hover controller of either class, as a search flies it.
#[derive(Clone, Debug, PartialEq)]
pub enum HoverPolicy {
    /// The lecture's controller.
    Lecture12(HoverController),
    /// The controller with integral action.
    Integral15(IntegralHoverController),
}

/// The most parameters a hover class has: the size of a features buffer.
pub const MAX_HOVER_PARAMS: usize = 15;

impl HoverPolicy {
    /// The controller of `config.class` with `params` (as many as the class has), its
    /// integrators (if any) stepped every `control_period_s`.
    ///
    /// # Panics
    /// If `params` has not the class's parameter count.
    pub fn new(params: &[f64], config: HoverControllerConfig, control_period_s: f64) -> Self {
        assert_eq!(params.len(), config.class.dim(), "parameter count");
        match config.class {
            HoverClass::Lecture12 => {
                let mut theta = [0.0; 12];
                theta.copy_from_slice(params);
                HoverPolicy::Lecture12(HoverController::new(theta, config))
            }
            HoverClass::Integral15 => {
                let mut theta = [0.0; 15];
                theta.copy_from_slice(params);
                let c = IntegralHoverController::new(theta, config, control_period_s);
                HoverPolicy::Integral15(c)
            }
        }
    }

    /// The class.
    pub fn class(&self) -> HoverClass {
        match self {
            HoverPolicy::Lecture12(_) => HoverClass::Lecture12,
            HoverPolicy::Integral15(_) => HoverClass::Integral15,
        }
    }

    /// One control step: advances the controller's memory (the integrators) to `obs`,
    /// writes what each parameter multiplies into `features[..dim]` (the gradient of the
    /// controls with respect to the parameters) and returns the controls before the clip
    /// to [-1, 1].
    pub fn advance(
        &mut self,
        obs: &HoverObservation,
        features: &mut [f64; MAX_HOVER_PARAMS],
    ) -> HoverAction {
        match self {
            HoverPolicy::Lecture12(c) => {
                features[..12].copy_from_slice(&c.features(obs));
                c.unclipped(obs)
            }
            HoverPolicy::Integral15(c) => c.advance(obs, features),
        }
    }
}

impl Policy<HoverObservation, HoverAction> for HoverPolicy {
    fn reset(&mut self) {
        match self {
            HoverPolicy::Lecture12(c) => c.reset(),
            HoverPolicy::Integral15(c) => c.reset(),
        }
    }

    fn act(&mut self, obs: &HoverObservation) -> HoverAction {
        match self {
            HoverPolicy::Lecture12(c) => c.act(obs),
            HoverPolicy::Integral15(c) => c.act(obs),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_class_has_one_name_scale_initial_value_and_control_per_parameter() {
        for class in [HoverClass::Lecture12, HoverClass::Integral15] {
            let n = class.dim();
            assert_eq!(class.scale().len(), n);
            assert_eq!(class.default_initial().len(), n);
            assert_eq!(class.controls().len(), n);
            assert!(class.scale().iter().all(|s| *s > 0.0));
        }
        // The integral class extends the lecture's: same first 12 names, scales and start.
        let (l, i) = (HoverClass::Lecture12, HoverClass::Integral15);
        assert_eq!(&i.names()[..12], l.names());
        assert_eq!(&i.scale()[..12], l.scale());
        assert_eq!(&i.default_initial()[..12], l.default_initial());
        assert_eq!(&i.controls()[..12], l.controls());
        let parsed: HoverControllerConfig = toml::from_str("class = \"integral15\"").unwrap();
        assert_eq!(parsed.class.name(), "integral15");
        assert!(toml::from_str::<HoverControllerConfig>("class = \"pid\"").is_err());
    }
}
