//! kestrel's environments from Python: one environment (what the Gymnasium classes wrap)
//! and a vector of them stepped in Rust on the rayon pool, both with the GIL released
//! while the physics runs.
//!
//! [`Sim`] is what the Python side needs of a kestrel [`Env`]: its observation and action as
//! flat numpy vectors, their lengths and bounds, and how to build it from a settings dict;
//! the classes are generated for each simulator by [`env_classes!`]. The lengths belong to an
//! environment, not its type: a quadruped's are its robot's actuated joints'.

mod classes;
mod hover;
mod quadruped;
mod reference;
mod render;
mod stepper;
mod vector;

pub use classes::{PyHoverEnv, PyHoverVecEnv, PyQuadrupedEnv, PyQuadrupedVecEnv};

use std::path::PathBuf;

use numpy::Element;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use kestrel_sim::Env;
use kestrel_tasks::scene::Scene;

/// A kestrel environment as Python sees it.
pub trait Sim: Env<Action: Clone, Outcome: Send> + Send + Sized + 'static {
    /// What the environment is built from: a robot and its config section.
    type Settings: Clone + Send + Sync;
    /// The dtype of observations (the simulator's own precision).
    type Obs: Element + Copy + Send + Sync;
    /// The dtype of actions.
    type Act: Element + Copy + Send + Sync;

    /// The settings: a config file's env section and robot (`config`), with `env` (a dict
    /// of `[env]` keys) written over it and `urdf` replacing the robot.
    fn settings(
        config: Option<PathBuf>,
        env: Option<&Bound<'_, PyDict>>,
        urdf: Option<PathBuf>,
    ) -> PyResult<Self::Settings>;

    /// A fresh environment.
    fn build(settings: &Self::Settings) -> PyResult<Self>;

    /// Length of [`Self::observation`]'s vectors.
    fn observation_len(&self) -> usize;

    /// Length of the vectors [`Self::action`] takes.
    fn action_len(&self) -> usize;

    /// The observation as a flat vector ([`Self::observation_len`] long).
    fn observation(&self, observation: &Self::Observation) -> Vec<Self::Obs>;

    /// The action from a flat vector, [`Self::action_len`] long (checked by the caller).
    fn action(&self, values: &[Self::Act]) -> Self::Action;

    /// Lower and upper bounds of every observation entry.
    fn observation_bounds(&self) -> [Vec<Self::Obs>; 2];

    /// Lower and upper bounds of every action entry.
    fn action_bounds(&self) -> [Vec<Self::Act>; 2];

    /// Control steps per second of simulated time (a video's natural frame rate).
    fn control_hz(&self) -> f64;

    /// Control steps of a whole episode.
    fn episode_steps(&self) -> usize;

    /// The names of the observation's entries.
    fn observation_names(&self) -> Vec<String>;

    /// The names of the action's entries.
    fn action_names(&self) -> Vec<String>;

    /// The replay scene of this environment's robot (no frames): what `render()` draws.
    fn scene(&self, settings: &Self::Settings) -> Scene;

    /// The pose of every body of [`Self::scene`] now.
    fn poses(&self) -> Vec<[f32; 7]>;

    /// What a finished episode measured (Gymnasium's final `info`).
    fn outcome_info<'py>(outcome: &Self::Outcome, py: Python<'py>) -> PyResult<Bound<'py, PyDict>>;
}
