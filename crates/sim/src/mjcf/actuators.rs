//! What an MJCF says about its joints beyond their geometry: the actuators that drive them
//! (a position servo's gains and force range), their rotor `armature`, and the standing
//! posture of the `home` keyframe.

use std::collections::HashMap;
use std::path::Path;

use mjcf_rs::Model;
use mjcf_rs::body::JointType;
use mjcf_rs::extras::{Actuator, ActuatorKind};
use mjcf_rs::types::Tristate;
use rapier3d::math::Real;

use crate::urdf::{PositionGains, RobotModel, UrdfError};

/// Put the file's actuators, armatures and home posture on `robot`'s joints.
/// `joint_of` maps each MJCF joint (body id, index in the body) to its joint's name.
pub(super) fn apply(
    file: &Path,
    model: &Model,
    joint_of: &HashMap<(usize, usize), String>,
    robot: &mut RobotModel,
) -> Result<(), UrdfError> {
    let index: HashMap<String, usize> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.clone(), i))
        .collect();
    let mut by_mjcf: HashMap<(usize, usize), usize> = HashMap::new();
    for (key, name) in joint_of {
        if let Some(&i) = index.get(name) {
            by_mjcf.insert(*key, i);
        }
    }
    for (&(body, j), &i) in &by_mjcf {
        let armature = model.bodies[body].body.joints[j].armature;
        robot.joints[i].armature = Some(armature as Real);
        // MJCF writes no speed limit: its actuators have none.
        robot.joints[i].velocity = Real::INFINITY;
    }
    for (ai, a) in model.actuators.iter().enumerate() {
        actuator(file, model, &index, ai, a, robot)?;
    }
    home_posture(model, &by_mjcf, robot);
    Ok(())
}

/// One actuator: a position servo (`<position>`, or `<general>` with an affine bias that is
/// one) gives its joint kp, kv and the force range; a `<motor>` its force range alone.
fn actuator(
    file: &Path,
    model: &Model,
    index: &HashMap<String, usize>,
    ai: usize,
    a: &Actuator,
    robot: &mut RobotModel,
) -> Result<(), UrdfError> {
    let el = match &a.name {
        Some(n) => format!("actuator \"{n}\""),
        None => format!("actuator[{ai}]"),
    };
    let Some(joint) = a.joint.as_deref() else {
        robot.warnings.push(format!(
            "{el}: drives no joint (a tendon, site or body transmission); not simulated"
        ));
        return Ok(());
    };
    let Some(&i) = index.get(joint) else {
        return Err(UrdfError::Invalid {
            file: file.to_path_buf(),
            element: el,
            message: format!("joint \"{joint}\" does not exist"),
        });
    };
    // The actuator's length is gear x q and its force acts on the joint times gear.
    let gear = a.gear[0];
    let gains = match (a.kind, position_gains(a)) {
        (ActuatorKind::Position | ActuatorKind::General, Some([kp, kv])) => Some([kp, kv]),
        (ActuatorKind::Motor, _) => None,
        _ => {
            robot.warnings.push(format!(
                "{el}: a {:?} actuator is not a position servo; joint \"{joint}\" gets \
                 kestrel's derived gains",
                a.kind
            ));
            None
        }
    };
    let limited = |limited: Tristate, range: Option<[f64; 2]>| match limited {
        Tristate::True => range,
        Tristate::False => None,
        Tristate::Auto => range.filter(|_| model.compiler.autolimits),
    };
    let largest = |[lo, hi]: [f64; 2]| lo.abs().max(hi.abs());
    let effort = limited(a.force_limited, a.force_range).map(largest);
    // A motor's force is gain x ctrl (gain 1 unless written), so a limited control range
    // limits its torque: the Menagerie's Go2 writes its motors' torque limits as ctrlrange.
    let effort = effort.or_else(|| {
        let motor_gain = a.gainprm.first().copied().unwrap_or(1.0);
        (a.kind == ActuatorKind::Motor)
            .then(|| limited(a.ctrl_limited, a.ctrl_range))
            .flatten()
            .map(|range| motor_gain.abs() * largest(range))
    });
    let target = &mut robot.joints[i];
    match effort {
        Some(effort) => target.effort = (gear.abs() * effort) as Real,
        None => robot.warnings.push(format!(
            "{el}: no forcerange (nor a motor's ctrlrange); joint \"{joint}\"'s torque limit \
             is kestrel's stand-in"
        )),
    }
    if let Some([kp, kv]) = gains {
        target.position_gains = Some(PositionGains {
            kp: (gear * gear * kp) as Real,
            kd: (gear * gear * kv) as Real,
        });
    }
    Ok(())
}

/// `[kp, kv]` of a position servo: `<position kp kv>` (MuJoCo's default kp is 1), or a
/// `<general>` whose bias is affine in the joint's position and speed, `biasprm = (0, -kp,
/// -kv)`, with `gainprm[0] = kp`.
fn position_gains(a: &Actuator) -> Option<[f64; 2]> {
    match a.kind {
        ActuatorKind::Position => Some([a.kp.unwrap_or(1.0), a.kv.unwrap_or(0.0)]),
        ActuatorKind::General if a.bias_type.as_deref() == Some("affine") => {
            let kp = *a.gainprm.first()?;
            let bias = |k: usize| a.biasprm.get(k).copied().unwrap_or(0.0);
            ((bias(1) + kp).abs() < 1e-9 * kp.abs().max(1.0)).then_some([kp, -bias(2)])
        }
        _ => None,
    }
}

/// The `home` keyframe's (else the first keyframe's) angle of each hinge, from its `qpos`
/// (laid out in body order: 7 for a free joint, 4 for a ball, 1 for a hinge or slide).
fn home_posture(model: &Model, by_mjcf: &HashMap<(usize, usize), usize>, robot: &mut RobotModel) {
    let key = model
        .keyframes
        .iter()
        .find(|k| k.name.as_deref() == Some("home"))
        .or_else(|| model.keyframes.first());
    let Some(key) = key else {
        return;
    };
    let mut at = 0;
    for (body, entry) in model.bodies_iter() {
        for (j, joint) in entry.body.joints.iter().enumerate() {
            let width = match joint.type_ {
                JointType::Free => 7,
                JointType::Ball => 4,
                JointType::Hinge | JointType::Slide => 1,
            };
            if width == 1
                && let (Some(q), Some(&i)) = (key.qpos.get(at), by_mjcf.get(&(body, j)))
            {
                robot.joints[i].home = Some(*q as Real);
            }
            at += width;
        }
    }
    if !key.qpos.is_empty() && key.qpos.len() != at {
        let name = key.name.as_deref().unwrap_or("(unnamed)");
        robot.warnings.push(format!(
            "keyframe \"{name}\": qpos has {} values for the model's {at}; its posture is read \
             as far as it goes",
            key.qpos.len()
        ));
    }
}
