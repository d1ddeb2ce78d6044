//! urdf-rs structures -> [`RobotModel`], with every check and repair the loader makes.
//!
//! In stages, one module each: the tree the joints form ([`tree`]) and the joints' own values
//! ([`joints`]); each link's collision shapes ([`shapes`], meshes read by [`meshes`]) and its `<inertial>` as written
//! ([`mass`]); massless leaf links folded into their parents ([`fold`]); and mass and inertia
//! judged per rigid body, the links joined by fixed joints, since that is what is simulated
//! ([`bodies`]).

mod bodies;
mod fold;
mod joints;
mod mass;
mod meshes;
mod shapes;
mod tree;

use std::path::Path;

use rapier3d::math::Real;
use rapier3d_urdf::urdf_rs;

use super::model::{Joint, Link, RobotModel, Shape};
use super::packages::PackageSearch;
use super::{LoadOptions, UrdfError};
use mass::WrittenMass;

/// What the stages share: where messages point, how forgiving to be, and what was noticed.
struct Ctx<'a> {
    file: &'a Path,
    options: &'a LoadOptions,
    /// Warnings about the robot and its joints, in file order.
    warnings: Vec<String>,
    /// Warnings about each link, kept apart so they come out in link order whichever stage
    /// noticed them.
    link_warnings: Vec<Vec<String>>,
    /// The `<mesh>` files, found and read once each.
    meshes: meshes::MeshFiles,
}

impl Ctx<'_> {
    fn invalid(&self, element: impl Into<String>, message: impl Into<String>) -> UrdfError {
        UrdfError::Invalid {
            file: self.file.to_path_buf(),
            element: element.into(),
            message: message.into(),
        }
    }

    fn finite(&self, element: &str, values: &[f64]) -> Result<(), UrdfError> {
        // Bounded too: a 1e30 offset is finite but overflows the simulation's f32 inertias.
        if values.iter().all(|v| v.is_finite() && v.abs() < 1.0e6) {
            Ok(())
        } else {
            Err(self.invalid(
                element,
                format!(
                    "non-finite or huge value in {values:?}; expected finite numbers below 1e6"
                ),
            ))
        }
    }

    /// Check a URDF `<origin>` (`xyz` and `rpy`) is finite.
    fn finite_pose(&self, element: &str, o: &urdf_rs::Pose) -> Result<(), UrdfError> {
        self.finite(
            element,
            &[o.xyz[0], o.xyz[1], o.xyz[2], o.rpy[0], o.rpy[1], o.rpy[2]],
        )
    }

    /// Note a warning about link `link`.
    fn warn_link(&mut self, link: usize, message: String) {
        self.link_warnings[link].push(message);
    }

    /// All warnings: the robot's and the joints', then each link's.
    fn into_warnings(self) -> Vec<String> {
        let mut out = self.warnings;
        out.extend(self.link_warnings.into_iter().flatten());
        out
    }
}

/// A link as read, before its mass is judged with the rigid body it belongs to.
struct LinkDraft {
    name: String,
    shapes: Vec<Shape>,
    mesh_collisions: usize,
    mass: WrittenMass,
}

/// Convert and validate a parsed URDF.
pub(crate) fn convert(
    file: &Path,
    robot: &urdf_rs::Robot,
    options: &LoadOptions,
) -> Result<RobotModel, UrdfError> {
    let mut ctx = Ctx {
        file,
        options,
        warnings: Vec::new(),
        link_warnings: vec![Vec::new(); robot.links.len()],
        meshes: meshes::MeshFiles::new(PackageSearch::from_env(file, &options.package_paths)),
    };
    if robot.links.is_empty() {
        return Err(UrdfError::NoLinks {
            file: file.to_path_buf(),
            hint: String::new(),
        });
    }
    let mut joints = read_joints(&mut ctx, robot)?;
    let root = tree::root(&ctx, robot, &joints)?;
    let mut drafts = read_links(&mut ctx, robot)?;
    fold::fold_massless_leaves(&mut ctx, &mut drafts, &mut joints);
    let inertials = bodies::judge(&mut ctx, &drafts, &joints, root)?;
    let links = drafts
        .into_iter()
        .zip(inertials)
        .map(|(d, inertial)| Link {
            name: d.name,
            inertial,
            shapes: d.shapes,
            mesh_collisions: d.mesh_collisions,
        })
        .collect();
    let model = RobotModel {
        name: robot.name.clone(),
        source: file.to_path_buf(),
        links,
        joints,
        root,
        warnings: ctx.into_warnings(),
        timestep: None,
        format: crate::robot_file::RobotFormat::Urdf,
    };
    require_mass(file, model.mass())?;
    Ok(model)
}

/// Every joint, each attached to the tree first: a joint naming a missing link or giving a
/// link a second parent is refused before its values are looked at.
fn read_joints(ctx: &mut Ctx, robot: &urdf_rs::Robot) -> Result<Vec<Joint>, UrdfError> {
    let mut attach = tree::Attach::new(ctx, robot)?;
    let mut joints = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        let (parent, child) = attach.joint(ctx, j)?;
        joints.push(joints::read_joint(ctx, j, parent, child)?);
    }
    Ok(joints)
}

/// Every link's collision shapes and written mass, with the checks that concern it alone.
fn read_links(ctx: &mut Ctx, robot: &urdf_rs::Robot) -> Result<Vec<LinkDraft>, UrdfError> {
    let mut drafts = Vec::with_capacity(robot.links.len());
    for (li, l) in robot.links.iter().enumerate() {
        let (shapes, mesh_collisions) = shapes::read_collisions(ctx, li, l)?;
        let mass = mass::read_inertial(ctx, l)?;
        drafts.push(LinkDraft {
            name: l.name.clone(),
            shapes,
            mesh_collisions,
            mass,
        });
    }
    Ok(drafts)
}

fn require_mass(file: &Path, mass: Real) -> Result<(), UrdfError> {
    if mass.is_nan() || mass <= 0.0 {
        return Err(UrdfError::Unusable {
            file: file.to_path_buf(),
            message: "the robot has no mass: no link has an <inertial> with a positive mass".into(),
        });
    }
    Ok(())
}
