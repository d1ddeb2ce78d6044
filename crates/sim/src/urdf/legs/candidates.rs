//! The chains of three hinges (or, on robots without abduction, two) from the base to a
//! foot, and the four of them kept as legs.

use rapier3d::math::{Pose, Real, Vector};

use super::super::model::RobotModel;
use super::foot::find_foot;
use super::{LegChain, NotAQuadruped};

/// A chain of hinges from the base to a foot, before the four legs are chosen.
pub(super) struct Candidate {
    pub(super) joints: [Option<usize>; 3],
    pub(super) foot_link: usize,
    pub(super) foot_radius: Real,
    pub(super) chain: LegChain,
    pub(super) foot_at_zero: Vector,
    pub(super) foot_warnings: Vec<String>,
}

/// The actuated hinges whose parent link is in the group headed by `h`.
fn hinges_out(model: &RobotModel, head: &[usize], h: usize) -> Vec<usize> {
    (0..model.joints.len())
        .filter(|&j| {
            let joint = &model.joints[j];
            joint.kind.is_actuated_hinge() && head[joint.parent] == h
        })
        .collect()
}

/// The hinges of the unbranched chain starting with hinge `j0`, body outwards: each group
/// after a hinge has at most one hinge out, the last none. `None` where it branches or runs
/// longer than three.
fn hinge_path(model: &RobotModel, head: &[usize], j0: usize) -> Option<Vec<usize>> {
    let mut chain = vec![j0];
    let mut h = model.joints[j0].child;
    loop {
        match hinges_out(model, head, h).as_slice() {
            [] => return Some(chain),
            [next] if chain.len() < 3 => {
                chain.push(*next);
                h = model.joints[*next].child;
            }
            _ => return None,
        }
    }
}

/// The hinges of the leg of three starting with hinge `j0`, if it is one.
fn hinge_chain(model: &RobotModel, head: &[usize], j0: usize) -> Option<[usize; 3]> {
    <[usize; 3]>::try_from(hinge_path(model, head, j0)?).ok()
}

/// The leg slots (abduction, hip pitch, knee) of the chains starting at the base: the chains
/// of three hinges, and where fewer than four of those are found, the chains of two too
/// (hip pitch and knee: their abduction slot absent). A robot with four legs of three never
/// looks at chains of two (a tail or a head of two hinges stays what it was).
pub(super) fn leg_slots(model: &RobotModel, head: &[usize]) -> Vec<[Option<usize>; 3]> {
    let starts = hinges_out(model, head, model.root);
    let three: Vec<[Option<usize>; 3]> = starts
        .iter()
        .filter_map(|&j0| hinge_chain(model, head, j0))
        .map(|js| js.map(Some))
        .collect();
    if three.len() >= 4 {
        return three;
    }
    starts
        .iter()
        .filter_map(|&j0| match hinge_path(model, head, j0)?.as_slice() {
            [a, b, c] => Some([Some(*a), Some(*b), Some(*c)]),
            [pitch, knee] => Some([None, Some(*pitch), Some(*knee)]),
            _ => None,
        })
        .collect()
}

/// The actuated joints of a leg's slots, body outwards (2 or 3).
pub(super) fn actuated(js: [Option<usize>; 3]) -> impl Iterator<Item = usize> {
    js.into_iter().flatten()
}

/// The kinematics and foot of the leg whose slots hold hinges `js`.
pub(super) fn candidate(
    model: &RobotModel,
    head: &[usize],
    pose: &[Pose],
    js: [Option<usize>; 3],
) -> Candidate {
    let mut chain = slot_chain(model, pose, js);
    // The hip in the knee frame at q = 0: the foot is the end of the leg away from it.
    let hip_in_knee = chain.joint_poses([0.0; 3])[2].inverse_transform_point(chain.hip());
    let mut foot_warnings = Vec::new();
    let knee = js[2].expect("every leg has a knee slot");
    let last_group = model.joints[knee].child;
    let (foot_link, foot, foot_radius) = find_foot(
        model,
        head,
        pose,
        last_group,
        hip_in_knee,
        &mut foot_warnings,
    );
    chain.foot = foot;
    Candidate {
        joints: js,
        foot_link,
        foot_radius,
        foot_at_zero: chain.foot_position([0.0; 3]),
        chain,
        foot_warnings,
    }
}

/// The chain of a leg's slots (foot not yet found). An absent abduction slot is a locked
/// hinge (limits [0, 0]) at the hip pitch joint's origin: `offsets[0]` its translation,
/// `offsets[1]` its rotation, so the hip is where the first real joint is.
fn slot_chain(model: &RobotModel, pose: &[Pose], js: [Option<usize>; 3]) -> LegChain {
    let limits = |j: usize| -> [Real; 2] {
        model.joints[j]
            .limits
            .unwrap_or([-std::f32::consts::PI, std::f32::consts::PI])
    };
    let offset = |j: usize| {
        let joint = &model.joints[j];
        pose[joint.parent] * joint.origin
    };
    match js {
        [Some(a), Some(p), Some(k)] => LegChain {
            offsets: [offset(a), offset(p), offset(k)],
            axes: [a, p, k].map(|j| model.joints[j].axis),
            foot: Vector::ZERO,
            limits: [a, p, k].map(limits),
        },
        [_, Some(p), Some(k)] => {
            let at = offset(p);
            LegChain {
                offsets: [
                    Pose::from_translation(at.translation),
                    Pose::from_rotation(at.rotation),
                    offset(k),
                ],
                axes: [Vector::X, model.joints[p].axis, model.joints[k].axis],
                foot: Vector::ZERO,
                limits: [[0.0, 0.0], limits(p), limits(k)],
            }
        }
        _ => unreachable!("leg_slots fills the hip pitch and knee slots"),
    }
}

/// Keep four of the chains found: refuse fewer, and of more keep the four lowest feet.
pub(super) fn keep_four(
    model: &RobotModel,
    candidates: &mut Vec<Candidate>,
    warnings: &mut Vec<String>,
) -> Result<(), NotAQuadruped> {
    let found = candidates.len();
    if found < 4 {
        return Err(NotAQuadruped(format!(
            "found {found} leg(s) of three actuated joints (or two: hip pitch and knee) from the base to a foot; a quadruped needs 4"
        )));
    }
    if found > 4 {
        // Legs hang down (URDF convention: base z up); a head or tail chain does not.
        candidates.sort_by(|a, b| a.foot_at_zero.z.total_cmp(&b.foot_at_zero.z));
        let dropped: Vec<&str> = candidates[4..]
            .iter()
            .filter_map(|c| actuated(c.joints).next())
            .map(|j| model.joints[j].name.as_str())
            .collect();
        let kind = if candidates.iter().all(|c| c.joints[0].is_some()) {
            "three-joint"
        } else {
            "two- or three-joint"
        };
        warnings.push(format!(
            "{found} {kind} chains found; the four with the lowest feet are the legs, the chains starting at {dropped:?} are held rigid"
        ));
        candidates.truncate(4);
    }
    Ok(())
}
