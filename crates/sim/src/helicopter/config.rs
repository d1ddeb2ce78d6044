//! The hover environment's settings, with the published model's values as defaults.

use serde::{Deserialize, Serialize};

use kestrel_config::{KeyError, Validate};

use crate::autodiff::Scalar;
use kestrel_config::check::{finite, non_negative, positive};

/// Everything that defines the hover environment except the airframe's URDF.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HoverEnvConfig {
    /// Control period in seconds (the published model: 0.1 s, 10 Hz).
    pub control_period_s: f64,
    /// Physics substeps per control period (the published model: 10, i.e. 100 Hz).
    pub substeps: u32,
    /// Control steps per episode (60 s by default; the published episode is 6000 steps).
    pub episode_steps: u32,
    /// How rapier advances the body each substep.
    pub integrator: Integrator,
    /// Hover target in world NED coordinates, metres.
    pub target_m: [f64; 3],
    /// Where each episode starts, relative to the target, world NED, metres.
    pub start_offset_m: [f64; 3],
    /// The starting attitude as roll, pitch, yaw, degrees (zero: level, facing north).
    pub start_rpy_deg: [f64; 3],
    /// How far below the target the ground is, metres. The default (25 m) lies beyond the
    /// crash box's 20 m, so it never matters to a hovering helicopter; a helicopter that
    /// descends onto it (`crash.check_altitude = false`) collides with it through rapier's
    /// full pipeline.
    pub ground_depth_m: f64,
    /// The identified XCell Tempest hover dynamics.
    pub model: XCellModel,
    /// Gust noise added to the accelerations.
    pub gusts: GustConfig,
    /// Horizontal wind.
    pub wind: WindConfig,
    /// When an episode counts as a crash.
    pub crash: CrashConfig,
}

impl Default for HoverEnvConfig {
    fn default() -> Self {
        Self {
            control_period_s: 0.1,
            substeps: 10,
            episode_steps: 600,
            integrator: Integrator::Direct,
            target_m: [0.0; 3],
            start_offset_m: [0.0; 3],
            start_rpy_deg: [0.0; 3],
            ground_depth_m: 25.0,
            model: XCellModel::default(),
            gusts: GustConfig::default(),
            wind: WindConfig::default(),
            crash: CrashConfig::default(),
        }
    }
}

impl HoverEnvConfig {
    /// The physics time step, seconds.
    pub fn substep_s(&self) -> f64 {
        self.control_period_s / f64::from(self.substeps)
    }
}

impl Validate for HoverEnvConfig {
    /// Checks every value is usable; keys are relative to this section.
    fn validate(&self) -> Result<(), KeyError> {
        positive("control_period_s", self.control_period_s)?;
        if self.substeps == 0 {
            return Err(KeyError::new("substeps", "must be an integer >= 1"));
        }
        if self.episode_steps == 0 {
            return Err(KeyError::new("episode_steps", "must be an integer >= 1"));
        }
        for (key, values) in [
            ("target_m", self.target_m),
            ("start_offset_m", self.start_offset_m),
            ("start_rpy_deg", self.start_rpy_deg),
        ] {
            for (i, v) in values.iter().enumerate() {
                finite(&format!("{key}[{i}]"), *v)?;
            }
        }
        positive("ground_depth_m", self.ground_depth_m)?;
        self.model.validate().map_err(|e| e.within("model"))?;
        self.gusts.validate().map_err(|e| e.within("gusts"))?;
        self.wind.validate().map_err(|e| e.within("wind"))?;
        self.crash.validate().map_err(|e| e.within("crash"))
    }
}

/// How the helicopter's rigid body is advanced each physics substep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// rapier's own public integration functions on the one free body (forces, gyroscopic
    /// term, velocity integration), without the constraint solver's fixed costs. Exact for
    /// a body that touches nothing, which is why any substep in which the airframe could
    /// reach the ground is stepped by the full pipeline instead.
    Direct,
    /// rapier's full `PhysicsPipeline::step`: broad phase, solver, CCD.
    Pipeline,
}

/// The published XCell Tempest hover model: body-frame accelerations per unit mass.
///
/// ```text
/// u' = -u_drag (u + wind_u) + n0
/// v' = -v_drag (v + wind_v) + tail_side_accel + n1
/// w' = -w_drag w + collective_gain a3 + n2
/// p' = -p_drag p + aileron_gain a0 + n3
/// q' = -q_drag q + elevator_gain a1 + n4
/// r' = -r_drag r + rudder_gain a2 + n5
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct XCellModel {
    /// Forward drag, 1/s.
    pub u_drag: f64,
    /// Sideways drag, 1/s.
    pub v_drag: f64,
    /// Vertical drag, 1/s.
    pub w_drag: f64,
    /// Roll rate damping, 1/s.
    pub p_drag: f64,
    /// Pitch rate damping, 1/s.
    pub q_drag: f64,
    /// Yaw rate damping, 1/s.
    pub r_drag: f64,
    /// Roll acceleration per unit aileron, rad/s^2.
    pub aileron_gain: f64,
    /// Pitch acceleration per unit elevator, rad/s^2.
    pub elevator_gain: f64,
    /// Yaw acceleration per unit rudder, rad/s^2.
    pub rudder_gain: f64,
    /// Vertical (down) acceleration per unit collective, m/s^2.
    pub collective_gain: f64,
    /// Sideways acceleration of the tail rotor's thrust, m/s^2.
    pub tail_side_accel: f64,
    /// Gravity, m/s^2 (along world +z, down).
    pub gravity: f64,
}

impl Default for XCellModel {
    fn default() -> Self {
        Self {
            u_drag: 0.18,
            v_drag: 0.43,
            w_drag: 0.49,
            p_drag: 12.78,
            q_drag: 10.12,
            r_drag: 8.16,
            aileron_gain: 33.04,
            elevator_gain: -33.32,
            rudder_gain: 70.54,
            collective_gain: -42.15,
            tail_side_accel: -0.54,
            gravity: 9.81,
        }
    }
}

impl XCellModel {
    fn validate(&self) -> Result<(), KeyError> {
        for (key, v) in [
            ("u_drag", self.u_drag),
            ("v_drag", self.v_drag),
            ("w_drag", self.w_drag),
            ("p_drag", self.p_drag),
            ("q_drag", self.q_drag),
            ("r_drag", self.r_drag),
            ("gravity", self.gravity),
        ] {
            non_negative(key, v)?;
        }
        for (key, v) in [
            ("aileron_gain", self.aileron_gain),
            ("elevator_gain", self.elevator_gain),
            ("rudder_gain", self.rudder_gain),
            ("collective_gain", self.collective_gain),
            ("tail_side_accel", self.tail_side_accel),
        ] {
            finite(key, v)?;
        }
        Ok(())
    }

    /// Body-frame linear (m/s^2) and angular (rad/s^2) accelerations, gravity excluded.
    ///
    /// `body_vel` and `body_rate` are (u, v, w) and (p, q, r); `body_wind` is the wind in the
    /// body frame; `action` is (aileron, elevator, rudder, collective), already clipped.
    /// Generic over the scalar so that the analytic gradient differentiates this very
    /// function (in `f64` it is the environment's, bit for bit).
    pub fn accelerations<S: Scalar>(
        &self,
        body_vel: [S; 3],
        body_rate: [S; 3],
        body_wind: [S; 3],
        action: [S; 4],
        noise: &[f64; 6],
    ) -> ([S; 3], [S; 3]) {
        let [u, v, w] = body_vel;
        let [p, q, r] = body_rate;
        let [a0, a1, a2, a3] = action;
        let linear = [
            (u + body_wind[0]) * -self.u_drag + noise[0],
            (v + body_wind[1]) * -self.v_drag + self.tail_side_accel + noise[1],
            w * -self.w_drag + a3 * self.collective_gain + noise[2],
        ];
        let angular = [
            p * -self.p_drag + a0 * self.aileron_gain + noise[3],
            q * -self.q_drag + a1 * self.elevator_gain + noise[4],
            r * -self.r_drag + a2 * self.rudder_gain + noise[5],
        ];
        (linear, angular)
    }
}

/// Gusts: AR(1) noise on the six accelerations, drawn once per control step.
///
/// `n_i <- ar_coefficient * n_i + innovation_gain * N(0, 1) * sigma_i * scale`; the published
/// model's innovation gain is 0.2 * 2.0 = 0.4.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GustConfig {
    /// Overall multiplier: 1 is the published gusts, 0 turns them off.
    pub scale: f64,
    /// Persistence of the noise from one control step to the next.
    pub ar_coefficient: f64,
    /// Gain on each step's fresh Gaussian draw.
    pub innovation_gain: f64,
    /// Per-axis standard deviations for (u, v, w, p, q, r).
    pub sigma: [f64; 6],
}

impl Default for GustConfig {
    fn default() -> Self {
        Self {
            scale: 1.0,
            ar_coefficient: 0.8,
            innovation_gain: 0.4,
            sigma: [0.1941, 0.2975, 0.6058, 0.1508, 0.2492, 0.0734],
        }
    }
}

impl GustConfig {
    fn validate(&self) -> Result<(), KeyError> {
        non_negative("scale", self.scale)?;
        if !(0.0..1.0).contains(&self.ar_coefficient) {
            return Err(KeyError::new(
                "ar_coefficient",
                format!("must be a number in [0, 1) (got {})", self.ar_coefficient),
            ));
        }
        non_negative("innovation_gain", self.innovation_gain)?;
        for (i, s) in self.sigma.iter().enumerate() {
            non_negative(&format!("sigma[{i}]"), *s)?;
        }
        Ok(())
    }
}

/// Which horizontal wind blows during an episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WindKind {
    /// Still air.
    None,
    /// The 2008 competition: constant per episode, each component `max_speed * U(-1, 1)`.
    Constant,
    /// The 2009 competition: per component `amplitude * sin(2 pi f t + phase) + centre`, with
    /// amplitude and centre `max_speed * U(0, 1)`, f `max_frequency * U(0, 1)`, phase
    /// `2 pi U(0, 1)`.
    Sinusoidal,
}

/// Horizontal wind, drawn per episode from the scenario seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindConfig {
    /// The wind model.
    pub kind: WindKind,
    /// Speed scale, m/s.
    pub max_speed_m_s: f64,
    /// Frequency scale of the sinusoidal wind, Hz.
    pub max_frequency_hz: f64,
}

impl Default for WindConfig {
    fn default() -> Self {
        Self {
            kind: WindKind::None,
            max_speed_m_s: 5.0,
            max_frequency_hz: 10.0,
        }
    }
}

impl WindConfig {
    fn validate(&self) -> Result<(), KeyError> {
        non_negative("max_speed_m_s", self.max_speed_m_s)?;
        non_negative("max_frequency_hz", self.max_frequency_hz)
    }
}

/// The published crash rule, checked every physics substep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CrashConfig {
    /// Largest allowed |x|, |y| (and |z| when `check_altitude`) from the target, metres.
    pub max_position_m: f64,
    /// Also apply the position bound to altitude. The original code never checks z; kestrel
    /// does by default, so a helicopter cannot fall or climb away unpunished.
    pub check_altitude: bool,
    /// Largest allowed world velocity component, m/s.
    pub max_velocity_m_s: f64,
    /// Largest allowed body rate component, rad/s.
    pub max_rate_rad_s: f64,
    /// Largest allowed tilt from level, degrees (|q_w| >= cos(max_tilt / 2)).
    pub max_tilt_deg: f64,
}

impl Default for CrashConfig {
    fn default() -> Self {
        Self {
            max_position_m: 20.0,
            check_altitude: true,
            max_velocity_m_s: 5.0,
            max_rate_rad_s: 4.0 * std::f64::consts::PI,
            max_tilt_deg: 30.0,
        }
    }
}

impl CrashConfig {
    fn validate(&self) -> Result<(), KeyError> {
        positive("max_position_m", self.max_position_m)?;
        positive("max_velocity_m_s", self.max_velocity_m_s)?;
        positive("max_rate_rad_s", self.max_rate_rad_s)?;
        if !(self.max_tilt_deg > 0.0 && self.max_tilt_deg < 180.0) {
            return Err(KeyError::new(
                "max_tilt_deg",
                format!("must be a number in (0, 180) (got {})", self.max_tilt_deg),
            ));
        }
        Ok(())
    }

    /// The tilt bound as the smallest allowed |q_w| of the attitude quaternion,
    /// `cos(max_tilt / 2)`.
    pub fn min_abs_qw(&self) -> f64 {
        (self.max_tilt_deg / 2.0).to_radians().cos()
    }

    /// The cost of one step spent crashed: the worst cost a flying helicopter can score in
    /// a step (every error at its bound), as the published penalty is built; about 1748.8
    /// with the defaults.
    pub fn penalty_per_step(&self) -> f64 {
        let half_tilt = (self.max_tilt_deg / 2.0).to_radians();
        3.0 * self.max_position_m.powi(2)
            + 3.0 * self.max_rate_rad_s.powi(2)
            + 3.0 * self.max_velocity_m_s.powi(2)
            + (1.0 - half_tilt.cos().powi(2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_crash_penalty() {
        let p = CrashConfig::default().penalty_per_step();
        assert!((p - 1748.8).abs() < 0.05, "{p}");
    }

    #[test]
    fn defaults_validate_and_bad_values_name_their_key() {
        HoverEnvConfig::default().validate().unwrap();
        let mut c = HoverEnvConfig::default();
        c.gusts.ar_coefficient = 1.5;
        assert_eq!(c.validate().unwrap_err().key, "gusts.ar_coefficient");
        let c = HoverEnvConfig {
            substeps: 0,
            ..HoverEnvConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "substeps");
    }
}
