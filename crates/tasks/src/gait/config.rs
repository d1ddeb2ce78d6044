//! `configs/gait.toml`: the sections of a gait search.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use kestrel_config::check::{finite, non_negative, positive, within};
use kestrel_config::file::resolve;
use kestrel_config::{ConfigFile, ConfigKind, Covers, KeyError, Validate};
use kestrel_optim::SearchConfig;
use kestrel_policies::GAIT_PARAM_NAMES;
use kestrel_policies::gait::AIBO_LEG_LENGTH_M;
use kestrel_sim::quadruped::QuadrupedConfig;
use kestrel_sim::robot_file::{RobotFile, RobotFormat};
use serde::{Deserialize, Serialize};

use super::velocity::{Command, CommandedSpeed};
use crate::params::check_initial;

/// `[robot]`: which quadruped, as exactly one robot file: `urdf` or `mjcf`.
///
/// An override of one of the two (`--set robot.mjcf=go1.xml`) replaces the robot, so the
/// file's other key is dropped; both set in the same place is an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitRobotSection {
    /// The robot's URDF: four legs of three actuated joints (or two: hip pitch and knee)
    /// are found in its tree.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
    /// The robot's MJCF (MuJoCo XML): legs found as for a URDF; its position actuators,
    /// joint armature, damping and frictionloss, timestep and `home` keyframe are used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mjcf: Option<PathBuf>,
    /// Directories searched first for the packages of `package://NAME/...` mesh files
    /// (before `ROS_PACKAGE_PATH`, `AMENT_PREFIX_PATH` and the directories above the robot
    /// file), each relative to the config file (from `--set`: to the current directory).
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
}

impl Default for GaitRobotSection {
    fn default() -> Self {
        Self::urdf("assets/aibo.urdf")
    }
}

impl GaitRobotSection {
    /// The robot in the URDF at `path`.
    pub fn urdf(path: impl Into<PathBuf>) -> Self {
        Self {
            urdf: Some(path.into()),
            mjcf: None,
            package_paths: Vec::new(),
        }
    }

    /// The robot in the MJCF at `path`.
    pub fn mjcf(path: impl Into<PathBuf>) -> Self {
        Self {
            urdf: None,
            mjcf: Some(path.into()),
            package_paths: Vec::new(),
        }
    }

    /// The config key naming the robot file: `robot.mjcf` where it is set, else `robot.urdf`.
    pub fn key(&self) -> &'static str {
        if self.mjcf.is_some() {
            "robot.mjcf"
        } else {
            "robot.urdf"
        }
    }

    /// The robot file (after [`Self::validate`], the one that is set).
    pub fn file(&self) -> RobotFile {
        match (&self.mjcf, &self.urdf) {
            (Some(path), _) => RobotFile {
                path: path.clone(),
                format: RobotFormat::Mjcf,
            },
            (None, path) => RobotFile {
                path: path.clone().unwrap_or_default(),
                format: RobotFormat::Urdf,
            },
        }
    }

    /// Exactly one of the two; keys are relative to `[robot]`.
    pub fn validate(&self) -> Result<(), KeyError> {
        match (&self.urdf, &self.mjcf) {
            (Some(_), None) | (None, Some(_)) => Ok(()),
            (Some(_), Some(_)) => Err(KeyError::new(
                "mjcf",
                "is set and so is robot.urdf; expected exactly one robot file (robot.urdf or \
                 robot.mjcf)",
            )),
            (None, None) => Err(KeyError::new(
                "urdf",
                "is missing: expected exactly one robot file, robot.urdf or robot.mjcf",
            )),
        }
    }

    /// Make the paths absolute (see [`ConfigFile::resolve_paths`]); an override of one key
    /// drops the file's other.
    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
        match (is_overridden("robot.urdf"), is_overridden("robot.mjcf")) {
            (true, false) => self.mjcf = None,
            (false, true) => self.urdf = None,
            _ => {}
        }
        if let Some(path) = &mut self.urdf {
            resolve(path, "robot.urdf", base, is_overridden);
        }
        if let Some(path) = &mut self.mjcf {
            resolve(path, "robot.mjcf", base, is_overridden);
        }
        for dir in &mut self.package_paths {
            resolve(dir, "robot.package_paths", base, is_overridden);
        }
    }
}

/// The speed a velocity command asks for when neither `objective.speed_m_s` nor
/// `objective.froude` is given: a moderate trot for any robot, half the Froude number of the
/// walk-run transition (about 0.5).
pub const DEFAULT_FROUDE: f64 = 0.25;

/// `objective.kind`: what a gait is searched for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveKind {
    /// Kohl & Stone's: as fast as it can walk along its starting direction.
    #[default]
    MaxSpeed,
    /// At a commanded forward speed and yaw rate, at the least cost of transport
    /// ([`velocity_score`](super::velocity::velocity_score)).
    Velocity,
}

/// `[objective]`: how an episode is scored for the search.
///
/// With `kind = "max-speed"` (the default): score = forward distance / episode length - `fall_penalty_m_s` if it fell
/// - `saturation_penalty_m_s` x (saturation - `saturation_allowance`, when positive)
/// - `slip_penalty` x (loaded-foot slip - `slip_allowance_m_s`, when positive)
/// - `servo_demand_penalty_m_s` x (servo demand - `servo_demand_allowance`, when positive),
///
/// With `kind = "velocity"` the speed term is replaced by how closely the episode held the
/// command, less the cost of transport ([`velocity_score`](super::velocity::velocity_score));
/// the penalties are the same.
///
/// where the servo demand is the gait's peak commanded joint speed over the servo's no-load
/// speed ([`servo_demand`](super::objective::servo_demand)): loci whose swing asks the
/// servos for more speed than they have saturate them however the episode goes.
///
/// The search's episodes last `search_episode_s` (held-out episodes and the robustness
/// sweep `env.episode_s`): a shorter episode ranks gaits as the long one does
/// (tests/library/episode_length.rs) at a fraction of the cost.
///
/// Why a saturation term: without it the search drives the loci faster than the servos can
/// follow (swing feet commanded at several times the servo speed limit), the motors saturate
/// about half the time and the robot's real foot paths are no longer the ones the parameters
/// describe: the feet scuff through the swing and the body rocks. The spec's mark of a clean
/// trot is a few percent saturation; the allowance leaves room for that.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitObjectiveSection {
    /// What the search looks for: `"max-speed"` or `"velocity"`.
    pub kind: ObjectiveKind,
    /// The commanded forward speed along the torso's heading, m/s (`kind = "velocity"`;
    /// this or `froude`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_m_s: Option<f64>,
    /// The commanded speed as a Froude number v^2 / (g h), h the gait's hip height
    /// (`kind = "velocity"`; this or `speed_m_s`; neither: [`DEFAULT_FROUDE`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub froude: Option<f64>,
    /// The commanded yaw rate, rad/s, counter-clockwise seen from above (`kind =
    /// "velocity"`; unset: 0, straight ahead).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_rate_rad_s: Option<f64>,
    /// m/s of score per m/s of forward-speed error (`kind = "velocity"`): above
    /// `cost_of_transport_penalty` times the cost of transport, the speed is held.
    pub speed_error_weight: f64,
    /// Subtracted per unit of cost of transport at the commanded speed, as a fraction of the
    /// commanded speed (`kind = "velocity"`). 0: off.
    pub cost_of_transport_penalty: f64,
    /// m/s of score per rad/s of yaw-rate error (`kind = "velocity"`), m, for legs as long
    /// as the ERS-210's; scales with leg length (`scale_to_robot`).
    pub yaw_rate_error_weight_m: f64,
    /// Subtracted per unit of relative error of the torso path's curvature against the
    /// commanded turn's (yaw rate / speed), as a fraction of the commanded speed (`kind =
    /// "velocity"` with a yaw rate). 0: off.
    pub turning_radius_error_weight: f64,
    /// Multiplies the default gait's period for a velocity search's initial gait (where
    /// `[initial]` sets no period): a slower step, from which the search finds the longer,
    /// cheaper strides (1: the default gait's).
    pub initial_period_scale: f64,
    /// Subtracted per degree of the episode's largest torso tilt above the allowance, m/s.
    /// 0: off.
    pub tilt_penalty_m_s: f64,
    /// Torso tilt allowed without penalty, degrees.
    pub tilt_allowance_deg: f64,
    /// Subtracted from the score of an episode that fell or diverged, m/s.
    pub fall_penalty_m_s: f64,
    /// Subtracted per unit of servo saturation (fraction of joint-substeps where the PD
    /// torque exceeded the available servo torque) above the allowance, m/s. 0: off.
    pub saturation_penalty_m_s: f64,
    /// Saturation fraction allowed without penalty, in [0, 1].
    pub saturation_allowance: f64,
    /// Subtracted per m/s of loaded-foot slip above the allowance (dimensionless: m/s of
    /// score per m/s of slip). 0: off.
    pub slip_penalty: f64,
    /// Loaded-foot slip allowed without penalty, m/s.
    pub slip_allowance_m_s: f64,
    /// Subtracted per unit of servo demand above the allowance, m/s. 0: off.
    pub servo_demand_penalty_m_s: f64,
    /// Servo demand allowed without penalty (peak commanded joint speed over no-load speed).
    pub servo_demand_allowance: f64,
    /// Length of the search's episodes, s (the held-out episodes last `env.episode_s`).
    pub search_episode_s: f32,
    /// The speeds above (the `_m_s` keys) are for legs as long as the ERS-210's (0.1301 m)
    /// and scale with the square root of the robot's leg length over that (equal Froude
    /// number), so that a penalty weighs as much against a big robot's speed as against the
    /// Aibo's. Off: as given, for any robot.
    pub scale_to_robot: bool,
}

impl Default for GaitObjectiveSection {
    fn default() -> Self {
        Self {
            kind: ObjectiveKind::MaxSpeed,
            speed_m_s: None,
            froude: None,
            yaw_rate_rad_s: None,
            speed_error_weight: 3.0,
            cost_of_transport_penalty: 0.3,
            yaw_rate_error_weight_m: 1.0,
            turning_radius_error_weight: 1.0,
            initial_period_scale: 1.0,
            tilt_penalty_m_s: 0.0,
            tilt_allowance_deg: 7.0,
            fall_penalty_m_s: 0.5,
            saturation_penalty_m_s: 1.0,
            saturation_allowance: 0.13,
            slip_penalty: 1.0,
            slip_allowance_m_s: 0.035,
            servo_demand_penalty_m_s: 0.0,
            servo_demand_allowance: 0.7,
            search_episode_s: 3.0,
            scale_to_robot: true,
        }
    }
}

impl GaitObjectiveSection {
    /// What the speeds (the `_m_s` keys) are multiplied by for a robot whose legs are
    /// `leg_length_m` long (`scale_to_robot`).
    pub fn speed_scale(&self, leg_length_m: f32) -> f64 {
        if self.scale_to_robot {
            f64::from(leg_length_m / AIBO_LEG_LENGTH_M).sqrt()
        } else {
            1.0
        }
    }

    /// What `yaw_rate_error_weight_m` is multiplied by for legs `leg_length_m` long: their
    /// length over the ERS-210's, or 1 (`scale_to_robot`). A turn of equal Froude number
    /// has a radius in proportion to the legs.
    pub fn length_scale(&self, leg_length_m: f32) -> f64 {
        if self.scale_to_robot {
            f64::from(leg_length_m / AIBO_LEG_LENGTH_M)
        } else {
            1.0
        }
    }

    /// The command, for `kind = "velocity"` (validated).
    pub fn command(&self) -> Option<Command> {
        if self.kind != ObjectiveKind::Velocity {
            return None;
        }
        let speed = match (self.speed_m_s, self.froude) {
            (Some(v), _) => CommandedSpeed::MetresPerSecond(v),
            (None, Some(froude)) => CommandedSpeed::Froude(froude),
            (None, None) => CommandedSpeed::Froude(DEFAULT_FROUDE),
        };
        Some(Command {
            speed,
            yaw_rate_rad_s: self.yaw_rate_rad_s.unwrap_or(0.0),
        })
    }

    /// Checks the command keys against `kind`.
    fn validate_command(&self) -> Result<(), KeyError> {
        let set = [
            ("speed_m_s", self.speed_m_s),
            ("froude", self.froude),
            ("yaw_rate_rad_s", self.yaw_rate_rad_s),
        ];
        if self.kind == ObjectiveKind::MaxSpeed {
            if let Some((key, _)) = set.iter().find(|(_, v)| v.is_some()) {
                return Err(KeyError::new(
                    *key,
                    "is a command: set it with objective.kind = \"velocity\" (the default \
                     \"max-speed\" walks as fast as it can)",
                ));
            }
            return Ok(());
        }
        match (self.speed_m_s, self.froude) {
            (Some(_), Some(_)) => {
                return Err(KeyError::new(
                    "froude",
                    "is the speed command too: set speed_m_s or froude, not both",
                ));
            }
            (None, None) => {}
            (Some(v), None) => positive("speed_m_s", v)?,
            (None, Some(froude)) => positive("froude", froude)?,
        }
        match self.yaw_rate_rad_s {
            Some(w) => finite("yaw_rate_rad_s", w),
            None => Ok(()),
        }
    }

    /// Checks the weights; keys are relative to `[objective]`.
    pub fn validate(&self) -> Result<(), KeyError> {
        self.validate_command()?;
        non_negative("speed_error_weight", self.speed_error_weight)?;
        non_negative("cost_of_transport_penalty", self.cost_of_transport_penalty)?;
        non_negative("yaw_rate_error_weight_m", self.yaw_rate_error_weight_m)?;
        non_negative(
            "turning_radius_error_weight",
            self.turning_radius_error_weight,
        )?;
        positive("initial_period_scale", self.initial_period_scale)?;
        non_negative("tilt_penalty_m_s", self.tilt_penalty_m_s)?;
        non_negative("tilt_allowance_deg", self.tilt_allowance_deg)?;
        non_negative("fall_penalty_m_s", self.fall_penalty_m_s)?;
        non_negative("saturation_penalty_m_s", self.saturation_penalty_m_s)?;
        within("saturation_allowance", self.saturation_allowance, 0.0, 1.0)?;
        non_negative("slip_penalty", self.slip_penalty)?;
        non_negative("slip_allowance_m_s", self.slip_allowance_m_s)?;
        non_negative("servo_demand_penalty_m_s", self.servo_demand_penalty_m_s)?;
        non_negative("servo_demand_allowance", self.servo_demand_allowance)?;
        positive("search_episode_s", self.search_episode_s)?;
        Ok(())
    }
}

/// `[eval]`: the held-out evaluation and the robustness sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitEvalSection {
    /// Held-out episodes (terrain and friction seeds the search never saw).
    pub episodes: usize,
    /// Held-out episodes per setting of the robustness sweep (0 skips the sweep).
    pub robustness_episodes: usize,
}

impl Default for GaitEvalSection {
    fn default() -> Self {
        Self {
            episodes: 10,
            robustness_episodes: 5,
        }
    }
}

/// A whole gait config (`configs/gait.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitConfig {
    /// Must be `"gait"`.
    pub task: ConfigKind,
    /// The robot.
    #[serde(default)]
    pub robot: GaitRobotSection,
    /// The simulation: time step, solver, motors and servo model, ground, falls.
    #[serde(default)]
    pub env: QuadrupedConfig,
    /// Initial gait parameters by name; any not given take the robot's default gait (a
    /// deliberately poor trot (short quick steps) scaled to its legs).
    #[serde(default)]
    pub initial: BTreeMap<String, f64>,
    /// How the gait drives the joints.
    #[serde(default)]
    pub policy: GaitPolicySection,
    /// How episodes are scored.
    #[serde(default)]
    pub objective: GaitObjectiveSection,
    /// The search.
    #[serde(default)]
    pub search: SearchConfig,
    /// The held-out evaluation.
    #[serde(default)]
    pub eval: GaitEvalSection,
}

impl GaitConfig {
    /// The defaults of every section for the robot at `urdf`.
    pub fn for_robot(urdf: impl Into<PathBuf>) -> Self {
        Self {
            task: ConfigKind::Gait,
            robot: GaitRobotSection::urdf(urdf),
            env: QuadrupedConfig::default(),
            initial: BTreeMap::new(),
            policy: GaitPolicySection::default(),
            objective: GaitObjectiveSection::default(),
            search: SearchConfig::default(),
            eval: GaitEvalSection::default(),
        }
    }
}

impl ConfigFile for GaitConfig {
    const KIND: ConfigKind = ConfigKind::Gait;

    fn kind(&self) -> ConfigKind {
        self.task
    }

    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
        self.robot.resolve_paths(base, is_overridden);
    }

    fn resolve_defaults(&mut self, is_set: &dyn Fn(&str) -> bool) -> Result<(), KeyError> {
        self.timestep_from_robot(is_set)
    }

    fn input_files(&self) -> Vec<(String, PathBuf)> {
        vec![(self.robot.key().to_owned(), self.robot.file().path)]
    }
}

impl Validate for GaitConfig {
    fn validate(&self) -> Result<(), KeyError> {
        self.robot.validate().map_err(|e| e.within("robot"))?;
        self.env.validate().map_err(|e| e.within("env"))?;
        check_initial(&self.initial, &GAIT_PARAM_NAMES, "gait").map_err(|e| e.within("initial"))?;
        self.policy.validate().map_err(|e| e.within("policy"))?;
        self.objective
            .validate()
            .map_err(|e| e.within("objective"))?;
        self.search
            .validate_for(GAIT_PARAM_NAMES.len())
            .map_err(|e| e.within("search"))?;
        kestrel_config::check::at_least("eval.episodes", self.eval.episodes as u64, 1)
    }
}

/// `validate` checks `[env]` with its own check, unconditionally.
impl Covers<QuadrupedConfig> for GaitConfig {
    fn part(&self) -> &QuadrupedConfig {
        &self.env
    }
}

mod policy;
mod timestep;

pub use policy::GaitPolicySection;

#[cfg(test)]
mod tests;

#[cfg(test)]
mod robot_tests;

#[cfg(test)]
mod timestep_tests;
