//! The loader's error type: every variant names the file and the element at fault.

use std::path::PathBuf;

/// Why a URDF could not be loaded or used.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    /// The file could not be read.
    #[error("{file}: cannot read the robot file: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The XML could not be parsed as URDF.
    #[error("{file}: not a valid URDF document: {message}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// The XML could not be parsed as MJCF.
    #[error("{file}: not a valid MJCF document: {message}")]
    Mjcf {
        /// The file.
        file: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// An attribute still holds an unevaluated xacro expression (`$(...)` or `${...}`).
    #[error(
        "{file}: {element} attribute `{attribute}` holds unevaluated xacro `{value}`; \
         run xacro on the file first (expected a plain number)"
    )]
    Xacro {
        /// The file.
        file: PathBuf,
        /// The element holding it, e.g. `joint "imu_joint" > origin`.
        element: String,
        /// The attribute name, e.g. `xyz`.
        attribute: String,
        /// The attribute's value.
        value: String,
    },
    /// The document declares no `<link>` (for example a xacro macro file).
    #[error("{file}: the robot has no <link> elements{hint}; expected at least one link")]
    NoLinks {
        /// The file.
        file: PathBuf,
        /// Extra context, e.g. that the file is a xacro macro.
        hint: String,
    },
    /// A value is out of range or inconsistent and cannot (or may not) be repaired.
    #[error("{file}: {element}: {message}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The element, e.g. `link "FR_calf" > inertial > mass`.
        element: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The robot is a valid URDF but the task cannot use it (e.g. not four 3-joint legs).
    #[error("{file}: {message}")]
    Unusable {
        /// The file.
        file: PathBuf,
        /// Why.
        message: String,
    },
}
