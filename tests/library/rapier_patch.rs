//! kestrel's patch to rapier3d (vendor/rapier3d/PATCHES.md) changes how many operations a
//! multibody step costs, not what it computes: quadruped episodes, and multibodies with every
//! kind of joint, kinematic dofs and changing topology, give upstream rapier 0.36.1's results
//! to the bit.
//!
//! A quadruped case is a fixed 2 s episode; its digest folds every control step's observation
//! (torso pose and velocities, joint angles and speeds, foot contacts) bit by bit. The other
//! cases fold rapier's own state after every step, the mass matrix's LU factors and the body
//! Jacobians included. The expected digests
//! were recorded with upstream rapier 0.36.1 (the `[patch.crates-io]` entry removed from the
//! root Cargo.toml). When kestrel's own simulation changes, record them again that way
//! (PATCHES.md, "Re-recording the digests"): a mismatch prints the digest measured.

use kestrel_config::Validate;
use std::path::Path;

use kestrel::config::file::load;
use kestrel::tasks::GaitConfig;
use kestrel::tasks::gait::{GaitObjective, default_gait};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedObservation, QuadrupedRobot};
use kestrel_sim::terrain::TerrainConfig;
use kestrel_sim::{Observer, Step, run_episode};
use rapier3d::prelude::*;

/// FNV-1a over the bits of every observation.
pub(crate) struct Digest(pub(crate) u64);

impl Digest {
    fn add(&mut self, word: u32) {
        for byte in word.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

impl Observer<QuadrupedEnv> for Digest {
    fn on_step(&mut self, _: &QuadrupedEnv, _: &[f32; 12], step: &Step<QuadrupedObservation>) {
        let o = &step.observation;
        let reals = [
            &o.torso_position[..],
            &o.torso_orientation,
            &o.torso_linvel,
            &o.torso_angvel,
            &o.joint_positions,
            &o.joint_velocities,
        ];
        for x in reals.into_iter().flatten() {
            self.add(x.to_bits());
        }
        for contact in o.foot_contacts {
            self.add(u32::from(contact));
        }
    }
}

fn gait_config() -> GaitConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/gait.toml");
    load::<GaitConfig>(&path, &[])
        .expect("configs/gait.toml")
        .0
        .into_inner()
}

/// The digest of a 2 s episode of `urdf` (the bundled Aibo if `None`) trotting `params` (its
/// default gait if `None`) under configs/gait.toml's env on `terrain`.
fn episode_digest(urdf: Option<&str>, params: Option<[f64; 12]>, terrain: TerrainConfig) -> u64 {
    let gait = gait_config();
    let config = QuadrupedConfig {
        episode_s: 2.0,
        terrain,
        friction: [0.85, 0.85],
        ..gait.env
    }
    .validated()
    .expect("a valid env");
    let robot = match urdf {
        Some(file) => {
            QuadrupedRobot::load(Path::new(env!("CARGO_MANIFEST_DIR")).join(file), &config)
        }
        None => QuadrupedRobot::aibo(&config),
    }
    .expect("the robot loads");
    let objective = GaitObjective::new(robot, config, gait.policy, gait.objective);
    let params = params.map_or_else(|| default_gait(objective.robot()), Vec::from);
    let mut controller = objective.controller(&params).expect("a valid gait");
    let mut env = objective.env();
    env.set_initial_joints(controller.starting_posture());
    let mut digest = Digest(0xcbf2_9ce4_8422_2325);
    let episode = run_episode(&mut env, 7, &mut controller, &mut digest);
    assert!(!episode.outcome.fell, "{:?}", episode.outcome);
    digest.0
}

/// The gait `kestrel gait --config configs/gait.toml` learns (search seed 1).
const LEARNED_GAIT: [f64; 12] = [
    0.017943, 0.016447, -0.010698, 0.010224, -0.028431, 0.009318, 0.058713, -0.043140, 0.115109,
    0.094586, 0.160045, 0.628177,
];

#[test]
fn patched_rapier_steps_quadrupeds_to_upstream_bits() {
    let rough = TerrainConfig::Rough {
        amplitude_m: 0.01,
        cell_m: 0.05,
        size_m: 8.0,
    };
    let cases = [
        (
            "Aibo, default gait",
            None,
            None,
            TerrainConfig::Flat,
            0x466f_917d_b886_f409,
        ),
        (
            "Aibo, learned gait, rough ground",
            None,
            Some(LEARNED_GAIT),
            rough,
            0x55ca_b8df_42f5_307b,
        ),
        (
            "industrial quadruped, default gait",
            Some("assets/industrial_quadruped.urdf"),
            None,
            TerrainConfig::Flat,
            0x568a_24d7_2030_6067,
        ),
    ];
    let measured = cases.map(|(what, urdf, params, terrain, upstream)| {
        (what, episode_digest(urdf, params, terrain), upstream)
    });
    assert_upstream_bits(&measured);
}

/// Each case's (name, measured digest, upstream digest): every mismatch is listed with the
/// digest measured (the value to record, PATCHES.md).
pub(crate) fn assert_upstream_bits(cases: &[(&str, u64, u64)]) {
    let wrong: Vec<String> = cases
        .iter()
        .filter(|(_, measured, upstream)| measured != upstream)
        .map(|(what, measured, upstream)| {
            format!("{what}: {measured:#018x}, upstream {upstream:#018x}")
        })
        .collect();
    assert!(
        wrong.is_empty(),
        "not upstream rapier's bits:\n{}",
        wrong.join("\n")
    );
}

/// Folds the bits of a world into `digest`: every body's pose and velocity, and each
/// multibody's generalized accelerations and velocities, its mass matrix's LU factors, every
/// body Jacobian and, if `with_inverse_inertia`, the per-dof inverse inertia.
pub(crate) fn world_digest(world: &PhysicsWorld, digest: &mut Digest, with_inverse_inertia: bool) {
    let mut add = |xs: &mut dyn Iterator<Item = f32>| xs.for_each(|x| digest.add(x.to_bits()));
    for (_, body) in world.bodies.iter() {
        let (t, r, v, w) = (
            body.translation(),
            body.rotation(),
            body.linvel(),
            body.angvel(),
        );
        add(&mut [
            t.x, t.y, t.z, r.x, r.y, r.z, r.w, v.x, v.y, v.z, w.x, w.y, w.z,
        ]
        .into_iter());
    }
    for multibody in world.multibody_joints.multibodies() {
        add(&mut multibody.generalized_acceleration().iter().copied());
        add(&mut multibody.generalized_velocity().iter().copied());
        if multibody.ndofs() > 0 {
            let lu = multibody.inv_augmented_mass();
            add(&mut lu.l().iter().copied());
            add(&mut lu.u().iter().copied());
        }
        for link in 0..multibody.num_links() {
            add(&mut multibody.body_jacobian(link).iter().copied());
        }
        if with_inverse_inertia {
            let mut copy = multibody.clone();
            add(&mut copy.dof_inverse_inertia(&world.bodies).iter().copied());
        }
    }
}

/// A spinning box of half-size `half` (its density grows with its size).
pub(crate) fn spinning_box(world: &mut PhysicsWorld, at: [f32; 3], half: f32) -> RigidBodyHandle {
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(at[0], at[1], at[2]))
        .angvel(Vector::new(0.3, -0.7, 0.5));
    let shape = ColliderBuilder::cuboid(half, half * 0.7, half * 1.3).density(1.0 + half);
    world.insert(body, shape).0
}

pub(crate) fn with_ground() -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, -0.5, 0.0)),
        ColliderBuilder::cuboid(50.0, 0.5, 50.0),
    );
    world
}

/// `y`-axis offsets for a joint between a parent above and a child below.
pub(crate) fn hanging<J: Into<GenericJoint>>(
    joint: J,
    parent_y: f32,
    child_y: f32,
) -> GenericJoint {
    let mut joint = joint.into();
    joint.set_local_anchor1(Vector::new(0.0, parent_y, 0.0));
    joint.set_local_anchor2(Vector::new(0.0, child_y, 0.0));
    joint
}

/// A free base with three branches: revolute (motor and limit on one dof), fixed (0 dofs),
/// spherical and prismatic joints; a spherical and a revolute; a generic 4-dof joint, then a
/// revolute that is kinematic if `kinematic` (then without motors or limits anywhere, which
/// rapier cannot solve beside a kinematic dof), then a motorised revolute. The first branch's
/// dofs carry friction, damping and armature, and a coupling ties two branches. 240 steps.
// Test code is exempt from the 80-line rule: one tree, built branch by branch.
#[allow(clippy::too_many_lines)]
fn branching_tree_digest(kinematic: bool) -> u64 {
    let constrained = !kinematic;
    let plain = |joint: GenericJoint| {
        let mut joint = joint;
        if !constrained {
            joint.motor_axes = JointAxesMask::empty();
            joint.limit_axes = JointAxesMask::empty();
        }
        joint
    };
    let mut world = with_ground();
    let base = spinning_box(&mut world, [0.0, 1.5, 0.0], 0.4);
    let w = &mut world;
    let a1 = spinning_box(w, [0.5, 1.3, 0.3], 0.1);
    let hip = RevoluteJointBuilder::new(Vector::new(1.0, 0.0, 0.0))
        .local_anchor1(Vector::new(0.5, -0.1, 0.3))
        .local_anchor2(Vector::new(0.0, 0.2, 0.0))
        .motor_position(0.3, 50.0, 2.0)
        .limits([-0.5, 0.5]);
    let hip = w
        .insert_multibody_joint(base, a1, plain(hip.build().into()))
        .unwrap();
    let a2 = spinning_box(w, [0.5, 1.0, 0.3], 0.08);
    w.insert_multibody_joint(a1, a2, hanging(FixedJointBuilder::new(), -0.2, 0.1))
        .unwrap();
    let a3 = spinning_box(w, [0.5, 0.8, 0.3], 0.07);
    let ball = SphericalJointBuilder::new()
        .motor_position(JointAxis::AngX, 0.1, 10.0, 1.0)
        .limits(JointAxis::AngZ, [-0.2, 0.2]);
    w.insert_multibody_joint(a2, a3, plain(hanging(ball, -0.1, 0.1)))
        .unwrap();
    let a4 = spinning_box(w, [0.5, 0.6, 0.3], 0.05);
    let slider = PrismaticJointBuilder::new(Vector::new(0.0, 1.0, 0.0))
        .limits([-0.05, 0.05])
        .motor_position(0.0, 100.0, 5.0);
    w.insert_multibody_joint(a3, a4, plain(hanging(slider, -0.1, 0.1)))
        .unwrap();
    let b1 = spinning_box(w, [-0.5, 1.3, 0.3], 0.1);
    let shoulder = SphericalJointBuilder::new()
        .local_anchor1(Vector::new(-0.5, -0.1, 0.3))
        .local_anchor2(Vector::new(0.0, 0.2, 0.0))
        .motor_velocity(JointAxis::AngY, 0.5, 1.0)
        .limits(JointAxis::AngY, [-0.3, 0.3]);
    w.insert_multibody_joint(base, b1, plain(shoulder.build().into()))
        .unwrap();
    let b2 = spinning_box(w, [-0.5, 0.9, 0.3], 0.08);
    let elbow = RevoluteJointBuilder::new(Vector::new(0.0, 0.0, 1.0))
        .motor_position(-0.4, 30.0, 1.0)
        .limits([-0.6, 0.1]);
    let elbow = w
        .insert_multibody_joint(b1, b2, plain(hanging(elbow, -0.2, 0.2)))
        .unwrap();
    let c1 = spinning_box(w, [0.0, 1.3, -0.3], 0.1);
    let locked =
        JointAxesMask::LIN_X | JointAxesMask::LIN_Z | JointAxesMask::ANG_Y | JointAxesMask::ANG_Z;
    let generic = GenericJointBuilder::new(locked)
        .local_anchor1(Vector::new(0.0, -0.1, -0.3))
        .local_anchor2(Vector::new(0.0, 0.2, 0.0))
        .limits(JointAxis::LinY, [-0.02, 0.02])
        .motor_position(JointAxis::AngX, 0.0, 20.0, 1.0);
    w.insert_multibody_joint(base, c1, plain(generic.build()))
        .unwrap();
    let c2 = spinning_box(w, [0.0, 0.9, -0.3], 0.08);
    let knee = hanging(
        RevoluteJointBuilder::new(Vector::new(1.0, 0.0, 0.0)),
        -0.2,
        0.2,
    );
    if kinematic {
        w.multibody_joints
            .insert_kinematic(c1, c2, knee, true)
            .unwrap();
    } else {
        w.insert_multibody_joint(c1, c2, knee).unwrap();
    }
    let c3 = spinning_box(w, [0.0, 0.5, -0.3], 0.06);
    let ankle = RevoluteJointBuilder::new(Vector::new(0.0, 0.0, 1.0)).motor_velocity(1.0, 2.0);
    w.insert_multibody_joint(c2, c3, plain(hanging(ankle, -0.2, 0.2)))
        .unwrap();
    if constrained {
        couple_and_load(&mut world, hip, elbow);
    }
    let mut digest = Digest(0xcbf2_9ce4_8422_2325);
    for step in 0..240 {
        world.step();
        world_digest(&world, &mut digest, step % 60 == 0);
    }
    digest.0
}

/// Friction, damping and armature on some of the multibody's dofs, and a coupling between
/// the joints `a` and `b`.
fn couple_and_load(world: &mut PhysicsWorld, a: MultibodyJointHandle, b: MultibodyJointHandle) {
    let link_b = world.multibody_joints.get(b).unwrap().1;
    let (multibody, link_a) = world.multibody_joints.get_mut(a).unwrap();
    for k in 0..multibody.ndofs() {
        multibody.frictions_mut()[k] = if k % 3 == 1 { 0.02 } else { 0.0 };
        multibody.damping_mut()[k] = 0.01 * (k % 4) as f32;
        multibody.armature_mut()[k] = 0.001 * (k % 2) as f32;
    }
    multibody.add_dof_coupling(MultibodyDofCoupling {
        link1: link_a,
        dof1: 0,
        axis1: 3,
        link2: link_b,
        dof2: 0,
        axis2: 5,
        coeff: 0.5,
        offset: 0.0,
    });
}

/// A chain changing shape between steps: a 2-link spherical chain appended under the root,
/// a joint removed, the appended chain cut off again, a fixed joint added. 200 steps.
fn changing_topology_digest() -> u64 {
    let mut world = with_ground();
    let root = spinning_box(&mut world, [0.0, 2.0, 0.0], 0.3);
    let sideways = |axis: Vector, from: f32, to: f32| {
        RevoluteJointBuilder::new(axis)
            .local_anchor1(Vector::new(from, 0.0, 0.0))
            .local_anchor2(Vector::new(to, 0.0, 0.0))
    };
    let (mut last, mut chain) = (root, Vec::new());
    for i in 0..3 {
        let link = spinning_box(&mut world, [0.4 * (i + 1) as f32, 2.0, 0.0], 0.1);
        let joint = sideways(Vector::new(0.0, 0.0, 1.0), 0.2, -0.2);
        chain.push(world.insert_multibody_joint(last, link, joint).unwrap());
        last = link;
    }
    let s0 = spinning_box(&mut world, [-0.6, 2.0, 0.0], 0.1);
    let s1 = spinning_box(&mut world, [-1.0, 2.0, 0.0], 0.1);
    let ball = SphericalJointBuilder::new()
        .local_anchor1(Vector::new(-0.2, 0.0, 0.0))
        .local_anchor2(Vector::new(0.2, 0.0, 0.0));
    world.insert_multibody_joint(s0, s1, ball).unwrap();
    let mut digest = Digest(0xcbf2_9ce4_8422_2325);
    let mut appended = None;
    for step in 0..200 {
        match step {
            40 => {
                let joint = sideways(Vector::new(0.0, 1.0, 0.0), -0.3, 0.2);
                appended = world.insert_multibody_joint(root, s0, joint);
            }
            80 => world.remove_multibody_joint(chain[1]),
            120 => world.remove_multibody_joint(appended.expect("appended at step 40")),
            150 => {
                let weld = FixedJointBuilder::new()
                    .local_anchor1(Vector::new(0.2, 0.0, 0.0))
                    .local_anchor2(Vector::new(-0.2, 0.0, 0.0));
                world.insert_multibody_joint(last, s1, weld);
            }
            _ => {}
        }
        world.step();
        world_digest(&world, &mut digest, step % 50 == 0);
    }
    digest.0
}

#[test]
fn patched_rapier_steps_other_multibodies_to_upstream_bits() {
    let cases = [
        (
            "branching tree, every joint kind, motors, limits, friction, a coupling",
            branching_tree_digest(false),
            0xe496_e6b1_c00f_1bf2,
        ),
        (
            "branching tree with a kinematic joint",
            branching_tree_digest(true),
            0x5c29_dd07_bc28_d6b5,
        ),
        (
            "a chain changing shape",
            changing_topology_digest(),
            0xd785_6c29_d506_fb00,
        ),
    ];
    assert_upstream_bits(&cases);
}
