//! The chains of three hinges from the base to a foot, and the four of them kept as legs.

use rapier3d::math::{Pose, Real, Vector};

use super::super::model::RobotModel;
use super::foot::find_foot;
use super::{LegChain, NotAQuadruped, rigid_groups};

/// A chain of three hinges from the base to a foot, before the four legs are chosen.
pub(super) struct Candidate {
    pub(super) joints: [usize; 3],
    pub(super) foot_link: usize,
    pub(super) foot_radius: Real,
    pub(super) chain: LegChain,
    pub(super) foot_at_zero: Vector,
    pub(super) foot_warnings: Vec<String>,
}

/// The actuated hinges whose parent link is in the group headed by `h`.
pub(super) fn hinges_out(model: &RobotModel, head: &[usize], h: usize) -> Vec<usize> {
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

/// The three hinges of the leg starting with hinge `j0`, if it is one.
pub(super) fn hinge_chain(model: &RobotModel, head: &[usize], j0: usize) -> Option<[usize; 3]> {
    <[usize; 3]>::try_from(hinge_path(model, head, j0)?).ok()
}

/// The kinematics and foot of the leg made of hinges `js`.
pub(super) fn candidate(
    model: &RobotModel,
    head: &[usize],
    pose: &[Pose],
    js: [usize; 3],
) -> Candidate {
    let limits = |j: usize| -> [Real; 2] {
        model.joints[j]
            .limits
            .unwrap_or([-std::f32::consts::PI, std::f32::consts::PI])
    };
    let offsets = js.map(|j| {
        let joint = &model.joints[j];
        pose[joint.parent] * joint.origin
    });
    let mut chain = LegChain {
        offsets,
        axes: js.map(|j| model.joints[j].axis),
        foot: Vector::ZERO,
        limits: js.map(limits),
    };
    // The hip in the knee frame at q = 0: the foot is the end of the leg away from it.
    let hip_in_knee = chain.joint_poses([0.0; 3])[2].inverse_transform_point(chain.hip());
    let mut foot_warnings = Vec::new();
    let last_group = model.joints[js[2]].child;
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

/// Keep four of the chains found: refuse fewer, and of more keep the four lowest feet.
pub(super) fn keep_four(
    model: &RobotModel,
    candidates: &mut Vec<Candidate>,
    warnings: &mut Vec<String>,
) -> Result<(), NotAQuadruped> {
    let found = candidates.len();
    if found < 4 {
        return Err(NotAQuadruped(format!(
            "found {found} leg(s) of three actuated joints from the base to a foot{}; a quadruped needs 4",
            two_joint_note(model)
        )));
    }
    if found > 4 {
        // Legs hang down (URDF convention: base z up); a head or tail chain does not.
        candidates.sort_by(|a, b| a.foot_at_zero.z.total_cmp(&b.foot_at_zero.z));
        let dropped: Vec<&str> = candidates[4..]
            .iter()
            .map(|c| model.joints[c.joints[0]].name.as_str())
            .collect();
        warnings.push(format!(
            "{found} three-joint chains found; the four with the lowest feet are the legs, the chains starting at {dropped:?} are held rigid"
        ));
        candidates.truncate(4);
    }
    Ok(())
}

/// For a refusal: the chains of two hinges from the base (hip pitch and knee, without
/// abduction), which are legs too but not of the three joints the simulation drives.
fn two_joint_note(model: &RobotModel) -> String {
    let (head, _) = rigid_groups(model);
    let two: Vec<&str> = hinges_out(model, &head, model.root)
        .into_iter()
        .filter(|&j0| hinge_path(model, &head, j0).is_some_and(|c| c.len() == 2))
        .map(|j0| model.joints[j0].name.as_str())
        .collect();
    if two.is_empty() {
        return String::new();
    }
    format!(
        " and {} of two (starting at {two:?}: hip pitch and knee, no abduction), which kestrel \
         does not simulate yet",
        two.len()
    )
}
