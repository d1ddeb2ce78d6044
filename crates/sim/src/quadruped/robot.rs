//! [`QuadrupedRobot`]: a URDF loaded, its legs found and its servos set up, once per task.

use kestrel_config::Valid;
use rapier3d::math::Real;

use super::{QuadrupedConfig, QuadrupedError, Servo, servo};
use crate::robot_file::RobotFile;
use crate::urdf::{self, Legs, RobotModel, UrdfError};

/// The project's own Aibo (`assets/aibo.urdf`), built in so that benchmarks and examples run
/// from any directory. Read through the crate's `assets`, a symlink to the repository's
/// `assets/`, so that the packaged crate carries the file.
pub const AIBO_URDF: &str = include_str!("../../assets/aibo.urdf");

/// A robot prepared for simulation: the model, its legs, servos and the loader's warnings.
#[derive(Clone, Debug)]
pub struct QuadrupedRobot {
    /// The loaded URDF.
    pub model: RobotModel,
    /// Its legs and walking frame.
    pub legs: Legs,
    /// The 12 leg servos (leg-major, 3 slots per leg); an absent slot (a leg without
    /// abduction) holds [`Servo::ABSENT`].
    pub servos: [Servo; 12],
    /// Everything noticed while loading and building.
    pub warnings: Vec<String>,
}

impl QuadrupedRobot {
    /// Load a URDF with the config's loader options and find its legs.
    pub fn load(
        path: impl AsRef<std::path::Path>,
        config: &Valid<QuadrupedConfig>,
    ) -> Result<Self, QuadrupedError> {
        let model = urdf::load(path, &config.load_options(&[]))?;
        Self::from_model(model, config)
    }

    /// Load a robot file in either format with the config's loader options and find its
    /// legs.
    /// `package_paths` are searched first for `package://` meshes.
    pub fn load_file(
        file: &RobotFile,
        config: &Valid<QuadrupedConfig>,
        package_paths: &[std::path::PathBuf],
    ) -> Result<Self, QuadrupedError> {
        Self::from_model(file.load(&config.load_options(package_paths))?, config)
    }

    /// The bundled Aibo ([`AIBO_URDF`]) under `config`'s loader options.
    pub fn aibo(config: &Valid<QuadrupedConfig>) -> Result<Self, QuadrupedError> {
        let model = urdf::load_str("assets/aibo.urdf", AIBO_URDF, &config.load_options(&[]))?;
        Self::from_model(model, config)
    }

    /// The file's standing posture of the 12 leg joint slots (leg-major), where it gives
    /// every actuated one (an MJCF `home` keyframe); absent slots at 0.
    pub fn standing_posture(&self) -> Option<[Real; 12]> {
        let mut q = [0.0; 12];
        for (slot, j) in q
            .iter_mut()
            .zip(self.legs.legs.iter().flat_map(|l| l.joints))
        {
            if let Some(j) = j {
                *slot = self.model.joints[j].home?;
            }
        }
        Some(q)
    }

    /// Find the legs of a loaded model and set up its servos.
    pub fn from_model(
        model: RobotModel,
        config: &Valid<QuadrupedConfig>,
    ) -> Result<Self, QuadrupedError> {
        let mut warnings = model.warnings.clone();
        let legs = urdf::find_legs(&model, config.forward, &mut warnings).map_err(|e| {
            UrdfError::Unusable {
                file: model.source.clone(),
                message: e.to_string(),
            }
        })?;
        let servos = servo::servos(&model, &legs, config, &mut warnings)?;
        Ok(Self {
            model,
            legs,
            servos,
            warnings,
        })
    }
}
