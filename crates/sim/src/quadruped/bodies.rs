//! Which URDF links each of the 13 simulated bodies lumps, their mass, and their shapes as a
//! viewer draws them.

use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::MassProperties;

use crate::urdf::{Legs, RobotModel};

/// One simulated body as a viewer draws it: the URDF collision shapes of the links it lumps.
#[derive(Clone)]
pub struct BodyShapes {
    /// The URDF link that starts the body (the base link, or the child of a leg joint).
    pub name: String,
    /// Shapes in the body frame; contact is simulated only for the base's and the feet's.
    pub shapes: Vec<(rapier3d::geometry::SharedShape, Pose)>,
}

/// The display shapes of the 13 simulated bodies, in [`Handles::bodies`] order.
pub(crate) fn body_shapes(model: &RobotModel, legs: &Legs) -> Vec<BodyShapes> {
    let (group, pose) = sim_groups(model, legs);
    // An absent slot (a leg without abduction) has no body of its own: it is drawn as
    // nothing, named after the base it sits on.
    let mut out: Vec<BodyShapes> = (0..13)
        .map(|g| {
            let slot = (g > 0).then(|| legs.legs[(g - 1) / 3].joints[(g - 1) % 3]);
            let link = match slot.flatten() {
                Some(j) => model.joints[j].child,
                None => model.root,
            };
            BodyShapes {
                name: model.links[link].name.clone(),
                shapes: Vec::new(),
            }
        })
        .collect();
    for (l, link) in model.links.iter().enumerate() {
        for s in &link.shapes {
            let (shape, extra) = crate::urdf::shared_shape(&s.geometry);
            out[group[l]].shapes.push((shape, pose[l] * s.pose * extra));
        }
    }
    // A leg body with no shape of its own (a servo housing left out of the URDF's collision
    // model) is drawn as a thin bone to the next joint, or to the foot.
    for (l, leg) in legs.legs.iter().enumerate() {
        for k in 0..3 {
            let body = &mut out[1 + 3 * l + k];
            if !body.shapes.is_empty() || leg.joints[k].is_none() {
                continue;
            }
            let end = if let Some(next) = leg.joints.get(k + 1).copied().flatten() {
                let next = &model.joints[next];
                (pose[next.parent] * next.origin).translation
            } else {
                leg.chain.foot
            };
            let radius = 0.5 * leg.foot_radius.max(0.002);
            body.shapes.push((
                rapier3d::geometry::SharedShape::capsule(Vector::ZERO, end, radius),
                Pose::IDENTITY,
            ));
        }
    }
    out
}

/// Per-link group membership: the sim body (0 = base, 1 + 3 * leg + k) and pose in its frame;
/// an absent slot's group has no member.
pub(super) fn sim_groups(model: &RobotModel, legs: &Legs) -> (Vec<usize>, Vec<Pose>) {
    let n = model.links.len();
    let mut group = vec![0usize; n];
    let mut pose = vec![Pose::IDENTITY; n];
    let mut starts = vec![None; model.joints.len()];
    for (l, leg) in legs.legs.iter().enumerate() {
        for (k, j) in leg.joints.iter().enumerate() {
            if let Some(j) = j {
                starts[*j] = Some(1 + 3 * l + k);
            }
        }
    }
    let mut stack = vec![model.root];
    while let Some(link) = stack.pop() {
        for j in model.child_joints(link) {
            let joint = &model.joints[j];
            let c = joint.child;
            match starts[j] {
                Some(g) => {
                    group[c] = g;
                    pose[c] = Pose::IDENTITY;
                }
                None => {
                    group[c] = group[link];
                    pose[c] = pose[link] * joint.origin;
                }
            }
            stack.push(c);
        }
    }
    (group, pose)
}

pub(super) fn mass_of(model: &RobotModel, links: &[(usize, Pose)]) -> MassProperties {
    let mut total = MassProperties::default();
    for (l, pose) in links {
        if let Some(i) = model.links[*l].inertial {
            total +=
                MassProperties::with_inertia_matrix(i.com, i.mass, i.inertia).transform_by(pose);
        }
    }
    total
}
