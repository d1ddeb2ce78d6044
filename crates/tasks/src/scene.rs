//! A replayable 3D scene: bodies made of primitive shapes, and their poses over time.
//!
//! The scene is in a z-up display frame (x forward/north, y left/west, z up). Tasks convert
//! their own frames into it when they record.

use rapier3d::prelude::{Pose, SharedShape};
use serde::Serialize;

/// A shape of a body, in the body's frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Primitive {
    /// A box with half extents along its local axes.
    Box {
        /// Half extents, m.
        half: [f32; 3],
        /// Pose in the body frame: x, y, z, qw, qx, qy, qz.
        pose: [f32; 7],
    },
    /// A cylinder along its local y axis (rapier's convention).
    Cylinder {
        /// Radius, m.
        radius: f32,
        /// Half height, m.
        half_height: f32,
        /// Pose in the body frame.
        pose: [f32; 7],
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f32,
        /// Pose in the body frame.
        pose: [f32; 7],
    },
    /// A capsule between two points.
    Capsule {
        /// One end of the axis, body frame.
        a: [f32; 3],
        /// The other end.
        b: [f32; 3],
        /// Radius, m.
        radius: f32,
    },
}

/// A pose as x, y, z, qw, qx, qy, qz.
pub fn pose_array(pose: &Pose) -> [f32; 7] {
    let t = pose.translation;
    let q = pose.rotation;
    [t.x, t.y, t.z, q.w, q.x, q.y, q.z]
}

impl Primitive {
    /// The primitive for a parry shape at `pose`, or `None` for shapes a replay does not
    /// draw (meshes, height fields).
    pub fn from_shape(shape: &SharedShape, pose: &Pose) -> Option<Self> {
        let p = pose_array(pose);
        if let Some(c) = shape.as_cuboid() {
            let h = c.half_extents;
            return Some(Primitive::Box {
                half: [h.x, h.y, h.z],
                pose: p,
            });
        }
        if let Some(c) = shape.as_cylinder() {
            return Some(Primitive::Cylinder {
                radius: c.radius,
                half_height: c.half_height,
                pose: p,
            });
        }
        if let Some(b) = shape.as_ball() {
            return Some(Primitive::Sphere {
                radius: b.radius,
                pose: p,
            });
        }
        if let Some(c) = shape.as_capsule() {
            let (a, b) = (
                pose.transform_point(c.segment.a),
                pose.transform_point(c.segment.b),
            );
            return Some(Primitive::Capsule {
                a: [a.x, a.y, a.z],
                b: [b.x, b.y, b.z],
                radius: c.radius,
            });
        }
        None
    }
}

/// One body of the scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneBody {
    /// Name shown on hover.
    pub name: String,
    /// Its shapes.
    pub shapes: Vec<Primitive>,
    /// Fill colour, CSS.
    pub color: String,
}

/// The poses of every body at one instant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// Time, s.
    pub t: f64,
    /// One pose per body, in body order.
    pub poses: Vec<[f32; 7]>,
    /// A line of text shown with this frame.
    pub caption: String,
}

/// A whole replay.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scene {
    /// Title shown above the view.
    pub title: String,
    /// Height of the ground grid, m (display frame).
    pub ground_z: f32,
    /// Half width of the ground grid, m.
    pub ground_half_width: f32,
    /// Spacing of the ground grid's lines, m: about the robot's size, so its motion over
    /// the ground shows.
    pub grid_m: f32,
    /// The bodies.
    pub bodies: Vec<SceneBody>,
    /// The frames, in time order.
    pub frames: Vec<Frame>,
}
