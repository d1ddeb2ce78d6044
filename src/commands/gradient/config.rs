//! `configs/gradient.toml`: the hover task the study runs on, the point theta, and optim's
//! [`StudyConfig`].

use std::collections::BTreeMap;
use std::path::Path;

use kestrel_config::file::resolve;
use kestrel_config::{ConfigFile, ConfigKind, Covers, KeyError, Valid, Validate};
use kestrel_optim::study::StudyConfig;
use kestrel_policies::HoverControllerConfig;
use kestrel_sim::helicopter::HoverEnvConfig;
use kestrel_tasks::hover::{HoverConfig, HoverRobotSection};
use serde::{Deserialize, Serialize};

/// A whole `kestrel gradient` config.
///
/// `[robot]`, `[env]` and `[policy]` are exactly a hover config's sections, so a study runs
/// on the same helicopter a `kestrel hover` search tunes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradientRunConfig {
    /// Must be `"gradient"`.
    pub task: ConfigKind,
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
    pub fn as_hover(&self) -> HoverConfig {
        HoverConfig {
            robot: self.robot.clone(),
            env: self.env.clone(),
            policy: self.policy.clone(),
            initial: self.theta.clone(),
            ..HoverConfig::default()
        }
    }

    /// [`as_hover`](Self::as_hover), checked as the hover config it is: a hover error's key
    /// is named as in this config (`theta.NAME` where hover says `initial.NAME`).
    pub fn valid_hover(&self) -> Result<Valid<HoverConfig>, KeyError> {
        self.as_hover().validated().map_err(|mut e| {
            // hover calls the point `initial`; here it is `theta`.
            if let Some(name) = e.key.strip_prefix("initial.") {
                e.key = format!("theta.{name}");
            }
            e
        })
    }
}

impl ConfigFile for GradientRunConfig {
    const KIND: ConfigKind = ConfigKind::Gradient;

    fn kind(&self) -> ConfigKind {
        self.task
    }

    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
        if let Some(urdf) = &mut self.robot.urdf {
            resolve(urdf, "robot.urdf", base, is_overridden);
        }
    }
}

impl Validate for GradientRunConfig {
    fn validate(&self) -> Result<(), KeyError> {
        self.valid_hover()?;
        self.gradient.validate().map_err(|e| e.within("gradient"))
    }
}

/// `validate` checks `[gradient]` with its own check, unconditionally.
impl Covers<StudyConfig> for GradientRunConfig {
    fn part(&self) -> &StudyConfig {
        &self.gradient
    }
}
