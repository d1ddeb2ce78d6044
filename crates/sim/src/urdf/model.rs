//! The loader's plain description of a robot: links, joints and shapes in f32, SI units,
//! with the tree checked. Everything downstream (leg discovery, the rapier build, the
//! report) reads this, never the raw urdf-rs structures.

use std::sync::Arc;

use rapier3d::glamx::EulerRot;
use rapier3d::math::{Matrix, Pose, Real, Rotation, Vector};
use rapier3d::parry::shape::ConvexPolyhedron;

/// A collision shape: a primitive, or the convex hull of a mesh. URDF cylinders and capsules
/// are along their local z axis.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A box with the given half extents.
    Box {
        /// Half extents along x, y, z.
        half_extents: Vector,
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius.
        radius: Real,
        /// Half of the length.
        half_length: Real,
    },
    /// A capsule along local z (cylinder part of `2 * half_length`).
    Capsule {
        /// Radius.
        radius: Real,
        /// Half of the cylinder part's length.
        half_length: Real,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: Real,
    },
    /// The convex hull of one mesh of a `<mesh>` file, scaled as the URDF says, in the
    /// file's own frame (shared: a mesh used by many links is held once).
    ConvexHull {
        /// The hull.
        hull: Arc<ConvexPolyhedron>,
    },
}

impl Geometry {
    /// Candidate extreme points of the shape in its own frame (used to find a foot tip
    /// and to size fallback shapes): centre, and the ends of each principal axis; a hull's
    /// vertices.
    pub fn extreme_points(&self) -> Vec<Vector> {
        let axes = |h: Vector| {
            vec![
                Vector::ZERO,
                Vector::new(h.x, 0.0, 0.0),
                Vector::new(-h.x, 0.0, 0.0),
                Vector::new(0.0, h.y, 0.0),
                Vector::new(0.0, -h.y, 0.0),
                Vector::new(0.0, 0.0, h.z),
                Vector::new(0.0, 0.0, -h.z),
            ]
        };
        match self {
            Geometry::Box { half_extents } => axes(*half_extents),
            Geometry::Cylinder {
                radius,
                half_length,
            } => axes(Vector::new(*radius, *radius, *half_length)),
            Geometry::Capsule {
                radius,
                half_length,
            } => axes(Vector::new(*radius, *radius, half_length + radius)),
            Geometry::Sphere { radius } => axes(Vector::splat(*radius)),
            Geometry::ConvexHull { hull } => hull.points().to_vec(),
        }
    }
}

/// A collision shape placed in its link's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// The primitive.
    pub geometry: Geometry,
    /// Its pose in the link frame.
    pub pose: Pose,
}

/// Mass properties of a link, in the link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass, kg (positive).
    pub mass: Real,
    /// Centre of mass in the link frame.
    pub com: Vector,
    /// Inertia tensor about the centre of mass, in the link frame's axes (kg m^2): a possible
    /// mass distribution's, positive definite unless the link is fixed into a rigid body whose
    /// merged inertia is (a point mass on a KDL root link, say).
    pub inertia: Matrix,
}

/// One link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// The URDF name.
    pub name: String,
    /// Mass properties; `None` where the URDF gives none (or all zeros): a massless frame.
    /// Also `None` for a zero mass written with an inertia, where the loader made the link
    /// massless (folded into its parent, or fixed into a body that has mass).
    pub inertial: Option<Inertial>,
    /// The collision shapes: primitives, and the convex hulls of the meshes that were found.
    pub shapes: Vec<Shape>,
    /// Number of `<collision>` meshes that were skipped (file missing, unreadable or flat).
    pub mesh_collisions: usize,
}

/// The URDF joint types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Hinge with limits.
    Revolute,
    /// Hinge without limits.
    Continuous,
    /// Slider.
    Prismatic,
    /// Rigid.
    Fixed,
    /// Six degrees of freedom.
    Floating,
    /// Planar.
    Planar,
    /// Ball joint.
    Spherical,
}

impl JointKind {
    /// A hinge that a servo can drive: what a leg is made of.
    pub fn is_actuated_hinge(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
}

/// One joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The URDF name.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// Index of the parent link in [`RobotModel::links`].
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Pose of the joint frame (and of the child link at q = 0) in the parent link frame.
    pub origin: Pose,
    /// Unit axis in the joint frame (zero for fixed and floating joints).
    pub axis: Vector,
    /// Position limits `[lower, upper]` for revolute and prismatic joints; `None` for the
    /// other kinds and where the URDF writes the limits as unlimited (+-1e16, as SDF does).
    pub limits: Option<[Real; 2]>,
    /// `<limit effort>`: the servo's torque (or force) limit.
    pub effort: Real,
    /// `<limit velocity>`: the servo's no-load speed.
    pub velocity: Real,
    /// `<dynamics damping>`, N m s/rad.
    pub damping: Real,
    /// `<dynamics friction>` (MJCF `frictionloss`): dry friction, N m.
    pub friction: Real,
    /// Rotor inertia the file gives the joint (MJCF `armature`), kg m^2; `None` (URDF has no
    /// such element): the config's `armature`.
    pub armature: Option<Real>,
    /// The file's position servo on the joint (an MJCF position actuator's `kp` and `kv`);
    /// `None`: the config's gains (by default derived from the robot).
    pub position_gains: Option<PositionGains>,
    /// The joint's angle in the file's standing posture (the MJCF `home` keyframe, else its
    /// first); `None` where the file gives none.
    pub home: Option<Real>,
}

/// A position servo's gains as the robot file writes them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionGains {
    /// Position gain, N m/rad.
    pub kp: Real,
    /// Velocity gain, N m s/rad.
    pub kd: Real,
}

/// A loaded, validated robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    /// The `<robot name>`.
    pub name: String,
    /// The file it came from (for messages).
    pub source: std::path::PathBuf,
    /// Links, in file order.
    pub links: Vec<Link>,
    /// Joints, in file order.
    pub joints: Vec<Joint>,
    /// The root link (the only link that is no joint's child).
    pub root: usize,
    /// What the loader noticed, fixed or fell back on.
    pub warnings: Vec<String>,
    /// The physics time step the file asks for (MJCF `<option timestep>`), s.
    pub timestep: Option<Real>,
    /// The format of the file it came from.
    pub format: crate::robot_file::RobotFormat,
}

impl RobotModel {
    /// Total mass, kg.
    pub fn mass(&self) -> Real {
        self.links
            .iter()
            .filter_map(|l| l.inertial.map(|i| i.mass))
            .sum()
    }

    /// Index of the joint whose child is `link`, if any.
    pub fn parent_joint(&self, link: usize) -> Option<usize> {
        self.joints.iter().position(|j| j.child == link)
    }

    /// Indices of the joints whose parent is `link`.
    pub fn child_joints(&self, link: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, j)| j.parent == link)
            .map(|(i, _)| i)
    }

    /// Find a link by name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Find a joint by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

/// URDF `xyz` + `rpy` (fixed-axis roll, pitch, yaw) to a pose.
pub(crate) fn pose_from(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(
        Vector::new(xyz[0] as Real, xyz[1] as Real, xyz[2] as Real),
        Rotation::from_euler(
            EulerRot::ZYX,
            rpy[2] as Real,
            rpy[1] as Real,
            rpy[0] as Real,
        ),
    )
}

/// The rigid groups the joints `joins` accepts make of a tree rooted at `root`: for each link,
/// the head link of its group (the root, or the child of a joint not accepted) and the link's
/// pose in the head's frame at q = 0. Links not reached from the root keep head `usize::MAX`.
pub(crate) fn groups_joined_by(
    joints: &[Joint],
    links: usize,
    root: usize,
    joins: impl Fn(&Joint) -> bool,
) -> (Vec<usize>, Vec<Pose>) {
    let mut head = vec![usize::MAX; links];
    let mut pose = vec![Pose::IDENTITY; links];
    head[root] = root;
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for joint in joints.iter().filter(|j| j.parent == l) {
            let c = joint.child;
            if joins(joint) {
                head[c] = head[l];
                pose[c] = pose[l] * joint.origin;
            } else {
                head[c] = c;
                pose[c] = Pose::IDENTITY;
            }
            stack.push(c);
        }
    }
    (head, pose)
}
