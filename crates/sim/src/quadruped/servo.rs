//! The leg servos: each joint's torque limit, speed, damping and PD gains from the URDF and
//! the config (placeholders replaced), and how the env drives them every physics step.

use rapier3d::math::{Pose, Real};
use rapier3d::prelude::{JointAxis, MassProperties};

use super::QuadrupedEnv;
use super::bodies::{mass_of, sim_groups};
use super::config::{Gain, QuadrupedConfig};
use crate::urdf::{Legs, RobotModel, UrdfError};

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
    /// Rotor inertia (reflected armature) on the joint, kg m^2.
    pub armature: Real,
    /// Dry joint friction (URDF `<dynamics friction>`, MJCF `frictionloss`), N m.
    pub friction: Real,
}

impl Servo {
    /// The servo of an absent slot (a leg without abduction): no torque, no speed, held at
    /// 0. Nothing drives it; it keeps the 12 slots of the action.
    pub const ABSENT: Servo = Servo {
        effort: 0.0,
        velocity: 0.0,
        damping: 0.0,
        limits: [0.0; 2],
        kp: 0.0,
        kd: 0.0,
        armature: 0.0,
        friction: 0.0,
    };

    /// Whether this is an absent slot's servo ([`Self::ABSENT`]).
    pub fn is_absent(&self) -> bool {
        *self == Self::ABSENT
    }

    /// `q` moved into the position limits (NaN stays NaN).
    pub fn clamp(&self, q: Real) -> Real {
        // max/min, not clamp: never panics, whatever the limits.
        q.max(self.limits[0]).min(self.limits[1])
    }
}

/// The joint error at which an `auto` position gain asks for the servo's whole effort, rad.
pub const AUTO_KP_ERROR_RAD: Real = 0.1;

/// The 12 leg servos (an absent slot's [`Servo::ABSENT`]): the URDF's values, or the config's overrides, with placeholders
/// replaced when `servo.replace_placeholders` is set (the default).
///
/// A placeholder is a value no walking robot's servo has: an effort of zero or over 100 times
/// the torque that holding the whole robot on one straight leg needs, a speed under 1 rad/s,
/// or damping that would absorb the whole torque below the speed limit. Its stand-in has the
/// torque of the Aibo-class servo of `assets/aibo.urdf` (1.2 N m) scaled with weight x leg
/// length, the speed of [`STAND_IN_SPEED`] and damping of a tenth of torque / speed.
pub(crate) fn servos(
    model: &RobotModel,
    legs: &Legs,
    config: &QuadrupedConfig,
    warnings: &mut Vec<String>,
) -> Result<[Servo; 12], UrdfError> {
    let stand_in = StandIn::for_robot(model, legs);
    let armatures = legs.legs.each_ref().map(|leg| {
        leg.joints
            .map(|j| j.map_or(0.0, |j| armature_of(&model.joints[j], config)))
    });
    let inertias = leg_inertias(model, legs, armatures.as_flattened());
    let mut out = [Servo::ABSENT; 12];
    for (l, leg) in legs.legs.iter().enumerate() {
        for k in 0..3 {
            let Some(j) = leg.joints[k] else { continue };
            let j = &model.joints[j];
            let effort = servo_value(j, &stand_in.effort_rule(j, config), config, model, warnings)?;
            let velocity = servo_value(
                j,
                &stand_in.velocity_rule(j, config),
                config,
                model,
                warnings,
            )?;
            let damping = damping_of(j, config, effort, velocity, warnings);
            let (kp, kd) = gains(config, j, effort, inertias[3 * l + k]);
            out[3 * l + k] = Servo {
                effort,
                velocity,
                damping,
                limits: leg.chain.limits[k],
                kp,
                kd,
                armature: armatures[l][k],
                friction: dry_friction(j, model),
            };
        }
    }
    Ok(out)
}

/// A joint's simulated dry friction, N m: MJCF's `frictionloss`, which MuJoCo simulates as
/// written. A URDF's `<dynamics friction>` is not simulated: published files use it for
/// placeholders (the ERS-7's 10000 N m would lock every joint) as often as for measurements,
/// and the servo's damping already stands for the joint's losses.
fn dry_friction(j: &crate::urdf::Joint, model: &RobotModel) -> Real {
    match model.format {
        crate::robot_file::RobotFormat::Mjcf => j.friction,
        crate::robot_file::RobotFormat::Urdf => 0.0,
    }
}

/// A stand-in servo's no-load speed, in units of sqrt(g / leg length) (the same at equal
/// Froude number for every size of robot).
///
/// Why this value: it is the slowest of the real servos kestrel walks (in these units: the
/// industrial robot's 2.49-2.98, the Unitree A1's 4.29, the Go2's 3.31-6.35), where the Aibo's
/// 6 rad/s is 0.70. An Aibo-speed stand-in left the Pupper and the ERS-7 at Froude 0.064 and
/// 0.072, held by the target speed limit (half the no-load speed) on every joint. Torques
/// need no such choice: in units of weight x leg length the Aibo's (0.61) is among the real
/// servos' (0.34-0.66).
pub const STAND_IN_SPEED: Real = 2.5;

/// The fastest plausible no-load speed of a leg servo, in units of sqrt(g / leg length):
/// ten times the fastest real one kestrel walks (the Go2's 6.35). Faster is a placeholder
/// for "no limit" (Solo's files write 1000 rad/s beside an effort of 1000 N m); a file that
/// means no limit says so by writing none (MJCF: an infinite speed, kept).
pub const MAX_PLAUSIBLE_SPEED: Real = 63.5;

/// The Aibo-class servo's torque scaled to a robot, with a quadruped servo's speed: what
/// stands in for placeholder values, and the ranges outside which a file's value is one.
struct StandIn {
    effort: Real,
    velocity: Real,
    /// The largest plausible effort: 100 times holding the robot on one straight leg.
    max_effort: Real,
    /// The largest plausible finite speed ([`MAX_PLAUSIBLE_SPEED`]).
    max_velocity: Real,
}

impl StandIn {
    fn for_robot(model: &RobotModel, legs: &Legs) -> Self {
        let mass = model.mass();
        let leg_len = legs.leg_length();
        let speed_unit = (9.81 / leg_len.max(0.01)).sqrt();
        Self {
            effort: 1.2 * (mass * leg_len) / (1.51 * 0.1301),
            velocity: STAND_IN_SPEED * speed_unit,
            max_effort: 100.0 * mass * 9.81 * leg_len,
            max_velocity: MAX_PLAUSIBLE_SPEED * speed_unit,
        }
    }
}

/// One servo quantity as [`servo_value`] judges it.
struct Quantity {
    /// What it is, as the file names it ("effort", "velocity").
    name: &'static str,
    unit: &'static str,
    /// The config's override.
    set: Option<Real>,
    /// The file's value, and whether it is plausible.
    file: Real,
    plausible: bool,
    stand_in: Real,
    /// What a refusal tells the user to set.
    key: &'static str,
    /// Why a kept placeholder cannot run ("is not a servo's torque limit").
    unusable: &'static str,
    /// Whether a kept placeholder is refused (a speed is not, with the servo model off).
    refuse_kept: bool,
}

impl StandIn {
    /// How a leg joint's torque limit is judged: the override, the file's, or the stand-in
    /// for a placeholder.
    fn effort_rule(&self, j: &crate::urdf::Joint, config: &QuadrupedConfig) -> Quantity {
        let e = j.effort;
        Quantity {
            name: "effort",
            unit: "N m",
            set: config.servo.effort_nm,
            file: e,
            plausible: !(e.is_nan() || e <= 0.0 || e > self.max_effort),
            stand_in: self.effort,
            key: "servo.effort_nm",
            unusable: "is not a servo's torque limit",
            refuse_kept: true,
        }
    }

    /// How a leg joint's no-load speed is judged, as [`Self::effort_rule`].
    fn velocity_rule(&self, j: &crate::urdf::Joint, config: &QuadrupedConfig) -> Quantity {
        let v = j.velocity;
        Quantity {
            name: "velocity",
            unit: "rad/s",
            set: config.servo.velocity_rad_s,
            file: v,
            plausible: !(v.is_nan() || v < 1.0 || (v.is_finite() && v > self.max_velocity)),
            stand_in: self.velocity,
            key: "servo.velocity_rad_s",
            unusable: "cannot be a walking servo's speed",
            refuse_kept: config.servo.enabled,
        }
    }
}

/// The override, the file's plausible value, or for a placeholder the stand-in (with a
/// warning) or, with `servo.replace_placeholders` off, the file's value or a refusal.
fn servo_value(
    j: &crate::urdf::Joint,
    q: &Quantity,
    config: &QuadrupedConfig,
    model: &RobotModel,
    warnings: &mut Vec<String>,
) -> Result<Real, UrdfError> {
    if let Some(v) = q.set {
        return Ok(v);
    }
    if q.plausible {
        return Ok(q.file);
    }
    let el = format!("joint \"{}\" > limit", j.name);
    let (name, value, unit) = (q.name, q.file, q.unit);
    if !config.servo.replace_placeholders {
        if !q.refuse_kept {
            return Ok(value);
        }
        return Err(UrdfError::Unusable {
            file: model.source.clone(),
            message: format!(
                "{el}: {name} {value} {unit} {}; set {} or servo.replace_placeholders",
                q.unusable, q.key
            ),
        });
    }
    warnings.push(format!(
        "{el}: {name} {value} {unit} looks like a placeholder; {:.3} {unit} (a stand-in servo scaled to this robot) stands in",
        q.stand_in
    ));
    Ok(q.stand_in)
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
    // A servo without a speed limit (MJCF's) has no speed for its damping to eat the torque at.
    if !velocity.is_finite() || damping * velocity <= effort {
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

/// A joint's PD gains: the config's; for `auto`, the file's position servo where it has one
/// (an MJCF position actuator's `kp` and `kv`), else derived from the servo's `effort` and the
/// leg's `inertia` about the joint (armature included).
fn gains(
    config: &QuadrupedConfig,
    joint: &crate::urdf::Joint,
    effort: Real,
    inertia: Real,
) -> (Real, Real) {
    let file = joint.position_gains;
    let kp = match (config.kp, file) {
        (Gain::Value(v), _) => v,
        (Gain::Auto, Some(g)) => g.kp,
        (Gain::Auto, None) => effort / AUTO_KP_ERROR_RAD,
    };
    let kd = match (config.kd, file) {
        (Gain::Value(v), _) => v,
        (Gain::Auto, Some(g)) => g.kd,
        (Gain::Auto, None) => 2.0 * (kp * inertia).sqrt(),
    };
    (kp, kd)
}

/// A leg joint's rotor armature: the file's (MJCF `armature`), else the config's.
fn armature_of(joint: &crate::urdf::Joint, config: &QuadrupedConfig) -> Real {
    joint.armature.unwrap_or(config.armature)
}

/// Each leg joint's inertia about its own axis at q = 0, kg m^2: the bodies it moves (its
/// own and the ones further out) plus each joint's rotor `armature` (leg-major).
fn leg_inertias(model: &RobotModel, legs: &Legs, armature: &[Real]) -> [Real; 12] {
    let (group, pose) = sim_groups(model, legs);
    let members = |g: usize| -> Vec<(usize, Pose)> {
        (0..model.links.len())
            .filter(|l| group[*l] == g)
            .map(|l| (l, pose[l]))
            .collect()
    };
    let mut out = [0.0; 12];
    out.copy_from_slice(armature);
    for (l, leg) in legs.legs.iter().enumerate() {
        // The three bodies' poses and mass properties in the base frame at q = 0.
        let mut frames = [Pose::IDENTITY; 3];
        let mut bodies = Vec::with_capacity(3);
        let mut parent_pose = Pose::IDENTITY;
        for (k, frame) in frames.iter_mut().enumerate() {
            // An absent slot: no body, the next joint's frame from the same parent.
            let Some(j) = leg.joints[k] else {
                *frame = parent_pose;
                bodies.push(MassProperties::default());
                continue;
            };
            let j = &model.joints[j];
            *frame = parent_pose * pose[j.parent] * j.origin;
            bodies.push(mass_of(model, &members(1 + 3 * l + k)).transform_by(frame));
            parent_pose = *frame;
        }
        for (k, frame) in frames.iter().enumerate() {
            let Some(j) = leg.joints[k] else { continue };
            let axis = frame.rotation * model.joints[j].axis;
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

impl QuadrupedEnv {
    /// The servos' velocity reference for this control step's `targets`: how fast the
    /// targets moved since the last control step (their rate over one control period), at
    /// most each servo's no-load speed (no servo is asked to outrun itself, however far a
    /// target jumps), or zero where that is unknown (the first step, a non-finite target) or
    /// the servos track position only (`servo.velocity_feedforward` off).
    pub(super) fn velocity_reference(&mut self, targets: &[Real; 12]) -> [Real; 12] {
        let mut reference = [0.0; 12];
        if !self.config.servo.velocity_feedforward {
            return reference;
        }
        if let Some(previous) = self.previous_targets {
            let rate = 1.0 / self.config.control_dt();
            for (i, r) in reference.iter_mut().enumerate() {
                let servo = &self.robot.servos[i];
                let [now, before] = [targets[i], previous[i]].map(|q| servo.clamp(q));
                let v = ((now - before) * rate)
                    .max(-servo.velocity)
                    .min(servo.velocity);
                *r = if v.is_finite() { v } else { 0.0 };
            }
        }
        self.previous_targets = Some(*targets);
        reference
    }

    /// Set the motors' targets, their velocity `reference` and the servo torque available at
    /// the current joint speeds.
    // Joint i indexes five parallel arrays (targets, references, servos, links, dofs).
    #[allow(clippy::needless_range_loop)]
    pub(super) fn drive(&mut self, targets: &[Real; 12], reference: &[Real; 12]) {
        let servo_line = self.config.servo.enabled;
        let physics = self.world.physics_mut();
        let Some((mb, _)) = physics.multibody_joints.get_mut(self.handles.multibody) else {
            return;
        };
        for i in 0..12 {
            let s = self.robot.servos[i];
            // An absent slot (no abduction): nothing to drive, its target ignored.
            let (Some(link), Some(dof)) = (self.links[i], self.dofs[i]) else {
                continue;
            };
            let v = mb.generalized_velocity()[dof];
            let Some(link) = mb.link_mut(link) else {
                continue;
            };
            let q = link.joint.coords()[super::HINGE_ANGLE];
            let target = if targets[i].is_finite() {
                s.clamp(targets[i])
            } else {
                q
            };
            let torque = s.kp * (target - q) + s.kd * (reference[i] - v);
            // A DC servo's torque falls with back-EMF when driving along the motion; braking
            // against it keeps the full stall torque.
            let available = if servo_line && torque * v > 0.0 {
                s.effort * (1.0 - v.abs() / s.velocity).clamp(0.0, 1.0)
            } else {
                s.effort
            };
            let available = if available.is_finite() {
                available
            } else {
                0.0
            };
            if torque.abs() > available {
                self.acc.saturated += 1;
            }
            self.acc
                .travel
                .set_motor_torque(i, torque.clamp(-available, available));
            self.acc.joint_substeps += 1;
            link.joint
                .data
                .set_motor(JointAxis::AngX, target, reference[i], s.kp, s.kd)
                .set_motor_max_force(JointAxis::AngX, available);
        }
    }
}
