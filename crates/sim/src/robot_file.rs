//! A robot description file in either format kestrel reads, URDF or MJCF.

use std::path::{Path, PathBuf};

use crate::urdf::{LoadOptions, RobotModel, UrdfError};

/// Which format a robot file is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotFormat {
    /// URDF (`<robot>`).
    Urdf,
    /// MJCF, MuJoCo's XML (`<mujoco>`).
    Mjcf,
}

impl RobotFormat {
    /// The format of the file at `path`, from its root element (`<mujoco>` is MJCF, anything
    /// else is read as URDF); a file that cannot be read is left to the loader to report.
    pub fn of_file(path: &Path) -> Self {
        match std::fs::read_to_string(path) {
            Ok(text) if crate::mjcf::is_mjcf_text(&text) => RobotFormat::Mjcf,
            _ => RobotFormat::Urdf,
        }
    }
}

/// A robot file and its format.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotFile {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: RobotFormat,
}

impl RobotFile {
    /// The file at `path`, its format read from its root element.
    pub fn detect(path: impl Into<PathBuf>) -> Self {
        let path = path.into();
        let format = RobotFormat::of_file(&path);
        Self { path, format }
    }

    /// Load and validate it.
    pub fn load(&self, options: &LoadOptions) -> Result<RobotModel, UrdfError> {
        match self.format {
            RobotFormat::Urdf => crate::urdf::load(&self.path, options),
            RobotFormat::Mjcf => crate::mjcf::load(&self.path, options),
        }
    }
}
