//! URDF loading and validation.
//!
//! [`load`] reads a file, refuses what cannot be simulated with an error naming the file and
//! the element ([`UrdfError`]), repairs what it may when [`LoadOptions::repair`] is set, and
//! returns a plain [`RobotModel`] with the warnings it collected. [`find_legs`] discovers a
//! quadruped's legs from the kinematic tree and [`inspect`] summarises a file for
//! `kestrel inspect`. The loader never panics on input: urdf-rs is additionally run behind
//! `catch_unwind`, so a bug in it becomes an error too.
//!
//! It loads, by default and with a warning wherever it interprets, the idioms of the
//! descriptions ROS tools, MuJoCo, PyBullet, Drake and Pinocchio load: mass and inertia are
//! judged per rigid body (links merged across fixed joints, so a massless KDL root with the
//! mass on a fixed child is fine, and so is a sensor link's non-physical inertia inside a
//! body whose merged inertia is physical); a link below 1e-4 of its body's mass contributes
//! its mass and none of its placeholder inertia (the all-`1e-6` KDL root); a body whose
//! inertia misses the triangle inequality by at most 10% (a CAD export's rounding) is moved
//! to the nearest physical inertia, beyond that refused unless [`LoadOptions::repair`]; limits of +-1e16 mean unlimited; massless, shapeless leaf
//! links on hinges (motor rotors) are folded into their parents; tool-specific extension
//! elements (`<drake:...>`) and `<loop_joint>` are skipped.

mod convert;
mod error;
mod inertia;
mod legs;
mod model;
mod packages;
mod report;
mod scan;

use std::path::Path;

pub use error::UrdfError;
pub use legs::{
    BodyFrame, ForwardAxis, Leg, LegChain, LegPosition, Legs, NotAQuadruped, find_legs,
};
pub use model::{Geometry, Inertial, Joint, JointKind, Link, PositionGains, RobotModel, Shape};
pub use report::{LegReport, RobotReport, inspect, inspect_str};

pub(crate) use inertia::{from_shapes as inertial_from_shapes, shared_shape};
#[allow(unused_imports)]
pub(crate) use legs::rigid_groups;

/// How forgiving the loader is, and where it looks for mesh files.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadOptions {
    /// Repair what can be repaired instead of refusing it, with a warning each: non-positive
    /// masses, non-physical inertias (recomputed from the collision geometry; misses of the
    /// triangle inequality up to 10% are balanced without it), degenerate
    /// shapes (dropped), negative damping. NaN in a pose is never repaired.
    pub repair: bool,
    /// Replace implausible inertias (radius of gyration far beyond the link's size) by ones
    /// computed from the collision geometry at the URDF's mass.
    pub recompute_inertia: bool,
    /// Directories searched first for the packages `package://NAME/...` mesh files are in,
    /// before `ROS_PACKAGE_PATH`, `AMENT_PREFIX_PATH` and the directories above the URDF
    /// (each searched as ROS tools do: the directory, its subdirectory `NAME`, or a package
    /// below it whose `package.xml` names `NAME`).
    pub package_paths: Vec<std::path::PathBuf>,
}

/// A robot file's text (URDF or MJCF), or the I/O error naming the file.
pub(crate) fn read_robot_file(path: &Path) -> Result<String, UrdfError> {
    std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
        file: path.to_path_buf(),
        source,
    })
}

/// Load and validate a URDF file.
pub fn load(path: impl AsRef<Path>, options: &LoadOptions) -> Result<RobotModel, UrdfError> {
    let path = path.as_ref();
    load_str(path, &read_robot_file(path)?, options)
}

/// Load and validate URDF text; `file` is used in messages only.
pub fn load_str(
    file: impl AsRef<Path>,
    text: &str,
    options: &LoadOptions,
) -> Result<RobotModel, UrdfError> {
    let file = file.as_ref();
    let skipped = scan::prescan(file, text)?;
    let without_visuals = scan::strip_visuals(text);
    let stripped = scan::strip_extensions(&without_visuals);
    let parsed = std::panic::catch_unwind(|| rapier3d_urdf::urdf_rs::read_from_string(&stripped));
    let robot = match parsed {
        Ok(Ok(robot)) => robot,
        Ok(Err(e)) => {
            return Err(UrdfError::Parse {
                file: file.to_path_buf(),
                message: e.to_string(),
            });
        }
        Err(_) => {
            return Err(UrdfError::Parse {
                file: file.to_path_buf(),
                message: "the URDF parser failed on this document".into(),
            });
        }
    };
    let mut model = convert::convert(file, &robot, options)?;
    model.warnings.splice(0..0, skipped);
    Ok(model)
}

/// The URDF loader's checks and repairs on a robot another format was translated into
/// (MJCF): `warnings` are the translation's, put first.
pub(crate) fn load_translated(
    file: &Path,
    robot: &rapier3d_urdf::urdf_rs::Robot,
    options: &LoadOptions,
    warnings: Vec<String>,
) -> Result<RobotModel, UrdfError> {
    let mut model = convert::convert(file, robot, options)?;
    model.warnings.splice(0..0, warnings);
    Ok(model)
}
