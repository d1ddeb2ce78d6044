//! [`QuadrupedConfig`]: every simulator setting of the quadruped task, with defaults.

use kestrel_config::check::{non_negative, positive, require};
use kestrel_config::{KeyError, Validate};
use rapier3d::math::Real;
use serde::{Deserialize, Serialize};

use crate::terrain::TerrainConfig;
use crate::urdf::{ForwardAxis, LoadOptions};

/// The servo model. Values left out come from the URDF (`<limit effort velocity>`,
/// `<dynamics damping>`); set them to override placeholder values in third-party files.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoConfig {
    /// Apply the torque-speed line (available torque falling linearly from `effort` at rest
    /// to zero at `velocity`). Off: a constant torque cap of `effort`.
    pub enabled: bool,
    /// Override of every leg joint's `effort`, N m.
    pub effort_nm: Option<Real>,
    /// Override of every leg joint's `velocity` (no-load speed), rad/s.
    pub velocity_rad_s: Option<Real>,
    /// Override of every leg joint's `<dynamics damping>`, N m s/rad.
    pub damping_nms: Option<Real>,
    /// Replace placeholder URDF values (zero or absurd effort, speed under 1 rad/s, damping
    /// that eats the whole torque) by a stand-in servo scaled to the robot (the Aibo's torque,
    /// a quadruped servo's speed: [`STAND_IN_SPEED`](super::STAND_IN_SPEED)), with a warning.
    /// Off: such values are refused (or, for damping, kept with a warning).
    pub replace_placeholders: bool,
    /// The PD loop tracks the targets' velocity as well as their position, as a servo
    /// following a streamed trajectory does: the velocity reference is the targets' rate over
    /// the last control period (at most the no-load speed), so the damping term resists only
    /// the lag. Off: a position
    /// servo, whose damping brakes every motion (the joint lags a moving target by
    /// `kd / kp` times its speed and saturates sooner).
    pub velocity_feedforward: bool,
}

impl ServoConfig {
    /// Check the overrides; keys are relative to `[servo]`.
    pub fn validate(&self) -> Result<(), KeyError> {
        if let Some(v) = self.effort_nm {
            positive("effort_nm", v)?;
        }
        if let Some(v) = self.velocity_rad_s {
            positive("velocity_rad_s", v)?;
        }
        if let Some(v) = self.damping_nms {
            non_negative("damping_nms", v)?;
        }
        Ok(())
    }
}

impl Default for ServoConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            effort_nm: None,
            velocity_rad_s: None,
            damping_nms: None,
            replace_placeholders: true,
            velocity_feedforward: true,
        }
    }
}

/// A PD gain of the leg servos: derived from the robot (`"auto"`), or one number for every
/// leg joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gain {
    /// Derived per joint from the URDF (see [`Servo`](super::Servo)'s `kp` and `kd`).
    Auto,
    /// The same value on every leg joint.
    Value(Real),
}

impl Serialize for Gain {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Gain::Auto => serializer.serialize_str("auto"),
            Gain::Value(v) => serializer.serialize_f32(*v),
        }
    }
}

impl<'de> Deserialize<'de> for Gain {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct GainVisitor;
        impl serde::de::Visitor<'_> for GainVisitor {
            type Value = Gain;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("\"auto\" or a number")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Gain, E> {
                match v {
                    "auto" => Ok(Gain::Auto),
                    other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Gain, E> {
                Ok(Gain::Value(v as Real))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Gain, E> {
                Ok(Gain::Value(v as Real))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Gain, E> {
                Ok(Gain::Value(v as Real))
            }
        }
        deserializer.deserialize_any(GainVisitor)
    }
}

impl Gain {
    /// Checks a given value; `auto` is always valid.
    fn validate(self, key: &str, zero_allowed: bool) -> Result<(), KeyError> {
        match self {
            Gain::Auto => Ok(()),
            Gain::Value(v) if zero_allowed => non_negative(key, v),
            Gain::Value(v) => positive(key, v),
        }
    }
}

/// When an episode counts as a fall.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct FallConfig {
    /// Torso roll or pitch beyond this, degrees.
    pub max_tilt_deg: Real,
    /// Torso (centre of the hips) below this height above the ground, m.
    pub min_height_m: Real,
}

impl Default for FallConfig {
    fn default() -> Self {
        Self {
            max_tilt_deg: 60.0,
            min_height_m: 0.05,
        }
    }
}

/// Everything the quadruped simulation needs besides the robot itself.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct QuadrupedConfig {
    /// Physics time step, s. A gait config that sets none takes an MJCF robot's `<option
    /// timestep>` instead, with the control substeps that keep 100 Hz control (kestrel-tasks).
    pub dt: Real,
    /// rapier solver iterations per step.
    pub solver_iterations: usize,
    /// Projected Gauss-Seidel sweeps over the constraints in each solver iteration (rapier's
    /// `num_internal_pgs_iterations`). A second sweep reuses the iteration's multibody mass
    /// matrix, the step's dominant cost, and settles the motors' damping against the
    /// contacts: with one, a standing robot with critically damped servos creeps 6 mm/s.
    pub pgs_iterations: usize,
    /// Physics steps per control step (one `Env::step`).
    pub control_substeps: usize,
    /// PD position gain of the joint motors, N m/rad (force-based: physical units), or
    /// `auto` (the default): each joint's servo effort at a 0.1 rad error.
    pub kp: Gain,
    /// PD velocity gain of the joint motors, N m s/rad, or `auto` (the default): each joint
    /// critically damped (2 sqrt(kp I), I the leg's inertia about the joint plus the armature).
    pub kd: Gain,
    /// Rotor armature (reflected inertia) added on every leg joint, kg m^2.
    pub armature: Real,
    /// The servo model.
    pub servo: ServoConfig,
    /// The ground.
    pub terrain: TerrainConfig,
    /// Ground friction coefficient, drawn uniformly from `[low, high]` per scenario seed.
    pub friction: [Real; 2],
    /// Episode length, s.
    pub episode_s: Real,
    /// The fall rule.
    pub fall: FallConfig,
    /// Which way is forward on the robot's base link.
    pub forward: ForwardAxis,
    /// Recompute implausible URDF inertias (placeholders such as 1 kg m^2 on a 0.1 kg link)
    /// from the collision geometry when loading, with a warning each; plausible ones are kept.
    pub recompute_inertia: bool,
    /// Repair invalid URDF values (with warnings) instead of refusing the file.
    pub repair: bool,
}

impl Default for QuadrupedConfig {
    fn default() -> Self {
        Self {
            dt: 0.005,
            solver_iterations: 1,
            pgs_iterations: 2,
            control_substeps: 2,
            kp: Gain::Auto,
            kd: Gain::Auto,
            armature: 0.001,
            servo: ServoConfig::default(),
            terrain: TerrainConfig::Flat,
            friction: [0.7, 1.0],
            episode_s: 8.0,
            fall: FallConfig::default(),
            forward: ForwardAxis::Auto,
            recompute_inertia: true,
            repair: false,
        }
    }
}

impl QuadrupedConfig {
    /// The URDF loader's options under this config, mesh packages looked for first in
    /// `package_paths` (the gait config's `robot.package_paths`).
    pub fn load_options(&self, package_paths: &[std::path::PathBuf]) -> LoadOptions {
        LoadOptions {
            repair: self.repair,
            recompute_inertia: self.recompute_inertia,
            package_paths: package_paths.to_vec(),
        }
    }

    /// Seconds of simulated time per control step.
    pub fn control_dt(&self) -> Real {
        self.dt * self.control_substeps as Real
    }

    /// Control steps in one episode.
    pub fn episode_steps(&self) -> usize {
        (self.episode_s / self.control_dt()).round().max(1.0) as usize
    }
}

impl Validate for QuadrupedConfig {
    /// Check every value; the error names the key, relative to `[env]`.
    fn validate(&self) -> Result<(), KeyError> {
        positive("dt", self.dt)?;
        require(self.dt <= 0.02, "dt", || {
            format!("must be at most 0.02 s (got {})", self.dt)
        })?;
        require(
            (1..=64).contains(&self.solver_iterations),
            "solver_iterations",
            || format!("must be 1 to 64 (got {})", self.solver_iterations),
        )?;
        require(
            (1..=64).contains(&self.pgs_iterations),
            "pgs_iterations",
            || format!("must be 1 to 64 (got {})", self.pgs_iterations),
        )?;
        require(
            (1..=100).contains(&self.control_substeps),
            "control_substeps",
            || format!("must be 1 to 100 (got {})", self.control_substeps),
        )?;
        self.kp.validate("kp", false)?;
        self.kd.validate("kd", true)?;
        non_negative("armature", self.armature)?;
        self.servo.validate().map_err(|e| e.within("servo"))?;
        self.terrain.validate().map_err(|e| e.within("terrain"))?;
        let [lo, hi] = self.friction;
        require(
            lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi,
            "friction",
            || format!("must be [low, high] with 0 < low <= high (got [{lo}, {hi}])"),
        )?;
        positive("episode_s", self.episode_s)?;
        let tilt = self.fall.max_tilt_deg;
        require(
            tilt.is_finite() && tilt > 0.0 && tilt <= 180.0,
            "fall.max_tilt_deg",
            || format!("must be in (0, 180] (got {tilt})"),
        )?;
        non_negative("fall.min_height_m", self.fall.min_height_m)
    }
}
