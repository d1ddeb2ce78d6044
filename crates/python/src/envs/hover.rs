//! The hover environment for Python: the published error state in (float64), the four
//! controls out.

use std::f64::consts::PI;
use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use kestrel_config::file::load;
use kestrel_config::{Valid, Validate};
use kestrel_sim::helicopter::{
    FlightStatus, HelicopterBody, HoverEnv, HoverEnvConfig, HoverOutcome,
};
use kestrel_tasks::HoverConfig;
use kestrel_tasks::hover::{hover_poses, hover_scene};
use kestrel_tasks::scene::Scene;

use super::Sim;
use crate::convert;
use crate::errors::value_error;

/// What a hover environment is built from.
#[derive(Clone)]
pub struct HoverSettings {
    pub body: HelicopterBody,
    pub config: Valid<HoverEnvConfig>,
}

/// The published observation's clip bounds, in observation order: body velocity (m/s),
/// body-frame position error (m), body rate (rad/s), attitude quaternion x, y, z.
const OBSERVATION_BOUNDS: [f64; 4] = [5.0, 20.0, 4.0 * PI, 1.0];
/// The 12 published state errors.
const OBSERVATION_LEN: usize = 12;
/// Aileron, elevator, rudder, collective.
const ACTION_LEN: usize = 4;

impl Sim for HoverEnv {
    type Settings = HoverSettings;
    type Obs = f64;
    type Act = f64;

    fn settings(
        config: Option<PathBuf>,
        env: Option<&Bound<'_, PyDict>>,
        urdf: Option<PathBuf>,
    ) -> PyResult<HoverSettings> {
        let (base, config_urdf) = match config {
            Some(path) => {
                let (c, _) = load::<HoverConfig>(&path, &[]).map_err(value_error)?;
                let c = c.into_inner();
                (c.env, c.robot.urdf)
            }
            None => (HoverEnvConfig::default(), None),
        };
        let mut table = convert::table_of(&base);
        if let Some(env) = env {
            convert::merge(&mut table, convert::to_table(env)?);
        }
        // `env` overrides derive a config from the file's: checked here, once.
        let config: HoverEnvConfig = convert::section("env", table)?;
        let config = config
            .validated()
            .map_err(|e| value_error(e.within("env")))?;
        let body = match urdf.or(config_urdf) {
            Some(path) => HelicopterBody::from_file(&path)
                .map_err(|e| value_error(format!("{e} (key `robot.urdf`)")))?,
            None => HelicopterBody::bundled(),
        };
        Ok(HoverSettings { body, config })
    }

    fn build(settings: &HoverSettings) -> PyResult<Self> {
        HoverEnv::new(&settings.body, settings.config.clone())
            .map_err(|e| value_error(e.within("env")))
    }

    fn observation_len(&self) -> usize {
        OBSERVATION_LEN
    }

    fn action_len(&self) -> usize {
        ACTION_LEN
    }

    fn observation(&self, o: &Self::Observation) -> Vec<f64> {
        [
            o.body_velocity,
            o.body_position_error,
            o.body_rate,
            o.quaternion_xyz,
        ]
        .concat()
    }

    fn action(&self, values: &[f64]) -> [f64; 4] {
        [values[0], values[1], values[2], values[3]]
    }

    fn observation_bounds(&self) -> [Vec<f64>; 2] {
        let high: Vec<f64> = OBSERVATION_BOUNDS.iter().flat_map(|&b| [b; 3]).collect();
        [high.iter().map(|h| -h).collect(), high]
    }

    fn action_bounds(&self) -> [Vec<f64>; 2] {
        // The env clips every control to [-1, 1].
        [vec![-1.0; ACTION_LEN], vec![1.0; ACTION_LEN]]
    }

    fn control_hz(&self) -> f64 {
        1.0 / self.config().control_period_s
    }

    fn episode_steps(&self) -> usize {
        self.config().episode_steps as usize
    }

    fn observation_names(&self) -> Vec<String> {
        [
            "u", "v", "w", "x_err", "y_err", "z_err", "p", "q", "r", "qx", "qy", "qz",
        ]
        .map(String::from)
        .to_vec()
    }

    fn action_names(&self) -> Vec<String> {
        ["aileron", "elevator", "rudder", "collective"]
            .map(String::from)
            .to_vec()
    }

    fn scene(&self, settings: &HoverSettings) -> Scene {
        hover_scene(&settings.body)
    }

    fn poses(&self) -> Vec<[f32; 7]> {
        hover_poses(self)
    }

    fn outcome_info<'py>(outcome: &HoverOutcome, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let status = match outcome.status {
            FlightStatus::Flying => "flying",
            FlightStatus::Crashed => "crashed",
            FlightStatus::Diverged => "diverged",
        };
        let info = PyDict::new(py);
        info.set_item("status", status)?;
        info.set_item("flown_steps", outcome.flown_steps)?;
        info.set_item("sum_squared_position_m2", outcome.sum_squared_position_m2)?;
        Ok(info)
    }
}
