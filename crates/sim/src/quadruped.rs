//! The quadruped task: a URDF robot on a rapier multibody with a floating base, PD servos
//! with a torque-speed line, on flat or rough ground, as a Gymnasium-like [`Env`].
//!
//! Build once with [`QuadrupedEnv::new`]; every [`Env::reset`] restores the robot's world
//! exactly as built and adds the scenario's ground (terrain and friction drawn from the seed).
//! An action is 12 joint position targets, legs in [`LegPosition::ALL`] order, three joint
//! slots each from the body outwards (abduction, hip pitch, knee). A leg without abduction
//! (two hinges) keeps its abduction slot: absent, it has no joint, its target is ignored and
//! its observed angle and speed are 0 ([`Legs::actuated_slots`](crate::urdf::Legs::actuated_slots)
//! says which slots are real). The reward is forward progress (m) of the torso along the
//! walking direction at reset. A fall (torso roll or pitch past `fall.max_tilt_deg`, or the
//! hips below `fall.min_height_m`) or a divergence (NaN) terminates the episode; it never
//! panics.
//!
//! The config is checked once, where it is built, into a [`Valid`](kestrel_config::Valid)
//! [`QuadrupedConfig`]; the robot's loaders and the env take only that, and check nothing
//! again:
//!
//! ```
//! use kestrel_config::Validate;
//! use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
//!
//! let config = QuadrupedConfig { episode_s: 0.5, ..QuadrupedConfig::default() };
//! let config = config.validated().unwrap();
//! let robot = QuadrupedRobot::aibo(&config).unwrap();
//! let env = QuadrupedEnv::new(robot, config).unwrap();
//! assert_eq!(env.config().episode_s, 0.5);
//!
//! let bad = QuadrupedConfig { dt: 0.0, ..QuadrupedConfig::default() };
//! assert_eq!(bad.validated().unwrap_err().key, "dt");
//! ```
//!
//! A config that has not been checked does not reach them:
//!
//! ```compile_fail
//! use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedRobot};
//!
//! let robot = QuadrupedRobot::aibo(&QuadrupedConfig { dt: 0.0, ..QuadrupedConfig::default() });
//! ```
//!
//! ```compile_fail
//! use kestrel_config::Validate;
//! use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
//!
//! let valid = QuadrupedConfig::default().validated().unwrap();
//! let robot = QuadrupedRobot::aibo(&valid).unwrap();
//! let env = QuadrupedEnv::new(robot, QuadrupedConfig { dt: 0.0, ..QuadrupedConfig::default() });
//! ```

mod bodies;
mod build;
mod circle_fit;
mod config;
mod env;
mod geometry;
mod metrics;
mod robot;
mod servo;
mod state;
mod travel;

use rapier3d::math::Real;
use rapier3d::prelude::JointAxis;

pub use bodies::BodyShapes;
pub use circle_fit::{Circle, CircleFit};
pub use config::{FallConfig, Gain, QuadrupedConfig, ServoConfig};
pub use env::QuadrupedEnv;
pub use geometry::walking_direction;
pub use metrics::EpisodeMetrics;
pub use robot::{AIBO_URDF, QuadrupedRobot};
pub use servo::{AUTO_KP_ERROR_RAD, MAX_PLAUSIBLE_SPEED, STAND_IN_SPEED, Servo};
pub use travel::heading_rad;

use crate::urdf::{LegPosition, UrdfError};

/// The floating base's dofs in the robot multibody's generalized vectors (rapier puts the
/// root's six first): its translation along world x, y, z, then its rotation.
const BASE_TRANSLATION: std::ops::Range<usize> = 0..3;
const BASE_ROTATION: std::ops::Range<usize> = 3..6;
/// The base's vertical translation (world z is up).
const BASE_HEIGHT: usize = 2;
/// A leg hinge's angle among its joint's coordinates (rapier indexes them by [`JointAxis`]).
const HINGE_ANGLE: usize = JointAxis::AngX as usize;

/// Why a quadruped env could not be built.
#[derive(Debug, thiserror::Error)]
pub enum QuadrupedError {
    /// The URDF is bad or not a usable quadruped.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
}

/// What the controller sees after each step. Fixed-size: no allocation per step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadrupedObservation {
    /// Simulated time since reset, s.
    pub time: Real,
    /// World position of the torso (the centre of the hips), m.
    pub torso_position: [Real; 3],
    /// Orientation of the body frame (forward, left, up) in the world, quaternion x, y, z, w.
    pub torso_orientation: [Real; 4],
    /// Torso roll and pitch, rad.
    pub roll_pitch: [Real; 2],
    /// Torso linear velocity in the world, m/s.
    pub torso_linvel: [Real; 3],
    /// Torso angular velocity in the world, rad/s.
    pub torso_angvel: [Real; 3],
    /// Leg joint angles, rad (leg-major, [`LegPosition::ALL`] order; an absent slot 0).
    pub joint_positions: [Real; 12],
    /// Leg joint speeds, rad/s.
    pub joint_velocities: [Real; 12],
    /// Whether each foot bears load (the ground pushed on it in the last physics step).
    pub foot_contacts: [bool; 4],
}

/// Leg positions, re-exported for callers indexing actions.
pub const LEGS: [LegPosition; 4] = LegPosition::ALL;
