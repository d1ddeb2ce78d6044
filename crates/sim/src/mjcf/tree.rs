//! The MJCF body tree as a URDF robot: one link per body, one joint per MJCF joint.
//!
//! A body's joints all act in its frame, each about its own anchor (`pos`), in the order
//! written. A URDF joint's child frame sits on the joint, so a body whose joints have anchors
//! gets its link frame on the last joint's anchor, and everything in it (geoms, inertial,
//! child bodies) is shifted by that anchor; a body with several joints is reached through a
//! chain of massless, shapeless links, one per joint but the last.

use std::collections::HashMap;
use std::path::Path;

use mjcf_rs::body::{Body, JointType};
use mjcf_rs::glam::{DQuat, DVec3, EulerRot};
use mjcf_rs::{Model, Pose as MPose};
use rapier3d_urdf::urdf_rs;

use super::geoms;
use crate::urdf::UrdfError;

/// What the file writes itself (mjcf-rs fills defaults in): `<option timestep>` where it is
/// given (the last one written), as written.
pub(super) struct Written {
    pub timestep: Option<String>,
}

impl Written {
    pub fn scan(text: &str) -> Self {
        let timestep = roxmltree::Document::parse(text).ok().and_then(|doc| {
            doc.descendants()
                .filter(|n| n.has_tag_name("option"))
                .filter_map(|n| n.attribute("timestep"))
                .next_back()
                .map(str::to_owned)
        });
        Written { timestep }
    }
}

/// The robot as URDF structures, with what the translation noticed.
pub(super) struct Translated {
    pub robot: urdf_rs::Robot,
    /// For each MJCF joint, by (body id, index in the body): the URDF joint's name.
    pub joint_of: HashMap<(usize, usize), String>,
    pub warnings: Vec<String>,
}

/// Translate `model`'s bodies; `base` is the file's directory (meshes are found from it).
pub(super) fn translate(file: &Path, base: &Path, model: &Model) -> Result<Translated, UrdfError> {
    let mut t = Translator {
        file,
        base,
        model,
        robot: urdf_rs::Robot {
            name: model.name.clone().unwrap_or_else(|| "mjcf".into()),
            links: Vec::new(),
            joints: Vec::new(),
            materials: Vec::new(),
        },
        names: body_names(model),
        anchor: vec![DVec3::ZERO; model.bodies.len()],
        joint_of: HashMap::new(),
        warnings: Vec::new(),
    };
    let roots: Vec<usize> = model
        .bodies_iter()
        .filter(|(_, e)| e.parent == Some(0))
        .map(|(id, _)| id)
        .collect();
    if roots.len() > 1 {
        let names: Vec<&str> = roots.iter().map(|r| t.names[*r].as_str()).collect();
        return Err(UrdfError::Invalid {
            file: file.to_path_buf(),
            element: "worldbody".into(),
            message: format!(
                "several bodies {names:?} hang from the world; expected one robot (a file \
                 with a single top-level body)"
            ),
        });
    }
    if !model.bodies[0].body.geoms.is_empty() {
        t.warnings.push(format!(
            "worldbody: {} geom(s) of the world (a floor, a scene) are left out; kestrel's \
             ground is its own terrain",
            model.bodies[0].body.geoms.len()
        ));
    }
    for (id, entry) in model.bodies_iter() {
        t.body(id, entry.parent.unwrap_or(0))?;
    }
    Ok(Translated {
        robot: t.robot,
        joint_of: t.joint_of,
        warnings: t.warnings,
    })
}

/// Every body's link name: its `name`, or `body<ID>` for an unnamed one.
fn body_names(model: &Model) -> Vec<String> {
    model
        .bodies
        .iter()
        .enumerate()
        .map(|(id, e)| e.body.name.clone().unwrap_or_else(|| format!("body{id}")))
        .collect()
}

pub(super) struct Translator<'a> {
    file: &'a Path,
    base: &'a Path,
    model: &'a Model,
    robot: urdf_rs::Robot,
    names: Vec<String>,
    /// Each body's link-frame origin in its body frame: the anchor of its last joint.
    anchor: Vec<DVec3>,
    joint_of: HashMap<(usize, usize), String>,
    warnings: Vec<String>,
}

impl Translator<'_> {
    /// Body `id` (child of `parent`, 0 for the world): its link and the joints to it.
    fn body(&mut self, id: usize, parent: usize) -> Result<(), UrdfError> {
        let body = &self.model.bodies[id].body;
        let name = self.names[id].clone();
        let moving: Vec<usize> = (0..body.joints.len())
            .filter(|&j| body.joints[j].type_ != JointType::Free)
            .collect();
        let free = body.joints.len() - moving.len();
        if parent == 0 {
            if moving.is_empty() && free == 0 {
                self.warnings.push(format!(
                    "body \"{name}\": welded to the world in the file; kestrel's robots have a \
                     floating base"
                ));
            } else if !moving.is_empty() {
                return Err(self.invalid(
                    format!("body \"{name}\""),
                    "the top-level body has hinge or slide joints to the world; expected a \
                     floating base (<freejoint/>) or none",
                ));
            }
        } else if free > 0 {
            return Err(self.invalid(
                format!("body \"{name}\" > freejoint"),
                "a free joint below the top-level body; expected one robot tree",
            ));
        }
        // The body's frame in its parent's link frame.
        let in_parent = shifted(&body.pose, self.anchor[parent]);
        let anchor = moving
            .last()
            .map_or(DVec3::ZERO, |&j| DVec3::from_array(body.joints[j].pos));
        self.anchor[id] = anchor;
        if parent != 0 {
            self.joints(id, parent, &in_parent, &moving)?;
        }
        let link = self.link(id, body, &name, anchor)?;
        self.robot.links.push(link);
        Ok(())
    }

    /// The joints from `parent`'s link to body `id`'s: a fixed one where the body has none,
    /// else one per joint through intermediate links.
    fn joints(
        &mut self,
        id: usize,
        parent: usize,
        in_parent: &MPose,
        moving: &[usize],
    ) -> Result<(), UrdfError> {
        let body = &self.model.bodies[id].body;
        let name = self.names[id].clone();
        if moving.is_empty() {
            self.robot.joints.push(fixed_joint(
                format!("{name}_weld"),
                &self.names[parent],
                &name,
                in_parent,
            ));
            return Ok(());
        }
        let mut from = self.names[parent].clone();
        let mut frame = *in_parent;
        for (k, &j) in moving.iter().enumerate() {
            let joint = &body.joints[j];
            let anchor = DVec3::from_array(joint.pos);
            let to = if k + 1 == moving.len() {
                name.clone()
            } else {
                let via = format!("{name}_joint{k}_frame");
                self.robot.links.push(empty_link(&via));
                via
            };
            let jname = joint
                .name
                .clone()
                .unwrap_or_else(|| format!("{name}_joint{j}"));
            let origin = frame * MPose::from_translation(anchor);
            self.robot
                .joints
                .push(self.moving_joint(joint, &jname, &from, &to, &origin)?);
            self.joint_of.insert((id, j), jname);
            // The next joint's anchor is in the body frame; express it from this one.
            frame = MPose::from_translation(-anchor);
            from = to;
        }
        Ok(())
    }

    fn moving_joint(
        &self,
        joint: &mjcf_rs::body::Joint,
        name: &str,
        parent: &str,
        child: &str,
        origin: &MPose,
    ) -> Result<urdf_rs::Joint, UrdfError> {
        let limited = joint
            .limited
            .resolve(self.model.compiler.autolimits, joint.range.is_some());
        let range = joint.range.filter(|_| limited);
        let joint_type = match (joint.type_, range) {
            (JointType::Hinge, Some(_)) => urdf_rs::JointType::Revolute,
            (JointType::Hinge, None) => urdf_rs::JointType::Continuous,
            (JointType::Slide, _) => urdf_rs::JointType::Prismatic,
            (JointType::Ball, _) => urdf_rs::JointType::Spherical,
            (JointType::Free, _) => urdf_rs::JointType::Floating,
        };
        if joint.stiffness != 0.0 {
            return Err(self.invalid(
                format!("joint \"{name}\""),
                format!(
                    "stiffness {} (a joint spring) is not simulated; expected 0",
                    joint.stiffness
                ),
            ));
        }
        let [lower, upper] = range.unwrap_or([0.0, 0.0]);
        Ok(urdf_rs::Joint {
            name: name.to_owned(),
            joint_type,
            origin: urdf_pose(origin),
            parent: urdf_rs::LinkName {
                link: parent.to_owned(),
            },
            child: urdf_rs::LinkName {
                link: child.to_owned(),
            },
            axis: urdf_rs::Axis {
                xyz: urdf_rs::Vec3(joint.axis),
            },
            limit: urdf_rs::JointLimit {
                lower,
                upper,
                // The servo's limits come from the joint's actuator, if any.
                effort: 0.0,
                velocity: 0.0,
            },
            calibration: None,
            dynamics: Some(urdf_rs::Dynamics {
                damping: joint.damping,
                friction: joint.frictionloss,
            }),
            mimic: None,
            safety_controller: None,
        })
    }

    /// Body `id`'s link: its collision geoms and mass, in the frame on its `anchor`.
    fn link(
        &mut self,
        id: usize,
        body: &Body,
        name: &str,
        anchor: DVec3,
    ) -> Result<urdf_rs::Link, UrdfError> {
        let to_link = MPose::from_translation(-anchor);
        let collision = geoms::collisions(self, id, body, name, &to_link)?;
        let inertial = geoms::inertial(self, body, name, &to_link)?;
        Ok(urdf_rs::Link {
            name: name.to_owned(),
            inertial,
            visual: Vec::new(),
            collision,
        })
    }

    pub(super) fn invalid(&self, element: String, message: impl Into<String>) -> UrdfError {
        UrdfError::Invalid {
            file: self.file.to_path_buf(),
            element,
            message: message.into(),
        }
    }

    pub(super) fn model(&self) -> &Model {
        self.model
    }

    pub(super) fn base(&self) -> &Path {
        self.base
    }

    pub(super) fn warn(&mut self, message: String) {
        self.warnings.push(message);
    }
}

/// `pose` (of a body in its parent body's frame) in the parent's link frame, whose origin is
/// at `parent_anchor` in the parent body's frame.
fn shifted(pose: &MPose, parent_anchor: DVec3) -> MPose {
    MPose::from_translation(-parent_anchor) * *pose
}

fn fixed_joint(name: String, parent: &str, child: &str, origin: &MPose) -> urdf_rs::Joint {
    urdf_rs::Joint {
        name,
        joint_type: urdf_rs::JointType::Fixed,
        origin: urdf_pose(origin),
        parent: urdf_rs::LinkName {
            link: parent.to_owned(),
        },
        child: urdf_rs::LinkName {
            link: child.to_owned(),
        },
        axis: urdf_rs::Axis::default(),
        limit: urdf_rs::JointLimit::default(),
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

fn empty_link(name: &str) -> urdf_rs::Link {
    urdf_rs::Link {
        name: name.to_owned(),
        inertial: urdf_rs::Inertial::default(),
        visual: Vec::new(),
        collision: Vec::new(),
    }
}

/// A pose as URDF `xyz` and `rpy` (fixed-axis roll, pitch, yaw).
pub(super) fn urdf_pose(pose: &MPose) -> urdf_rs::Pose {
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3(pose.translation.to_array()),
        rpy: urdf_rs::Vec3(rpy(pose.rotation)),
    }
}

/// URDF's roll, pitch, yaw of a rotation: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub(super) fn rpy(q: DQuat) -> [f64; 3] {
    let (yaw, pitch, roll) = q.normalize().to_euler(EulerRot::ZYX);
    [roll, pitch, yaw]
}
