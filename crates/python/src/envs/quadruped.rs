//! The quadruped environment for Python: joint angles and speeds, torso orientation,
//! angular and linear velocity in (float32, the simulator's precision); 12 joint position
//! targets out, clamped to the joint limits by the servo model.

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

/// What a quadruped environment is built from: the robot loaded once.
#[derive(Clone)]
pub struct QuadrupedSettings {
    pub robot: QuadrupedRobot,
    pub config: Valid<QuadrupedConfig>,
}

/// Observation layout: joint positions, joint velocities, torso orientation (x, y, z, w),
/// torso angular velocity, torso linear velocity.
const JOINTS: usize = 12;
const ORIENTATION: std::ops::Range<usize> = 24..28;

fn robot_error(e: QuadrupedError) -> PyErr {
    value_error(format!("{e} (key `robot.urdf` or `robot.mjcf`)"))
}

impl Sim for QuadrupedEnv {
    type Settings = QuadrupedSettings;
    type Obs = f32;
    type Act = f32;
    const OBS_LEN: usize = 34;
    const ACT_LEN: usize = 12;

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

    fn write_observation(o: &Self::Observation, out: &mut [f32]) {
        out[..JOINTS].copy_from_slice(&o.joint_positions);
        out[JOINTS..2 * JOINTS].copy_from_slice(&o.joint_velocities);
        out[ORIENTATION].copy_from_slice(&o.torso_orientation);
        out[28..31].copy_from_slice(&o.torso_angvel);
        out[31..34].copy_from_slice(&o.torso_linvel);
    }

    fn action(values: &[f32]) -> [f32; 12] {
        std::array::from_fn(|i| values[i])
    }

    fn observation_bounds(_: &QuadrupedSettings) -> [Vec<f32>; 2] {
        // Unbounded but finite (a diverged state is reported as zeros, never NaN), except
        // the unit quaternion.
        let mut high = vec![f32::MAX; Self::OBS_LEN];
        high[ORIENTATION].fill(1.0);
        [high.iter().map(|h| -h).collect(), high]
    }

    fn action_bounds(&self) -> [Vec<f32>; 2] {
        let servos = &self.robot().servos;
        [
            servos.iter().map(|s| s.limits[0]).collect(),
            servos.iter().map(|s| s.limits[1]).collect(),
        ]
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

/// The names of the 12 leg joint slots, in action order. The action stays 12 wide for legs
/// without abduction: an absent slot (`LEG_abduction_absent`, bounds [0, 0]) drives nothing.
fn joint_names(robot: &QuadrupedRobot) -> Vec<String> {
    robot
        .legs
        .legs
        .iter()
        .flat_map(|leg| {
            leg.joints.map(|j| match j {
                Some(j) => robot.model.joints[j].name.clone(),
                None => format!("{}_abduction_absent", leg.position.name()),
            })
        })
        .collect()
}
