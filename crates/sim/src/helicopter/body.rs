//! The helicopter's rigid body from its URDF: every link merged into one body.
//!
//! The published hover model treats the airframe as one rigid body, so kestrel walks the
//! URDF's tree of fixed joints from its root link, sums the links' inertials (parallel axis
//! theorem) and keeps each collision shape at its place. The result is expressed about the
//! centre of mass, in the model's body frame (x forward, y right, z down); the URDF itself is
//! in the ROS convention (x forward, y left, z up). This module is the one place where the
//! two meet.

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::urdf_rs;

/// Why a URDF cannot be the helicopter's body.
#[derive(Debug, thiserror::Error)]
pub enum BodyError {
    /// The file could not be read or is not valid URDF.
    #[error("{path}: cannot load URDF: {message}")]
    Parse {
        /// The URDF file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// The file has no `<link>`.
    #[error("{path}: the URDF has no <link> elements")]
    NoLinks {
        /// The URDF file.
        path: PathBuf,
    },
    /// The links do not form one tree joined by fixed joints.
    #[error("{path}: {message}")]
    Structure {
        /// The URDF file.
        path: PathBuf,
        /// What is wrong, naming the joint or link.
        message: String,
    },
    /// A link's inertial is physically impossible.
    #[error("{path}: link `{link}`: {message}")]
    Inertial {
        /// The URDF file.
        path: PathBuf,
        /// The link.
        link: String,
        /// What is wrong with its `<inertial>`.
        message: String,
    },
}

/// The merged body: mass properties about the centre of mass, in the body frame (FRD).
#[derive(Clone, Debug)]
pub struct HelicopterBody {
    /// The robot's name in the URDF.
    pub name: String,
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Inertia tensor about the centre of mass in the body frame, kg m^2.
    pub inertia_kg_m2: Matrix3<f64>,
    /// Collision shapes and their poses relative to the centre of mass, body frame.
    pub shapes: Vec<(SharedShape, Pose)>,
    /// Things the loader noticed and worked around (unsupported shapes, ...).
    pub warnings: Vec<String>,
}

/// The project's own airframe (`assets/helicopter.urdf`), built into the library so the
/// environment works without any file at hand. Read through the crate's `assets`, a symlink to
/// the repository's `assets/`, so that the packaged crate carries the file.
pub const BUNDLED_URDF: &str = include_str!("../../assets/helicopter.urdf");

impl HelicopterBody {
    /// Loads and merges the URDF at `path`.
    pub fn from_file(path: &Path) -> Result<Self, BodyError> {
        let text = std::fs::read_to_string(path).map_err(|e| BodyError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        Self::from_str(&text, path)
    }

    /// The bundled airframe.
    pub fn bundled() -> Self {
        Self::from_str(BUNDLED_URDF, Path::new("assets/helicopter.urdf"))
            .expect("the bundled helicopter URDF is valid (tested)")
    }

    /// Parses and merges URDF `text`; `path` names it in errors.
    pub fn from_str(text: &str, path: &Path) -> Result<Self, BodyError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| BodyError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        merge(&robot, path)
    }
}

fn isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// Poses of every link in the root link's frame, through fixed joints only.
fn link_poses(
    robot: &urdf_rs::Robot,
    path: &Path,
) -> Result<HashMap<String, Isometry3<f64>>, BodyError> {
    let structure = |message: String| BodyError::Structure {
        path: path.to_owned(),
        message,
    };
    let children: std::collections::HashSet<&str> =
        robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !children.contains(n))
        .collect();
    let [root] = roots[..] else {
        return Err(structure(format!(
            "expected exactly one root link (a link that is no joint's child), found {}: {:?}",
            roots.len(),
            roots
        )));
    };
    let mut poses = HashMap::from([(root.to_owned(), Isometry3::identity())]);
    let mut queue = VecDeque::from([root]);
    while let Some(parent) = queue.pop_front() {
        for joint in robot.joints.iter().filter(|j| j.parent.link == parent) {
            if !matches!(joint.joint_type, urdf_rs::JointType::Fixed) {
                return Err(structure(format!(
                    "joint `{}` is {:?}: the helicopter is one rigid body, so every joint \
                     must be fixed",
                    joint.name, joint.joint_type
                )));
            }
            let pose = poses[parent] * isometry(&joint.origin);
            if poses.insert(joint.child.link.clone(), pose).is_some() {
                return Err(structure(format!(
                    "link `{}` is reached twice (joint `{}` closes a loop)",
                    joint.child.link, joint.name
                )));
            }
            queue.push_back(joint.child.link.as_str());
        }
    }
    if let Some(orphan) = robot.links.iter().find(|l| !poses.contains_key(&l.name)) {
        return Err(structure(format!(
            "link `{}` is not connected to the root link `{root}`",
            orphan.name
        )));
    }
    Ok(poses)
}

fn check_inertial(link: &urdf_rs::Link, path: &Path) -> Result<Matrix3<f64>, BodyError> {
    let bad = |message: String| BodyError::Inertial {
        path: path.to_owned(),
        link: link.name.clone(),
        message,
    };
    let m = link.inertial.mass.value;
    let i = &link.inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    if !m.is_finite() || m < 0.0 {
        return Err(bad(format!("mass must be a finite number >= 0 (got {m})")));
    }
    if tensor.iter().any(|v| !v.is_finite()) {
        return Err(bad("inertia has a non-finite entry".into()));
    }
    if m > 0.0 {
        let eig = tensor.symmetric_eigenvalues();
        let (lo, sum) = (eig.min(), eig.sum());
        // Principal moments of a real body are positive and obey the triangle inequality
        // (each at most the sum of the other two).
        if lo <= 0.0 || eig.iter().any(|&e| e > sum - e + 1e-12 * sum) {
            return Err(bad(format!(
                "inertia is not that of a physical body (principal moments {:.3e}, {:.3e}, \
                 {:.3e} must be positive and each at most the sum of the others)",
                eig[0], eig[1], eig[2]
            )));
        }
    }
    Ok(tensor)
}

/// The URDF-to-body-frame change: a half turn about x (y left -> right, z up -> down).
fn flu_to_frd() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}

fn merge(robot: &urdf_rs::Robot, path: &Path) -> Result<HelicopterBody, BodyError> {
    if robot.links.is_empty() {
        return Err(BodyError::NoLinks {
            path: path.to_owned(),
        });
    }
    let poses = link_poses(robot, path)?;

    // Each link's mass, centre of mass and inertia about that centre, in the root frame.
    let mut parts = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        let tensor = check_inertial(link, path)?;
        let frame = poses[&link.name] * isometry(&link.inertial.origin);
        let r = frame.rotation.to_rotation_matrix();
        parts.push((
            link.inertial.mass.value,
            frame.translation.vector,
            r.matrix() * tensor * r.matrix().transpose(),
        ));
    }
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    if mass.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(BodyError::Inertial {
            path: path.to_owned(),
            link: robot.links[0].name.clone(),
            message: "the links' masses sum to zero: a flying body needs mass".into(),
        });
    }
    let com = parts.iter().map(|(m, c, _)| c * *m).sum::<Vector3<f64>>() / mass;
    let inertia_root: Matrix3<f64> = parts
        .iter()
        .map(|(m, c, i)| {
            let d = c - com;
            i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
        .sum();
    let to_body = flu_to_frd();
    let rb = to_body.to_rotation_matrix();
    let inertia_body = rb.matrix() * inertia_root * rb.matrix().transpose();

    let mut shapes = Vec::new();
    let mut warnings = Vec::new();
    for link in &robot.links {
        for collision in &link.collision {
            let Some((shape, shape_frame)) = shape_of(&collision.geometry) else {
                warnings.push(format!(
                    "link `{}`: collision geometry {:?} is not supported and is left out \
                     (mass and inertia still come from <inertial>)",
                    link.name, collision.geometry
                ));
                continue;
            };
            let in_root = poses[&link.name] * isometry(&collision.origin) * shape_frame;
            let translation = to_body * Point3::from(in_root.translation.vector - com);
            let rotation = to_body * in_root.rotation;
            shapes.push((shape, to_rapier_pose(translation.coords, rotation)));
        }
    }
    Ok(HelicopterBody {
        name: robot.name.clone(),
        mass_kg: mass,
        inertia_kg_m2: inertia_body,
        shapes,
        warnings,
    })
}

/// A collision geometry as a parry shape, and the shape's frame within the URDF geometry
/// frame (rapier's cylinders stand along y, URDF's along z).
fn shape_of(geometry: &urdf_rs::Geometry) -> Option<(SharedShape, Isometry3<f64>)> {
    use urdf_rs::Geometry::*;
    let upright = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    match *geometry {
        Box { ref size } => {
            let [x, y, z] = size.0;
            Some((
                SharedShape::cuboid(x as f32 / 2.0, y as f32 / 2.0, z as f32 / 2.0),
                Isometry3::identity(),
            ))
        }
        Cylinder { radius, length } => Some((
            SharedShape::cylinder(length as f32 / 2.0, radius as f32),
            Isometry3::from_parts(Translation3::identity(), upright),
        )),
        Capsule { radius, length } => Some((
            SharedShape::capsule_z(length as f32 / 2.0, radius as f32),
            Isometry3::identity(),
        )),
        Sphere { radius } => Some((SharedShape::ball(radius as f32), Isometry3::identity())),
        Mesh { .. } => None,
    }
}

fn to_rapier_pose(t: Vector3<f64>, r: UnitQuaternion<f64>) -> Pose {
    let q = r.into_inner();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_airframe_merges_to_documented_totals() {
        let body = HelicopterBody::bundled();
        assert!((body.mass_kg - 5.0).abs() < 1e-9);
        assert_eq!(body.shapes.len(), 4);
        assert!(body.warnings.is_empty());
        let i = body.inertia_kg_m2;
        // Symmetric, positive definite, and the rotor disc dominates yaw inertia.
        assert!((i - i.transpose()).norm() < 1e-12);
        assert!(i.symmetric_eigenvalues().min() > 0.0);
        assert!(i[(2, 2)] > i[(0, 0)]);
    }

    #[test]
    fn parallel_axis_theorem_on_two_point_masses() {
        // Two 1 kg links, each a tiny sphere, 1 m apart along y (URDF left): about their
        // common centre, roll and yaw inertia are 2 * 1 * 0.5^2 = 0.5, pitch ~0.
        let urdf = r#"<robot name="dumbbell">
          <link name="a"><inertial><mass value="1"/>
            <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>
          <link name="b"><inertial><mass value="1"/>
            <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>
          <joint name="j" type="fixed"><parent link="a"/><child link="b"/>
            <origin xyz="0 1 0" rpy="0 0 0"/></joint></robot>"#;
        let body = HelicopterBody::from_str(urdf, Path::new("dumbbell.urdf")).unwrap();
        let i = body.inertia_kg_m2;
        assert!((i[(0, 0)] - 0.5).abs() < 1e-5, "{i}");
        assert!((i[(2, 2)] - 0.5).abs() < 1e-5, "{i}");
        assert!(i[(1, 1)] < 1e-5);
    }

    #[test]
    fn refuses_moving_joints_and_impossible_inertia() {
        let moving = BUNDLED_URDF.replace(
            r#"name="fuselage_to_rotor" type="fixed""#,
            r#"name="fuselage_to_rotor" type="continuous""#,
        );
        let err = HelicopterBody::from_str(&moving, Path::new("h.urdf")).unwrap_err();
        assert!(err.to_string().contains("fuselage_to_rotor"), "{err}");

        let bad = BUNDLED_URDF.replace(r#"izz="0.243000""#, r#"izz="5.0""#);
        let err = HelicopterBody::from_str(&bad, Path::new("h.urdf")).unwrap_err();
        assert!(err.to_string().contains("rotor_disc"), "{err}");

        let err = HelicopterBody::from_str("<robot name=\"x\"></robot>", Path::new("e.urdf"))
            .unwrap_err();
        assert!(matches!(err, BodyError::NoLinks { .. }), "{err}");
    }
}
