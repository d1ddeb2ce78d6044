//! URDF model + legs -> a rapier multibody template (built once per env, cloned per reset).
//!
//! The simulated robot has 13 bodies: the base, which lumps every link not moved by a leg
//! joint (head, tail, sensors: their joints are held at 0), and three bodies per leg, each
//! lumping its fixed descendants (the foot). Contact shapes are the base's primitives and one
//! sphere per foot only; leg segments do not touch the ground (perf-notes.md: colliders only
//! on torso and feet, leg masses kept as mass properties).

use rapier3d::dynamics::{
    GenericJointBuilder, ImpulseJointSet, JointAxesMask, JointAxis, MotorModel,
    MultibodyJointHandle, MultibodyJointSet, RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
};
use rapier3d::geometry::{ColliderBuilder, ColliderHandle, ColliderSet};
use rapier3d::math::{Pose, Real, Vector};
use rapier3d::prelude::MassProperties;

use super::config::{Gain, QuadrupedConfig};
use crate::urdf::{Geometry, Leg, Legs, RobotModel, UrdfError};

/// The servo of one leg joint, after URDF values and config overrides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Servo {
    /// Torque limit at rest, N m.
    pub effort: Real,
    /// No-load speed: available torque reaches zero here, rad/s.
    pub velocity: Real,
    /// Viscous joint damping, N m s/rad.
    pub damping: Real,
    /// Position limits, rad.
    pub limits: [Real; 2],
    /// PD position gain, N m/rad.
    pub kp: Real,
    /// PD velocity gain, N m s/rad.
    pub kd: Real,
}

impl Servo {
    /// `q` moved into the position limits (NaN stays NaN).
    pub fn clamp(&self, q: Real) -> Real {
        // max/min, not clamp: never panics, whatever the limits.
        q.max(self.limits[0]).min(self.limits[1])
    }
}

/// The joint error at which an `auto` position gain asks for the servo's whole effort, rad.
pub const AUTO_KP_ERROR_RAD: Real = 0.1;

/// The rapier sets of one robot (no ground), cloneable.
#[derive(Clone)]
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
    /// Joint handle of each leg joint, in leg order (leg-major).
    pub joints: [MultibodyJointHandle; 12],
    /// The lower-leg body of each leg.
    pub shins: [RigidBodyHandle; 4],
    /// The foot sphere of each leg.
    pub feet: [ColliderHandle; 4],
    /// The foot point in the shin body frame.
    pub foot_local: [Vector; 4],
    /// Every simulated body: the base, then three per leg (leg-major, body outwards).
    pub bodies: [RigidBodyHandle; 13],
}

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
    let mut out: Vec<BodyShapes> = (0..13)
        .map(|g| BodyShapes {
            name: if g == 0 {
                model.links[model.root].name.clone()
            } else {
                let (l, k) = ((g - 1) / 3, (g - 1) % 3);
                model.links[model.joints[legs.legs[l].joints[k]].child]
                    .name
                    .clone()
            },
            shapes: Vec::new(),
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
            if !body.shapes.is_empty() {
                continue;
            }
            let end = if k < 2 {
                let next = &model.joints[leg.joints[k + 1]];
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

/// Per-link group membership: the sim body (0 = base, 1 + 3 * leg + k) and pose in its frame.
fn sim_groups(model: &RobotModel, legs: &Legs) -> (Vec<usize>, Vec<Pose>) {
    let n = model.links.len();
    let mut group = vec![0usize; n];
    let mut pose = vec![Pose::IDENTITY; n];
    let mut starts = vec![None; model.joints.len()];
    for (l, leg) in legs.legs.iter().enumerate() {
        for (k, j) in leg.joints.iter().enumerate() {
            starts[*j] = Some(1 + 3 * l + k);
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

/// The 12 leg servos: the URDF's values, or the config's overrides, with placeholders
/// replaced when `servo.replace_placeholders` is set (the default).
///
/// A placeholder is a value no walking robot's servo has: an effort of zero or over 100 times
/// the torque that holding the whole robot on one straight leg needs, a speed under 1 rad/s,
/// or damping that would absorb the whole torque below the speed limit. Its stand-in is the
/// Aibo-class servo of `assets/aibo.urdf` (1.2 N m, 6 rad/s, 0.02 N m s/rad) scaled to the
/// robot: torque with weight x leg length, speed with 1 / sqrt(leg length) (equal Froude
/// number), damping as a tenth of torque / speed.
pub(crate) fn servos(
    model: &RobotModel,
    legs: &Legs,
    config: &QuadrupedConfig,
    warnings: &mut Vec<String>,
) -> Result<[Servo; 12], UrdfError> {
    let stand_in = StandIn::for_robot(model, legs);
    let inertias = leg_inertias(model, legs, config.armature);
    let mut out = [Servo {
        effort: 0.0,
        velocity: 0.0,
        damping: 0.0,
        limits: [0.0; 2],
        kp: 0.0,
        kd: 0.0,
    }; 12];
    for (l, leg) in legs.legs.iter().enumerate() {
        for k in 0..3 {
            let j = &model.joints[leg.joints[k]];
            let effort = effort_of(j, config, &stand_in, model, warnings)?;
            let velocity = velocity_of(j, config, &stand_in, model, warnings)?;
            let damping = damping_of(j, config, effort, velocity, warnings);
            let (kp, kd) = gains(config, effort, inertias[3 * l + k]);
            out[3 * l + k] = Servo {
                effort,
                velocity,
                damping,
                limits: leg.chain.limits[k],
                kp,
                kd,
            };
        }
    }
    Ok(out)
}

/// The Aibo-class servo scaled to a robot: what stands in for placeholder values.
struct StandIn {
    effort: Real,
    velocity: Real,
    /// The largest plausible effort: 100 times holding the robot on one straight leg.
    max_effort: Real,
}

impl StandIn {
    fn for_robot(model: &RobotModel, legs: &Legs) -> Self {
        let mass = model.mass();
        let leg_len = legs.leg_length();
        Self {
            effort: 1.2 * (mass * leg_len) / (1.51 * 0.1301),
            velocity: 6.0 * (0.1301 / leg_len.max(0.01)).sqrt(),
            max_effort: 100.0 * mass * 9.81 * leg_len,
        }
    }
}

/// A leg joint's torque limit: the override, the URDF's, or the stand-in for a placeholder.
fn effort_of(
    j: &crate::urdf::Joint,
    config: &QuadrupedConfig,
    stand_in: &StandIn,
    model: &RobotModel,
    warnings: &mut Vec<String>,
) -> Result<Real, UrdfError> {
    if let Some(v) = config.servo.effort_nm {
        return Ok(v);
    }
    let effort = j.effort;
    if !(effort.is_nan() || effort <= 0.0 || effort > stand_in.max_effort) {
        return Ok(effort);
    }
    let el = format!("joint \"{}\" > limit", j.name);
    if !config.servo.replace_placeholders {
        return Err(UrdfError::Unusable {
            file: model.source.clone(),
            message: format!(
                "{el}: effort {effort} N m is not a servo's torque limit; set servo.effort_nm or servo.replace_placeholders"
            ),
        });
    }
    warnings.push(format!(
        "{el}: effort {effort} N m looks like a placeholder; {:.3} N m (an Aibo-class servo scaled to this robot) stands in",
        stand_in.effort
    ));
    Ok(stand_in.effort)
}

/// A leg joint's no-load speed: the override, the URDF's, or the stand-in for a placeholder.
fn velocity_of(
    j: &crate::urdf::Joint,
    config: &QuadrupedConfig,
    stand_in: &StandIn,
    model: &RobotModel,
    warnings: &mut Vec<String>,
) -> Result<Real, UrdfError> {
    if let Some(v) = config.servo.velocity_rad_s {
        return Ok(v);
    }
    let velocity = j.velocity;
    if !(velocity.is_nan() || velocity < 1.0) {
        return Ok(velocity);
    }
    let el = format!("joint \"{}\" > limit", j.name);
    if !config.servo.replace_placeholders && config.servo.enabled {
        return Err(UrdfError::Unusable {
            file: model.source.clone(),
            message: format!(
                "{el}: velocity {velocity} rad/s is too slow to walk; set servo.velocity_rad_s or servo.replace_placeholders"
            ),
        });
    }
    if !config.servo.replace_placeholders {
        return Ok(velocity);
    }
    warnings.push(format!(
        "{el}: velocity {velocity} rad/s looks like a placeholder; {:.2} rad/s stands in",
        stand_in.velocity
    ));
    Ok(stand_in.velocity)
}

/// A leg joint's viscous damping: the override, the URDF's, or a tenth of torque / speed
/// where the URDF's would absorb the whole torque below the speed limit.
fn damping_of(
    j: &crate::urdf::Joint,
    config: &QuadrupedConfig,
    effort: Real,
    velocity: Real,
    warnings: &mut Vec<String>,
) -> Real {
    if let Some(v) = config.servo.damping_nms {
        return v;
    }
    let damping = j.damping;
    if damping * velocity <= effort {
        return damping;
    }
    let stand_in = 0.1 * effort / velocity;
    let what = format!(
        "joint \"{}\" > dynamics: damping {damping} N m s/rad absorbs the whole torque below the speed limit",
        j.name
    );
    if config.servo.replace_placeholders {
        warnings.push(format!("{what}; {stand_in:.4} stands in"));
        stand_in
    } else {
        warnings.push(format!(
            "{what}; a placeholder? (servo.damping_nms overrides it)"
        ));
        damping
    }
}

/// A joint's PD gains: the config's, or derived from its servo's `effort` and the leg's
/// `inertia` about it (armature included).
fn gains(config: &QuadrupedConfig, effort: Real, inertia: Real) -> (Real, Real) {
    let kp = match config.kp {
        Gain::Value(v) => v,
        Gain::Auto => effort / AUTO_KP_ERROR_RAD,
    };
    let kd = match config.kd {
        Gain::Value(v) => v,
        Gain::Auto => 2.0 * (kp * inertia).sqrt(),
    };
    (kp, kd)
}

/// Each leg joint's inertia about its own axis at q = 0, kg m^2: the bodies it moves (its
/// own and the ones further out) plus the rotor `armature`.
fn leg_inertias(model: &RobotModel, legs: &Legs, armature: Real) -> [Real; 12] {
    let (group, pose) = sim_groups(model, legs);
    let members = |g: usize| -> Vec<(usize, Pose)> {
        (0..model.links.len())
            .filter(|l| group[*l] == g)
            .map(|l| (l, pose[l]))
            .collect()
    };
    let mut out = [armature; 12];
    for (l, leg) in legs.legs.iter().enumerate() {
        // The three bodies' poses and mass properties in the base frame at q = 0.
        let mut frames = [Pose::IDENTITY; 3];
        let mut bodies = Vec::with_capacity(3);
        let mut parent_pose = Pose::IDENTITY;
        for (k, frame) in frames.iter_mut().enumerate() {
            let j = &model.joints[leg.joints[k]];
            *frame = parent_pose * pose[j.parent] * j.origin;
            bodies.push(mass_of(model, &members(1 + 3 * l + k)).transform_by(frame));
            parent_pose = *frame;
        }
        for (k, frame) in frames.iter().enumerate() {
            let axis = frame.rotation * model.joints[leg.joints[k]].axis;
            let pivot = frame.translation;
            for body in &bodies[k..] {
                let lever = (body.local_com - pivot).cross(axis);
                let spin = axis.dot(body.reconstruct_inertia_matrix() * axis);
                out[3 * l + k] += spin + body.mass() * lever.length_squared();
            }
        }
    }
    out
}

fn mass_of(model: &RobotModel, links: &[(usize, Pose)]) -> MassProperties {
    let mut total = MassProperties::default();
    for (l, pose) in links {
        if let Some(i) = model.links[*l].inertial {
            total +=
                MassProperties::with_inertia_matrix(i.com, i.mass, i.inertia).transform_by(pose);
        }
    }
    total
}

/// Build the robot's rapier sets at q = 0 with the base frame at the world origin.
pub(crate) fn build_sets(
    model: &RobotModel,
    legs: &Legs,
    servos: &[Servo; 12],
    config: &QuadrupedConfig,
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
    set_joint_damping(&mut sets.multibodies, &joints, servos, config.armature);
    let joints: [MultibodyJointHandle; 12] = joints.try_into().expect("12 leg joints");
    let feet: [ColliderHandle; 4] = feet.try_into().expect("4 feet");
    let mut all_bodies = [base; 13];
    all_bodies[1..].copy_from_slice(&leg_bodies);
    let handles = Handles {
        base,
        joints,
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
    /// multibody hinges from `base`: their joint handles and bodies, hip first.
    fn insert(
        &self,
        l: usize,
        leg: &Leg,
        members: &[Vec<(usize, Pose)>; 3],
        base: RigidBodyHandle,
        sets: &mut RobotSets,
        warnings: &mut Vec<String>,
    ) -> ([MultibodyJointHandle; 3], [RigidBodyHandle; 3]) {
        let mut parent = base;
        let mut parent_pose = Pose::IDENTITY;
        let mut handles = Vec::with_capacity(3);
        let mut bodies = [base; 3];
        for k in 0..3 {
            let j = &self.model.joints[leg.joints[k]];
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
            handles.push(handle);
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
    joints: &[MultibodyJointHandle],
    servos: &[Servo; 12],
    armature: Real,
) {
    if let Some((mb, _)) = multibodies.get_mut(joints[0]) {
        mb.damping_mut().fill(0.0);
        mb.set_self_contacts_enabled(false);
    }
    for (i, h) in joints.iter().enumerate() {
        if let Some((mb, link)) = multibodies.get_mut(*h) {
            let dof = mb.link(link).map(|l| l.assembly_id());
            if let Some(dof) = dof {
                mb.damping_mut()[dof] = servos[i].damping;
                mb.armature_mut()[dof] = armature;
            }
        }
    }
}
