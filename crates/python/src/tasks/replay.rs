//! What another engine needs to replay a gait independently, and kestrel's own episode of
//! the same joint targets to compare with.
//!
//! The gait controller is open loop: its joint targets are a pure function of time. So a
//! replay needs only the target trajectory, the robot's servos and the simulation settings;
//! [`gait_targets`] computes the trajectory exactly as an episode does, and [`play`] drives
//! kestrel's env with any such trajectory.

use std::path::PathBuf;

use kestrel_config::{Valid, Validate};
use kestrel_policies::gait::GaitError;
use kestrel_sim::Env;
use kestrel_sim::quadruped::{
    EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedError, QuadrupedObservation,
    QuadrupedRobot,
};
use kestrel_sim::robot_file::RobotFormat;
use kestrel_sim::terrain::TerrainConfig;
use kestrel_tasks::gait::GaitObjective;
use pyo3::PyResult;
use serde::Serialize;

use crate::errors::value_error;

/// The joint targets `params`' gait sends at each of `steps` control steps, from the start
/// of an episode: the controller reset, then `targets(t)` at the times the env reports
/// (accumulated in f32 by the control period, as [`QuadrupedEnv`] accumulates them), so that
/// every value equals the episode's. Row 0 is the starting posture.
pub fn gait_targets(
    objective: &GaitObjective,
    params: &[f64],
    steps: usize,
) -> Result<Vec<[f32; 12]>, GaitError> {
    let mut controller = objective.controller(params)?;
    // What `GaitObjective::walk` does before the episode: it leaves the controller reset.
    let _ = controller.starting_posture();
    let control_dt = objective.env_config().control_dt();
    let mut t = 0.0_f32;
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        out.push(controller.targets(t));
        t += control_dt;
    }
    Ok(out)
}

/// The posture `params`' gait starts an episode standing in.
pub fn starting_posture(objective: &GaitObjective, params: &[f64]) -> Result<[f32; 12], GaitError> {
    Ok(objective.controller(params)?.starting_posture())
}

/// Control steps in an episode `seconds` long (default: `config.episode_s`), counted as the
/// env counts them.
pub fn steps_in(config: &QuadrupedConfig, seconds: Option<f32>) -> PyResult<usize> {
    let episode_s = seconds.unwrap_or(config.episode_s);
    if !(episode_s.is_finite() && episode_s > 0.0) {
        return Err(value_error(format!(
            "seconds must be positive (got {episode_s})"
        )));
    }
    let config = QuadrupedConfig {
        episode_s,
        ..config.clone()
    };
    Ok(config.episode_steps())
}

/// `friction`, checked, or the middle of `config.friction`'s range.
pub fn friction_or_middle(config: &QuadrupedConfig, friction: Option<f32>) -> PyResult<f32> {
    let [lo, hi] = config.friction;
    let f = friction.unwrap_or(0.5 * (lo + hi));
    if f.is_finite() && f > 0.0 {
        Ok(f)
    } else {
        Err(value_error(format!("friction must be positive (got {f})")))
    }
}

/// `config` on flat ground with one friction coefficient and episodes of `steps` control
/// steps: the conditions a replay in another engine can reproduce.
///
/// Checked here, where it is derived (keys relative to `[env]`).
pub fn flat_config(
    config: &QuadrupedConfig,
    friction: f32,
    steps: usize,
) -> PyResult<Valid<QuadrupedConfig>> {
    QuadrupedConfig {
        terrain: TerrainConfig::Flat,
        friction: [friction, friction],
        episode_s: steps as f32 * config.control_dt(),
        ..config.clone()
    }
    .validated()
    .map_err(|e| value_error(e.within("env")))
}

/// An episode kestrel ran on given joint targets.
pub struct Played {
    /// The env's metrics (filled in when the episode ended).
    pub metrics: EpisodeMetrics,
    /// The observation after the reset and after every step.
    pub observations: Vec<QuadrupedObservation>,
}

/// Plays `targets` (one row per control step) on `robot` under `config` (see
/// [`flat_config`]), starting standing in `initial`, until they run out or the robot falls.
pub fn play(
    robot: &QuadrupedRobot,
    config: Valid<QuadrupedConfig>,
    initial: [f32; 12],
    targets: &[[f32; 12]],
) -> Result<Played, QuadrupedError> {
    let mut env = QuadrupedEnv::new(robot.clone(), config)?;
    env.set_initial_joints(initial);
    let mut observations = vec![env.reset(0)];
    for action in targets {
        let step = env.step(action);
        observations.push(step.observation);
        if step.terminated || step.truncated {
            break;
        }
    }
    Ok(Played {
        metrics: env.outcome(),
        observations,
    })
}

/// One leg joint's servo, named as in the URDF.
#[derive(Serialize)]
pub struct JointServo {
    /// The URDF joint.
    pub joint: String,
    /// Torque limit at rest, N m.
    pub effort_nm: f32,
    /// No-load speed, where the available torque reaches zero, rad/s.
    pub velocity_rad_s: f32,
    /// Viscous joint damping, N m s/rad.
    pub damping_nms: f32,
    /// Position limits (targets are clamped into them), rad.
    pub limits_rad: [f32; 2],
    /// PD position gain, N m/rad.
    pub kp: f32,
    /// PD velocity gain, N m s/rad.
    pub kd: f32,
    /// Rotor armature on the joint, kg m^2.
    pub armature: f32,
    /// Dry joint friction (MuJoCo's `frictionloss`), N m.
    pub friction_nm: f32,
}

/// A foot as kestrel's contact model has it: a sphere on the foot link.
#[derive(Serialize)]
pub struct Foot {
    /// The URDF link carrying the foot point.
    pub link: String,
    /// Contact sphere radius, m.
    pub radius_m: f32,
}

/// Everything a replay of the gait task's episodes in another engine needs.
#[derive(Serialize)]
pub struct ReplaySetup {
    /// The robot's file, as kestrel loaded it.
    pub robot_file: PathBuf,
    /// Its format: `urdf`, or `mjcf` (whose own free joint is the floating base, and whose
    /// own actuators the replay replaces by the servo model).
    pub robot_format: RobotFormat,
    /// The actuated leg joints' servos, legs in front-left, front-right, rear-left,
    /// rear-right order, each leg's joints from the body outwards (three, or two without
    /// abduction): the order of the targets.
    pub servos: Vec<JointServo>,
    /// The servos' torque-speed line is on (off: a constant cap of `effort`).
    pub servo_line: bool,
    /// The servos track the targets' rate as a velocity reference (see `QuadrupedEnv`).
    pub velocity_feedforward: bool,
    /// Physics time step, s.
    pub dt: f32,
    /// Physics steps per control step.
    pub control_substeps: usize,
    /// Seconds per control step (one row of targets).
    pub control_dt: f32,
    /// rapier solver iterations per physics step (kestrel's setting; another engine has its
    /// own solver).
    pub solver_iterations: usize,
    /// The config's friction range (episodes draw from it per seed).
    pub friction: [f32; 2],
    /// Held-out episode length, s.
    pub episode_s: f32,
    /// Torso roll or pitch past this is a fall, degrees.
    pub fall_max_tilt_deg: f32,
    /// Hips below this height are a fall, m.
    pub fall_min_height_m: f32,
    /// The URDF root link: the floating base.
    pub base_link: String,
    /// The body frame's forward, left and up axes in the base link's frame.
    pub body_frame: [[f32; 3]; 3],
    /// The hip centre (the point kestrel reports and scores) in the base link's frame, m.
    pub hip_centre_m: [f32; 3],
    /// The feet, in leg order.
    pub feet: Vec<Foot>,
    /// What kestrel's loader changed or noticed (an inertia it recomputed, a servo value it
    /// replaced): where a replay reading the URDF itself would differ.
    pub warnings: Vec<String>,
}

/// The replay setup of `objective`'s robot and settings.
pub fn replay_setup(objective: &GaitObjective) -> ReplaySetup {
    let robot = objective.robot();
    let config = objective.env_config();
    let model = &robot.model;
    let legs = &robot.legs;
    let joints = legs.legs.iter().flat_map(|leg| leg.joints);
    // Actuated joints only: a leg without abduction has no joint for a replay to drive,
    // and no entry in the targets Python sees.
    let servos = joints
        .zip(&robot.servos)
        .filter_map(|(j, s)| Some((j?, s)))
        .map(|(j, s)| JointServo {
            joint: model.joints[j].name.clone(),
            effort_nm: s.effort,
            velocity_rad_s: s.velocity,
            damping_nms: s.damping,
            limits_rad: s.limits,
            kp: s.kp,
            kd: s.kd,
            armature: s.armature,
            friction_nm: s.friction,
        })
        .collect();
    let feet = legs
        .legs
        .iter()
        .map(|leg| Foot {
            link: model.links[leg.foot_link].name.clone(),
            radius_m: leg.foot_radius,
        })
        .collect();
    let file = model.source.clone();
    let frame = legs.frame;
    ReplaySetup {
        robot_file: file.canonicalize().unwrap_or(file),
        robot_format: model.format,
        servos,
        servo_line: config.servo.enabled,
        velocity_feedforward: config.servo.velocity_feedforward,
        dt: config.dt,
        control_substeps: config.control_substeps,
        control_dt: config.control_dt(),
        solver_iterations: config.solver_iterations,
        friction: config.friction,
        episode_s: config.episode_s,
        fall_max_tilt_deg: config.fall.max_tilt_deg,
        fall_min_height_m: config.fall.min_height_m,
        base_link: model.links[model.root].name.clone(),
        body_frame: [frame.forward, frame.left, frame.up].map(|v| v.to_array()),
        hip_centre_m: legs.hip_centre().to_array(),
        feet,
        warnings: robot.warnings.clone(),
    }
}
