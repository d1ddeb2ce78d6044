//! `configs/hover.toml`: the sections of a hover search.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use kestrel_config::file::resolve;
use kestrel_config::{ConfigFile, ConfigKind, Covers, KeyError, Validate};
use kestrel_optim::SearchConfig;
use kestrel_policies::HoverControllerConfig;
use kestrel_sim::helicopter::HoverEnvConfig;
use serde::{Deserialize, Serialize};

use crate::params::{EvalSection, check_initial};

/// `[robot]`: which airframe.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HoverRobotSection {
    /// The helicopter's URDF; unset means the bundled `assets/helicopter.urdf`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
}

/// A whole hover config (`configs/hover.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoverConfig {
    /// Must be `"hover"`.
    pub task: ConfigKind,
    /// The airframe.
    #[serde(default)]
    pub robot: HoverRobotSection,
    /// The environment: model constants, gusts, wind, crash rule, episode length.
    #[serde(default)]
    pub env: HoverEnvConfig,
    /// The controller's class, trims and saturations.
    #[serde(default)]
    pub policy: HoverControllerConfig,
    /// Initial parameters by name (the class's names); any not given take the class's
    /// default (the published weak baseline, with slow integrators for `integral15`).
    #[serde(default)]
    pub initial: BTreeMap<String, f64>,
    /// The search.
    #[serde(default)]
    pub search: SearchConfig,
    /// The held-out evaluation.
    #[serde(default)]
    pub eval: EvalSection,
}

impl Default for HoverConfig {
    /// The defaults of every section: the bundled helicopter in the published gusts.
    fn default() -> Self {
        Self {
            task: ConfigKind::Hover,
            robot: HoverRobotSection::default(),
            env: HoverEnvConfig::default(),
            policy: HoverControllerConfig::default(),
            initial: BTreeMap::new(),
            search: SearchConfig::default(),
            eval: EvalSection::default(),
        }
    }
}

impl HoverConfig {
    /// Checks the sections a hover objective is built from (`[env]`, `[policy]`,
    /// `[initial]`), not the search's: what a study at a point needs too.
    pub fn validate_task(&self) -> Result<(), KeyError> {
        self.env.validate().map_err(|e| e.within("env"))?;
        self.policy.validate().map_err(|e| e.within("policy"))?;
        let class = self.policy.class;
        let task = format!("hover ({} class)", class.name());
        check_initial(&self.initial, class.names(), &task).map_err(|e| e.within("initial"))
    }
}

impl ConfigFile for HoverConfig {
    const KIND: ConfigKind = ConfigKind::Hover;

    fn kind(&self) -> ConfigKind {
        self.task
    }

    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
        if let Some(urdf) = &mut self.robot.urdf {
            resolve(urdf, "robot.urdf", base, is_overridden);
        }
    }

    fn input_files(&self) -> Vec<(String, PathBuf)> {
        self.robot
            .urdf
            .iter()
            .map(|p| ("robot.urdf".to_owned(), p.clone()))
            .collect()
    }
}

impl Validate for HoverConfig {
    fn validate(&self) -> Result<(), KeyError> {
        self.validate_task()?;
        self.search
            .validate_for(self.policy.class.dim())
            .map_err(|e| e.within("search"))?;
        self.eval.validate().map_err(|e| e.within("eval"))
    }
}

/// `validate` (through `validate_task`) checks `[env]` with its own check, unconditionally.
impl Covers<HoverEnvConfig> for HoverConfig {
    fn part(&self) -> &HoverEnvConfig {
        &self.env
    }
}
