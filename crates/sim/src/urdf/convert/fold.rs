//! Massless, shapeless leaf links on hinges, folded into their parents.
//!
//! Why: descriptions carry motor rotors, encoders and the like as such links, sometimes with
//! the rotor's inertia but no mass. They touch nothing and move nothing, but on a hinge they
//! would look like one more actuated joint of the parent body (a leg would fork there) and
//! hand the simulation a massless body to move. Fixed to their parent they change nothing.
//! Links on other joint kinds are left as they are: nothing downstream trips on them.

use rapier3d::math::Vector;

use super::super::model::{Joint, JointKind};
use super::mass::WrittenMass;
use super::{Ctx, LinkDraft};

/// Make fixed every hinge whose child is a foldable link, with a warning each.
pub(super) fn fold_massless_leaves(ctx: &mut Ctx, links: &mut [LinkDraft], joints: &mut [Joint]) {
    for j in 0..joints.len() {
        let child = joints[j].child;
        if !joints[j].kind.is_actuated_hinge() || !is_foldable(&links[child], joints, child) {
            continue;
        }
        let dropped = match links[child].mass {
            WrittenMass::ZeroMass => " (its inertia, written without a mass, is dropped)",
            _ => "",
        };
        links[child].mass = WrittenMass::Massless;
        let joint = &mut joints[j];
        hold_fixed(joint);
        let parent = &links[joint.parent].name;
        let message = format!(
            "joint \"{}\": its child link \"{}\" has no mass, no collision geometry and no children; the joint is held fixed, the link folded into \"{parent}\"{dropped}",
            joint.name, links[child].name
        );
        ctx.warn_link(child, message);
    }
}

/// A leaf without mass and without any collision element (not even a mesh).
fn is_foldable(link: &LinkDraft, joints: &[Joint], index: usize) -> bool {
    let massless = matches!(link.mass, WrittenMass::Massless | WrittenMass::ZeroMass);
    let shapeless = link.shapes.is_empty() && link.mesh_collisions == 0;
    let leaf = joints.iter().all(|j| j.parent != index);
    massless && shapeless && leaf
}

/// Turn a joint into a fixed one, as if the URDF had said so.
fn hold_fixed(joint: &mut Joint) {
    joint.kind = JointKind::Fixed;
    joint.axis = Vector::ZERO;
    joint.limits = None;
    joint.effort = 0.0;
    joint.velocity = 0.0;
}
