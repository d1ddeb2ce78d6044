//! `configs/gradient.toml`: the hover task the study runs on, the point theta, and optim's
//! [`StudyConfig`].

use std::collections::BTreeMap;
use std::path::Path;

use kestrel_optim::study::StudyConfig;
use kestrel_policies::HoverControllerConfig;
use kestrel_sim::helicopter::HoverEnvConfig;
use serde::{Deserialize, Serialize};

use crate::config::{RunConfig, Task, resolve};
use crate::error::InputError;
use crate::tasks::hover::{HoverRobotSection, HoverRunConfig, HoverTask, split_optim_error};

/// A whole `kestrel gradient` config.
///
/// `[robot]`, `[env]` and `[policy]` are exactly a hover config's sections, so a study runs
/// on the same helicopter a `kestrel hover` search tunes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradientRunConfig {
    /// Must be `"gradient"`.
    pub task: Task,
    /// The airframe.
    #[serde(default)]
    pub robot: HoverRobotSection,
    /// The environment: model constants, gusts, wind, crash rule, episode length.
    #[serde(default)]
    pub env: HoverEnvConfig,
    /// The controller's trims and saturations.
    #[serde(default)]
    pub policy: HoverControllerConfig,
    /// The point the gradient is studied at, by parameter name; any not given take the
    /// published weak baseline's value.
    #[serde(default)]
    pub theta: BTreeMap<String, f64>,
    /// The study.
    #[serde(default)]
    pub gradient: StudyConfig,
}

impl GradientRunConfig {
    /// The hover config with this config's task sections and `theta` as its initial point,
    /// so that hover's checks and task construction are reused rather than repeated.
    fn as_hover(&self) -> HoverRunConfig {
        HoverRunConfig {
            task: Task::Hover,
            robot: self.robot.clone(),
            env: self.env.clone(),
            policy: self.policy.clone(),
            initial: self.theta.clone(),
            search: Default::default(),
            eval: Default::default(),
        }
    }

    /// The parameter vector to study at.
    pub fn theta(&self) -> Vec<f64> {
        self.as_hover().initial_params()
    }

    /// Builds the hover task, loading the URDF.
    pub fn task_instance(&self) -> Result<HoverTask, InputError> {
        self.as_hover().task_instance()
    }
}

impl RunConfig for GradientRunConfig {
    const TASK: Task = Task::Gradient;

    fn task(&self) -> Task {
        self.task
    }

    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
        if let Some(urdf) = &mut self.robot.urdf {
            resolve(urdf, "robot.urdf", base, is_overridden);
        }
    }

    fn validate(&self) -> Result<(), (String, String)> {
        self.as_hover().validate().map_err(|(key, expected)| {
            // hover calls the point `initial`; here it is `theta`.
            match key.strip_prefix("initial.") {
                Some(name) => (format!("theta.{name}"), expected),
                None => (key, expected),
            }
        })?;
        self.gradient.validate().map_err(split_optim_error)
    }
}
