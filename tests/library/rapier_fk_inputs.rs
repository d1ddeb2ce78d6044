//! kestrel's patch skips the forward kinematics at the start of a step when nothing it reads
//! has changed since the last substep ran it (vendor/rapier3d/PATCHES.md). Whatever a user
//! changes between steps must still reach the step: a moved root body, displaced joints, a
//! joint's new frame, a body's new centre of mass. A world edited in each of those ways between
//! steps gives upstream rapier 0.36.1's bits (recorded as rapier_patch.rs's digests are), and
//! the edits matter (the unedited world's digest differs).

use super::rapier_patch::{
    Digest, assert_upstream_bits, hanging, spinning_box, with_ground, world_digest,
};
use rapier3d::prelude::*;

/// What a user does to the world between two steps.
#[derive(Clone, Copy, PartialEq)]
enum Edits {
    None,
    BetweenSteps,
}

/// A free base and a two-link leg on the ground, 160 steps; with `Edits::BetweenSteps` the root
/// is moved at step 30, the joints displaced at 60, a joint's anchor moved at 90 and a link's
/// centre of mass shifted at 120.
fn edited_world_digest(edits: Edits) -> u64 {
    let mut world = with_ground();
    let base = spinning_box(&mut world, [0.0, 0.8, 0.0], 0.3);
    let thigh = spinning_box(&mut world, [0.3, 0.6, 0.0], 0.08);
    let shin = spinning_box(&mut world, [0.3, 0.3, 0.0], 0.06);
    let hip = RevoluteJointBuilder::new(Vector::new(0.0, 0.0, 1.0))
        .local_anchor1(Vector::new(0.3, -0.1, 0.0))
        .local_anchor2(Vector::new(0.0, 0.15, 0.0))
        .motor_position(0.2, 40.0, 2.0);
    let hip = world
        .insert_multibody_joint(base, thigh, hip.build())
        .unwrap();
    let knee =
        RevoluteJointBuilder::new(Vector::new(0.0, 0.0, 1.0)).motor_position(-0.4, 20.0, 1.0);
    world
        .insert_multibody_joint(thigh, shin, hanging(knee, -0.15, 0.12))
        .unwrap();
    let mut digest = Digest(0xcbf2_9ce4_8422_2325);
    for step in 0..160 {
        if edits == Edits::BetweenSteps {
            edit(&mut world, step, base, thigh, hip);
        }
        world.step();
        world_digest(&world, &mut digest, false);
    }
    digest.0
}

fn edit(
    world: &mut PhysicsWorld,
    step: usize,
    base: RigidBodyHandle,
    thigh: RigidBodyHandle,
    hip: MultibodyJointHandle,
) {
    match step {
        30 => {
            let moved = Pose::from_translation(Vector::new(0.1, 0.9, -0.05))
                * Pose::from_rotation(Rotation::from_rotation_y(0.3));
            world.bodies[base].set_position(moved, true);
        }
        60 => {
            let (multibody, _) = world.multibody_joints.get_mut(hip).unwrap();
            let mut displacement = vec![0.0; multibody.ndofs()];
            let n = displacement.len();
            displacement[n - 2] = 0.15;
            displacement[n - 1] = -0.1;
            multibody.apply_displacements(&displacement);
        }
        90 => {
            let (multibody, link) = world.multibody_joints.get_mut(hip).unwrap();
            let joint = &mut multibody.link_mut(link).unwrap().joint.data;
            joint.set_local_anchor1(Vector::new(0.28, -0.12, 0.02));
        }
        120 => {
            let shifted =
                MassProperties::new(Vector::new(0.0, -0.05, 0.01), 0.2, Vector::splat(1e-3));
            world.bodies[thigh].set_additional_mass_properties(shifted, true);
        }
        _ => {}
    }
}

#[test]
fn a_step_sees_every_change_made_between_steps() {
    let (edited, unedited) = (
        edited_world_digest(Edits::BetweenSteps),
        edited_world_digest(Edits::None),
    );
    assert_upstream_bits(&[
        ("edited between steps", edited, 0xdfd6_a1e3_7f3b_39e7),
        ("not edited", unedited, 0x9f16_7b03_cd7d_bb74),
    ]);
    assert_ne!(
        edited, unedited,
        "the edits change nothing, so they check nothing"
    );
}
