//! URDF model + legs -> the robot's rapier sets (built once per env, then sealed in its world).
//!
//! The simulated robot has 13 bodies: the base, which lumps every link not moved by a leg
//! joint (head, tail, sensors: their joints are held at 0), and three bodies per leg, each
//! lumping its fixed descendants (the foot). A leg without abduction has two: its absent
//! slot gets no body and no joint (its place in [`Handles`] holds the base). Contact shapes
//! are the base's primitives and one sphere per foot only; leg segments do not touch the
//! ground (perf-notes.md: colliders only on torso and feet, leg masses kept as mass
//! properties).

use rapier3d::dynamics::{
    GenericJointBuilder, ImpulseJointSet, JointAxesMask, JointAxis, MotorModel,
    MultibodyJointHandle, MultibodyJointSet, RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
};
use rapier3d::geometry::{ColliderBuilder, ColliderHandle, ColliderSet};
use rapier3d::math::{Pose, Real, Vector};
use rapier3d::prelude::MassProperties;

use super::Servo;
use super::bodies::{mass_of, sim_groups};
use crate::urdf::{Geometry, Leg, Legs, RobotModel};

/// The rapier sets of one robot (no ground), as built: the env moves them into its world.
pub(crate) struct RobotSets {
    pub bodies: RigidBodySet,
    pub colliders: ColliderSet,
    pub multibodies: MultibodyJointSet,
    pub impulse_joints: ImpulseJointSet,
}

/// Where things are in the sets.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Handles {
    pub base: RigidBodyHandle,
    /// Joint handle of each leg joint slot, in leg order (leg-major); `None` for an absent
    /// slot (a leg without abduction).
    pub joints: [Option<MultibodyJointHandle>; 12],
    /// A joint of the robot's multibody: how the multibody is found in the set.
    pub multibody: MultibodyJointHandle,
    /// The lower-leg body of each leg.
    pub shins: [RigidBodyHandle; 4],
    /// The foot sphere of each leg.
    pub feet: [ColliderHandle; 4],
    /// The foot point in the shin body frame.
    pub foot_local: [Vector; 4],
    /// Every simulated body: the base, then three per leg (leg-major, body outwards); an
    /// absent slot holds its parent, the base.
    pub bodies: [RigidBodyHandle; 13],
}

/// Build the robot's rapier sets at q = 0 with the base frame at the world origin.
pub(crate) fn build_sets(
    model: &RobotModel,
    legs: &Legs,
    servos: &[Servo; 12],
    warnings: &mut Vec<String>,
) -> (RobotSets, Handles) {
    let (group, pose) = sim_groups(model, legs);
    let members = |g: usize| -> Vec<(usize, Pose)> {
        (0..model.links.len())
            .filter(|l| group[*l] == g)
            .map(|l| (l, pose[l]))
            .collect()
    };
    let mut sets = RobotSets {
        bodies: RigidBodySet::new(),
        colliders: ColliderSet::new(),
        multibodies: MultibodyJointSet::new(),
        impulse_joints: ImpulseJointSet::new(),
    };
    let base = insert_base(model, &members(0), legs, &mut sets, warnings);
    let mut joints = Vec::with_capacity(12);
    let mut leg_bodies = Vec::with_capacity(12);
    let mut shins = [base; 4];
    let mut feet = Vec::with_capacity(4);
    let mut foot_local = [Vector::ZERO; 4];
    for (l, leg) in legs.legs.iter().enumerate() {
        let chain = LegChainContext {
            model,
            pose: &pose,
            servos,
        };
        let leg_members: [Vec<(usize, Pose)>; 3] = std::array::from_fn(|k| members(1 + 3 * l + k));
        let (handles, bodies) = chain.insert(l, leg, &leg_members, base, &mut sets, warnings);
        joints.extend(handles);
        leg_bodies.extend(bodies);
        shins[l] = bodies[2];
        let foot = leg.chain.foot;
        feet.push(
            sets.colliders.insert_with_parent(
                ColliderBuilder::ball(leg.foot_radius)
                    .translation(foot)
                    .density(0.0)
                    .build(),
                bodies[2],
                &mut sets.bodies,
            ),
        );
        foot_local[l] = foot;
    }
    set_joint_damping(&mut sets.multibodies, &joints, servos);
    let joints: [Option<MultibodyJointHandle>; 12] = joints.try_into().expect("12 leg slots");
    let multibody = joints
        .iter()
        .flatten()
        .copied()
        .next()
        .expect("every leg has a hip pitch and a knee");
    let feet: [ColliderHandle; 4] = feet.try_into().expect("4 feet");
    let mut all_bodies = [base; 13];
    all_bodies[1..].copy_from_slice(&leg_bodies);
    let handles = Handles {
        base,
        joints,
        multibody,
        shins,
        feet,
        foot_local,
        bodies: all_bodies,
    };
    (sets, handles)
}

/// The base body with its collision shapes (those that could stand the robot on its belly
/// left out, a slab spanning the hips standing in if none is left).
fn insert_base(
    model: &RobotModel,
    base_members: &[(usize, Pose)],
    legs: &Legs,
    sets: &mut RobotSets,
    warnings: &mut Vec<String>,
) -> RigidBodyHandle {
    let base = sets.bodies.insert(
        RigidBodyBuilder::dynamic()
            .additional_mass_properties(mass_of(model, base_members))
            .can_sleep(false)
            .build(),
    );
    let up = legs.frame.up;
    let lowest_hip = legs
        .legs
        .iter()
        .map(|l| l.chain.hip().dot(up))
        .fold(Real::INFINITY, Real::min);
    let leg_len = legs.longest_leg();
    let mut base_shapes = 0;
    for (l, p) in base_members {
        for s in &model.links[*l].shapes {
            let (shape, extra) = crate::urdf::shared_shape(&s.geometry);
            let at = *p * s.pose;
            // A body shape reaching half a leg below the hips would stand the robot on its belly
            // (e.g. a body cylinder modelled along the wrong axis): leave it out.
            let lowest = s
                .geometry
                .extreme_points()
                .iter()
                .map(|e| at.transform_point(*e).dot(up))
                .fold(Real::INFINITY, Real::min);
            if lowest < lowest_hip - 0.5 * leg_len {
                warnings.push(format!(
                    "link \"{}\": a collision shape reaches {:.3} m below the hips; it is left out of the contact model",
                    model.links[*l].name,
                    lowest_hip - lowest
                ));
                continue;
            }
            sets.colliders.insert_with_parent(
                ColliderBuilder::new(shape)
                    .position(at * extra)
                    .density(0.0)
                    .build(),
                base,
                &mut sets.bodies,
            );
            base_shapes += 1;
        }
    }
    if base_shapes == 0 {
        insert_hip_slab(legs, base, sets);
        warnings.push(
            "the base has no usable primitive collision shape; a box spanning the hips stands in"
                .into(),
        );
    }
    base
}

/// A slab spanning the hips on the base, so that a fallen robot still lands on something.
fn insert_hip_slab(legs: &Legs, base: RigidBodyHandle, sets: &mut RobotSets) {
    let f = legs.frame;
    let centre = legs.hip_centre();
    let hips: Vec<Vector> = legs.legs.iter().map(|l| l.chain.hip()).collect();
    let half_len = hips
        .iter()
        .map(|h| (*h - centre).dot(f.forward).abs())
        .fold(0.0, Real::max);
    let half_wid = hips
        .iter()
        .map(|h| (*h - centre).dot(f.left).abs())
        .fold(0.0, Real::max);
    let g = Geometry::Box {
        half_extents: Vector::new(half_len.max(0.02), half_wid.max(0.02), 0.02),
    };
    let (shape, _) = crate::urdf::shared_shape(&g);
    let rot = rapier3d::math::Rotation::from_mat3(&rapier3d::math::Matrix::from_cols(
        f.forward, f.left, f.up,
    ));
    sets.colliders.insert_with_parent(
        ColliderBuilder::new(shape)
            .position(Pose::from_parts(centre, rot))
            .density(0.0)
            .build(),
        base,
        &mut sets.bodies,
    );
}

/// What inserting a leg's three bodies and joints reads.
struct LegChainContext<'a> {
    model: &'a RobotModel,
    /// Each link's pose in its simulated group's frame.
    pose: &'a [Pose],
    servos: &'a [Servo; 12],
}

impl LegChainContext<'_> {
    /// Leg `l`'s three bodies (the links of `members[k]` moving with joint k) on servo-driven
    /// multibody hinges from `base`: their joint handles and bodies, hip first. An absent slot
    /// gets neither: `None`, and its parent body.
    fn insert(
        &self,
        l: usize,
        leg: &Leg,
        members: &[Vec<(usize, Pose)>; 3],
        base: RigidBodyHandle,
        sets: &mut RobotSets,
        warnings: &mut Vec<String>,
    ) -> ([Option<MultibodyJointHandle>; 3], [RigidBodyHandle; 3]) {
        let mut parent = base;
        let mut parent_pose = Pose::IDENTITY;
        let mut handles = Vec::with_capacity(3);
        let mut bodies = [base; 3];
        for k in 0..3 {
            let Some(j) = leg.joints[k] else {
                handles.push(None);
                bodies[k] = parent;
                continue;
            };
            let j = &self.model.joints[j];
            let frame1 = self.pose[j.parent] * j.origin;
            let world = parent_pose * frame1;
            let mut mp = mass_of(self.model, &members[k]);
            if mp.mass() <= 0.0 {
                warnings.push(format!(
                    "link \"{}\" moves with joint \"{}\" but has no mass; given 1 g so the joint has inertia",
                    self.model.links[j.child].name, j.name
                ));
                let shapes = &self.model.links[j.child].shapes;
                let i = crate::urdf::inertial_from_shapes(shapes, 0.001, 0.01);
                mp = MassProperties::with_inertia_matrix(i.com, i.mass, i.inertia);
            }
            let body = sets.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(world)
                    .additional_mass_properties(mp)
                    .can_sleep(false)
                    .build(),
            );
            let basis =
                Pose::from_rotation(rapier3d::dynamics::GenericJoint::complete_ang_frame(j.axis));
            let servo = self.servos[3 * l + k];
            let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(frame1 * basis)
                .local_frame2(basis)
                .limits(JointAxis::AngX, servo.limits)
                .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                .motor_position(JointAxis::AngX, 0.0, servo.kp, servo.kd)
                .motor_max_force(JointAxis::AngX, servo.effort)
                .contacts_enabled(false)
                .build();
            let handle = sets
                .multibodies
                .insert(parent, body, joint, true)
                .expect("a tree of fresh bodies always forms a multibody");
            handles.push(Some(handle));
            bodies[k] = body;
            parent = body;
            parent_pose = world;
        }
        (handles.try_into().expect("3 joints"), bodies)
    }
}

/// Zero rapier's default damping of 0.1 on every free angular dof (the floating base's
/// included: a stabiliser the real robot does not have), then give each leg joint its
/// servo's damping and the rotor `armature`.
fn set_joint_damping(
    multibodies: &mut MultibodyJointSet,
    joints: &[Option<MultibodyJointHandle>],
    servos: &[Servo; 12],
) {
    if let Some((mb, _)) = joints
        .iter()
        .flatten()
        .next()
        .and_then(|h| multibodies.get_mut(*h))
    {
        mb.damping_mut().fill(0.0);
        mb.set_self_contacts_enabled(false);
    }
    for (i, h) in joints.iter().enumerate() {
        if let Some((mb, link)) = h.and_then(|h| multibodies.get_mut(h)) {
            let dof = mb.link(link).map(|l| l.assembly_id());
            if let Some(dof) = dof {
                mb.damping_mut()[dof] = servos[i].damping;
                mb.armature_mut()[dof] = servos[i].armature;
                // Dry friction: rapier's per-dof friction rows (MuJoCo's frictionloss); a zero
                // adds none.
                mb.frictions_mut()[dof] = servos[i].friction;
            }
        }
    }
}
