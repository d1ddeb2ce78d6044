//! The quadruped environment for Python: joint angles and speeds, torso orientation,
//! angular and linear velocity in (float32, the simulator's precision); joint position
//! targets out, clamped to the joint limits by the servo model. Joints are the robot's
//! actuated ones ([`ActuatedJoints`]): 12 for legs of three joints, 8 for legs of two.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use kestrel_config::file::load;
use kestrel_config::{Valid, Validate};
use kestrel_sim::quadruped::{
    EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedError, QuadrupedRobot,
};
use kestrel_sim::robot_file::RobotFile;
use kestrel_tasks::GaitConfig;
use kestrel_tasks::gait::{gait_poses, gait_scene};
use kestrel_tasks::scene::Scene;

use super::Sim;
use crate::convert;
use crate::errors::value_error;
use crate::joints::ActuatedJoints;

/// What a quadruped environment is built from: the robot loaded once.
#[derive(Clone)]
pub struct QuadrupedSettings {
    pub robot: QuadrupedRobot,
    pub config: Valid<QuadrupedConfig>,
}

/// Observation layout: joint positions, joint velocities (one per actuated joint each), then
/// the torso's orientation (x, y, z, w), angular velocity and linear velocity.
const TORSO_LEN: usize = 10;
/// Where the orientation starts among the torso's entries.
const ORIENTATION: std::ops::Range<usize> = 0..4;

fn robot_error(e: QuadrupedError) -> PyErr {
    value_error(format!("{e} (key `robot.urdf` or `robot.mjcf`)"))
}

impl Sim for QuadrupedEnv {
    type Settings = QuadrupedSettings;
    type Obs = f32;
    type Act = f32;

    fn settings(
        config: Option<PathBuf>,
        env: Option<&Bound<'_, PyDict>>,
        urdf: Option<PathBuf>,
    ) -> PyResult<QuadrupedSettings> {
        let (base, config_urdf) = match config {
            Some(path) => {
                let (c, _) = load::<GaitConfig>(&path, &[]).map_err(value_error)?;
                let c = c.into_inner();
                (c.env, Some((c.robot.file(), c.robot.package_paths)))
            }
            None => (QuadrupedConfig::default(), None),
        };
        let mut table = convert::table_of(&base);
        if let Some(env) = env {
            convert::merge(&mut table, convert::to_table(env)?);
        }
        // `env` overrides derive a config from the file's: checked here, once.
        let config: QuadrupedConfig = convert::section("env", table)?;
        let config = config
            .validated()
            .map_err(|e| value_error(e.within("env")))?;
        // A robot file given here is told apart by its root element (URDF or MJCF).
        // The config's package paths are searched first for its `package://` meshes.
        let given = urdf.map(|path| (RobotFile::detect(path), Vec::new()));
        let robot = match given.or(config_urdf) {
            Some((file, package_paths)) => {
                QuadrupedRobot::load_file(&file, &config, &package_paths)
            }
            None => QuadrupedRobot::aibo(&config),
        }
        .map_err(robot_error)?;
        Ok(QuadrupedSettings { robot, config })
    }

    fn build(settings: &QuadrupedSettings) -> PyResult<Self> {
        QuadrupedEnv::new(settings.robot.clone(), settings.config.clone()).map_err(robot_error)
    }

    fn observation_len(&self) -> usize {
        2 * self.action_len() + TORSO_LEN
    }

    fn action_len(&self) -> usize {
        ActuatedJoints::of(self.robot()).len()
    }

    fn observation(&self, o: &Self::Observation) -> Vec<f32> {
        let joints = ActuatedJoints::of(self.robot());
        let mut out = Vec::with_capacity(self.observation_len());
        out.extend(joints.pick(&o.joint_positions));
        out.extend(joints.pick(&o.joint_velocities));
        out.extend(o.torso_orientation);
        out.extend(o.torso_angvel);
        out.extend(o.torso_linvel);
        out
    }

    fn action(&self, values: &[f32]) -> [f32; 12] {
        ActuatedJoints::of(self.robot()).spread(values)
    }

    fn observation_bounds(&self) -> [Vec<f32>; 2] {
        // Unbounded but finite (a diverged state is reported as zeros, never NaN), except
        // the unit quaternion.
        let joints = 2 * self.action_len();
        let mut high = vec![f32::MAX; self.observation_len()];
        high[joints..][ORIENTATION].fill(1.0);
        [high.iter().map(|h| -h).collect(), high]
    }

    fn action_bounds(&self) -> [Vec<f32>; 2] {
        let (joints, servos) = (ActuatedJoints::of(self.robot()), &self.robot().servos);
        [0, 1].map(|bound| joints.pick(&servos.map(|s| s.limits[bound])).collect())
    }

    fn control_hz(&self) -> f64 {
        1.0 / f64::from(self.config().control_dt())
    }

    fn episode_steps(&self) -> usize {
        self.config().episode_steps()
    }

    fn observation_names(&self) -> Vec<String> {
        let joints = joint_names(self.robot());
        let named = |prefix: &'static str| joints.iter().map(move |j| format!("{prefix}{j}"));
        named("q_")
            .chain(named("qd_"))
            .chain(["qx", "qy", "qz", "qw", "wx", "wy", "wz", "vx", "vy", "vz"].map(String::from))
            .collect()
    }

    fn action_names(&self) -> Vec<String> {
        joint_names(self.robot())
    }

    fn scene(&self, _: &QuadrupedSettings) -> Scene {
        gait_scene(self)
    }

    fn poses(&self) -> Vec<[f32; 7]> {
        gait_poses(self)
    }

    fn outcome_info<'py>(m: &EpisodeMetrics, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let info = PyDict::new(py);
        info.set_item("distance_m", m.distance_m)?;
        info.set_item("speed_m_s", m.speed_m_s)?;
        info.set_item("time_s", m.time_s)?;
        info.set_item("fell", m.fell)?;
        info.set_item("diverged", m.diverged)?;
        info.set_item("foot_slip_m_s", m.foot_slip_m_s)?;
        info.set_item("max_tilt_deg", m.max_tilt_deg)?;
        info.set_item("saturation", m.saturation)?;
        Ok(info)
    }
}

/// The names of the actuated leg joints, in action order (a leg's absent abduction slot has
/// no joint, and no entry).
fn joint_names(robot: &QuadrupedRobot) -> Vec<String> {
    robot
        .legs
        .legs
        .iter()
        .flat_map(|leg| leg.actuated_joints())
        .map(|j| robot.model.joints[j].name.clone())
        .collect()
}
