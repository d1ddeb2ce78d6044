//! MJCF (MuJoCo XML) loading.
//!
//! [`load`] parses a file with mjcf-rs (the parser of dimforge's `rapier3d-mjcf`, vendored
//! with its geom-orientation merge fixed: `vendor/mjcf-rs/PATCHES.md`), which inlines
//! `<include>`s, bakes `<default>` classes into every element and converts angles to radians,
//! and turns the body tree into the same description a URDF becomes: one link per body, one
//! joint per MJCF joint (a chain through massless links where a body has several), the
//! collision geoms as shapes, each body's `<inertial>` (or, as MuJoCo's `inertiafromgeom`
//! does, the mass of its geoms). That description then goes through the URDF loader's own
//! checks and repairs ([`crate::urdf`]), so leg finding, mass judging and the quadruped build
//! are one code path for both formats.
//!
//! What the MJCF says beyond a URDF is kept on the model: position actuators' `kp`, `kv` and
//! `forcerange` (the joints' servos), joint `armature`, `damping` and `frictionloss`, the
//! `home` keyframe (or the first one) as each joint's standing angle, and `<option
//! timestep>` where the file writes it. Contact parameters (`solref`, `solimp`, `condim`,
//! `margin`, geom `friction`) are not translated: kestrel's contacts are rapier's, with the
//! scenario's ground friction.

mod actuators;
mod geoms;
mod tree;

use std::path::Path;

use crate::urdf::{self, LoadOptions, RobotModel, UrdfError};

/// Load and validate an MJCF file.
pub fn load(path: impl AsRef<Path>, options: &LoadOptions) -> Result<RobotModel, UrdfError> {
    let path = path.as_ref();
    load_str(path, &urdf::read_robot_file(path)?, options)
}

/// Load and validate MJCF text; `file` is used in messages and its directory to find
/// `<include>`d files and meshes (`meshdir`).
pub fn load_str(
    file: impl AsRef<Path>,
    text: &str,
    options: &LoadOptions,
) -> Result<RobotModel, UrdfError> {
    let file = file.as_ref();
    let base = file.parent().unwrap_or(Path::new("."));
    let parsed = std::panic::catch_unwind(|| mjcf_rs::Model::from_str(text, base));
    let model = match parsed {
        Ok(Ok(model)) => model,
        Ok(Err(e)) => return Err(not_mjcf(file, e.to_string())),
        Err(_) => return Err(not_mjcf(file, "the MJCF parser failed on this document")),
    };
    let translated = tree::translate(file, base, &model)?;
    let mut robot = urdf::load_translated(file, &translated.robot, options, translated.warnings)?;
    actuators::apply(file, &model, &translated.joint_of, &mut robot)?;
    robot.timestep = written_timestep(text).map(|t| t as f32);
    robot.format = crate::robot_file::RobotFormat::Mjcf;
    Ok(robot)
}

/// The physics time step MJCF `text` writes itself (its last `<option timestep>`), s: `None`
/// where it writes none (MuJoCo would take its default, 0.002 s) or writes one that is not a
/// number (which mjcf-rs refuses). The file's own text only: an `<option>` in an
/// `<include>`d file is not seen. What [`load`] keeps as [`RobotModel::timestep`].
pub fn written_timestep(text: &str) -> Option<f64> {
    tree::Written::scan(text)
        .timestep
        .and_then(|t| t.trim().parse().ok())
}

/// Whether XML `text` is MJCF: its root element is `<mujoco>`.
pub fn is_mjcf_text(text: &str) -> bool {
    let body = text
        .trim_start_matches('\u{feff}')
        .split("<?xml")
        .last()
        .unwrap_or("");
    // The first element that is not a comment or declaration.
    let mut rest = body;
    loop {
        let Some(i) = rest.find('<') else {
            return false;
        };
        rest = &rest[i..];
        if rest.starts_with("<!--") {
            rest = rest.find("-->").map_or("", |j| &rest[j + 3..]);
        } else if rest.starts_with("<?") || rest.starts_with("<!") {
            rest = rest.find('>').map_or("", |j| &rest[j + 1..]);
        } else {
            return rest[1..].starts_with("mujoco");
        }
    }
}

fn not_mjcf(file: &Path, message: impl Into<String>) -> UrdfError {
    UrdfError::Mjcf {
        file: file.to_path_buf(),
        message: message.into(),
    }
}
