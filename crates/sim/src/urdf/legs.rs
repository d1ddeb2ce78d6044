//! Leg discovery from the kinematic tree, and the leg chains inverse kinematics works on.
//!
//! A leg is a chain of three actuated hinges (revolute or continuous) from the base's rigid
//! group to a foot, each intermediate rigid group having exactly one actuated child and the
//! last having none. Links joined by non-actuated joints (fixed, floating, ...) are one rigid
//! group at q = 0. No link or joint name is looked at.

use rapier3d::math::{Pose, Real, Vector};

use super::model::{Geometry, RobotModel, groups_joined_by};

/// Where a leg sits on the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegPosition {
    /// Front left.
    FrontLeft,
    /// Front right.
    FrontRight,
    /// Rear left.
    RearLeft,
    /// Rear right.
    RearRight,
}

impl LegPosition {
    /// All four, in the order legs are stored.
    pub const ALL: [LegPosition; 4] = [
        LegPosition::FrontLeft,
        LegPosition::FrontRight,
        LegPosition::RearLeft,
        LegPosition::RearRight,
    ];

    /// `front_left` etc.
    pub fn name(self) -> &'static str {
        match self {
            LegPosition::FrontLeft => "front_left",
            LegPosition::FrontRight => "front_right",
            LegPosition::RearLeft => "rear_left",
            LegPosition::RearRight => "rear_right",
        }
    }

    /// Is this a front leg?
    pub fn is_front(self) -> bool {
        matches!(self, LegPosition::FrontLeft | LegPosition::FrontRight)
    }

    /// Is this a left leg?
    pub fn is_left(self) -> bool {
        matches!(self, LegPosition::FrontLeft | LegPosition::RearLeft)
    }

    /// The trot pair: front-left with rear-right is pair 0, the other diagonal pair 1.
    pub fn trot_pair(self) -> usize {
        match self {
            LegPosition::FrontLeft | LegPosition::RearRight => 0,
            LegPosition::FrontRight | LegPosition::RearLeft => 1,
        }
    }
}

/// The body's walking frame, as unit vectors in the base link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFrame {
    /// Walking direction.
    pub forward: Vector,
    /// To the robot's left.
    pub left: Vector,
    /// Against gravity when standing.
    pub up: Vector,
}

impl BodyFrame {
    /// Base-frame coordinates of a point given as (forward, left, up) components.
    pub fn to_base(&self, v: Vector) -> Vector {
        self.forward * v.x + self.left * v.y + self.up * v.z
    }

    /// (forward, left, up) components of a base-frame vector.
    pub fn from_base(&self, v: Vector) -> Vector {
        Vector::new(v.dot(self.forward), v.dot(self.left), v.dot(self.up))
    }
}

/// The kinematics of one leg: everything IK needs, taken from the URDF chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegChain {
    /// `offsets[0]`: pose of joint 0's frame in the base link frame; `offsets[i]`: pose of
    /// joint i's frame in joint i-1's frame (fixed joints in between folded in).
    pub offsets: [Pose; 3],
    /// Unit hinge axes, each in its own joint frame.
    pub axes: [Vector; 3],
    /// The foot point in joint 2's frame.
    pub foot: Vector,
    /// Joint position limits (continuous joints: +-pi).
    pub limits: [[Real; 2]; 3],
}

impl LegChain {
    /// Pose of each joint frame in the base frame at configuration `q`, after its rotation.
    pub fn joint_poses(&self, q: [Real; 3]) -> [Pose; 3] {
        let mut out = [Pose::IDENTITY; 3];
        let mut acc = Pose::IDENTITY;
        for i in 0..3 {
            acc = acc
                * self.offsets[i]
                * Pose::from_rotation(rapier3d::math::Rotation::from_axis_angle(
                    self.axes[i],
                    q[i],
                ));
            out[i] = acc;
        }
        out
    }

    /// The foot point in the base frame at configuration `q`.
    pub fn foot_position(&self, q: [Real; 3]) -> Vector {
        self.joint_poses(q)[2].transform_point(self.foot)
    }

    /// The foot position and its 3x3 positional Jacobian (columns d foot / d q_i).
    pub fn foot_jacobian(&self, q: [Real; 3]) -> (Vector, [Vector; 3]) {
        let poses = self.joint_poses(q);
        let foot = poses[2].transform_point(self.foot);
        let mut cols = [Vector::ZERO; 3];
        for i in 0..3 {
            let axis = poses[i].rotation * self.axes[i];
            cols[i] = axis.cross(foot - poses[i].translation);
        }
        (foot, cols)
    }

    /// The hip point (joint 0's origin) in the base frame.
    pub fn hip(&self) -> Vector {
        self.offsets[0].translation
    }

    /// Clamp a configuration into the joint limits.
    pub fn clamp(&self, q: [Real; 3]) -> [Real; 3] {
        let mut out = q;
        for i in 0..3 {
            out[i] = q[i].max(self.limits[i][0]).min(self.limits[i][1]);
        }
        out
    }
}

/// One leg found in the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// Where it sits.
    pub position: LegPosition,
    /// Indices of its three hinges in [`RobotModel::joints`], from the body outwards.
    pub joints: [usize; 3],
    /// The link carrying the foot point.
    pub foot_link: usize,
    /// Foot contact radius (a sphere on the foot link, else a default 1 cm).
    pub foot_radius: Real,
    /// Its kinematics.
    pub chain: LegChain,
}

/// The four legs and the body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Legs {
    /// Legs in [`LegPosition::ALL`] order.
    pub legs: [Leg; 4],
    /// The walking frame.
    pub frame: BodyFrame,
}

/// Which axis of the base frame points forward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ForwardAxis {
    /// The long axis of the rectangle of hips, pointing to the legs named front (`front`,
    /// `fore`, `FL`/`FR`/`LF`/`RF`, against `rear`, `hind`, `back`, `RL`/`RR`/`HL`/`HR`/...),
    /// or towards positive base x or y when the names do not say.
    #[default]
    Auto,
    /// Base +x.
    #[serde(rename = "+x", alias = "x")]
    PlusX,
    /// Base -x.
    #[serde(rename = "-x")]
    MinusX,
    /// Base +y.
    #[serde(rename = "+y", alias = "y")]
    PlusY,
    /// Base -y.
    #[serde(rename = "-y")]
    MinusY,
}

/// Rigid groups at q = 0: for each link, the head link of its group (the root or the child of
/// an actuated hinge) and the link's pose in the head's frame.
pub(crate) fn rigid_groups(model: &RobotModel) -> (Vec<usize>, Vec<Pose>) {
    groups_joined_by(&model.joints, model.links.len(), model.root, |j| {
        !j.kind.is_actuated_hinge()
    })
}

/// Whether a leg's names say it is a front leg (`Some(true)`) or a rear one, from its
/// joints' and their child links' names, hip first: the first name that says either wins.
fn named_end(model: &RobotModel, joints: [usize; 3]) -> Option<bool> {
    joints.iter().find_map(|&j| {
        let joint = &model.joints[j];
        end_in_name(&joint.name).or_else(|| end_in_name(&model.links[joint.child].name))
    })
}

/// `Some(true)` for a name marking a front leg (`leftFrontLeg`, `FL_hip`, `fl_rotator`,
/// `legRF1`), `Some(false)` for a rear one (`rear_left`, `RL_calf`, `hl_knee`, `legLB1`).
fn end_in_name(name: &str) -> Option<bool> {
    // Words: split at non-letters and where a lower-case letter meets an upper-case one.
    let mut words: Vec<String> = Vec::new();
    let mut prev_lower = false;
    for ch in name.chars() {
        if !ch.is_ascii_alphabetic() {
            prev_lower = false;
            words.push(String::new());
            continue;
        }
        if ch.is_ascii_uppercase() && prev_lower {
            words.push(String::new());
        }
        prev_lower = ch.is_ascii_lowercase();
        match words.last_mut() {
            Some(w) => w.push(ch.to_ascii_lowercase()),
            None => words.push(ch.to_ascii_lowercase().to_string()),
        }
    }
    words.iter().find_map(|w| match w.as_str() {
        "front" | "fore" | "fl" | "fr" | "lf" | "rf" => Some(true),
        "rear" | "hind" | "back" | "rl" | "rr" | "hl" | "hr" | "lh" | "rh" | "lb" | "rb" | "bl"
        | "br" => Some(false),
        _ => None,
    })
}

/// A chain of three hinges from the base to a foot, before the four legs are chosen.
struct Candidate {
    joints: [usize; 3],
    foot_link: usize,
    foot_radius: Real,
    chain: LegChain,
    foot_at_zero: Vector,
    foot_warnings: Vec<String>,
}

/// Find the foot of a leg ending in the group whose head link `h` is the knee's child:
/// the foot link, the foot point in the knee frame and the contact radius. `hip` is the hip
/// in the knee frame.
fn find_foot(
    model: &RobotModel,
    head: &[usize],
    pose: &[Pose],
    h: usize,
    hip: Vector,
    warnings: &mut Vec<String>,
) -> (usize, Vector, Real) {
    let members: Vec<usize> = (0..model.links.len()).filter(|l| head[*l] == h).collect();
    let foot_link = deepest_link(model, &members, pose, h);
    let (mut point, radius) = foot_sphere(model, pose, foot_link);
    // A foot at the knee (as in some third-party Aibo files) would make the knee useless:
    // take the end of the group's collision shapes farthest from the hip instead.
    if point.length() < 0.01 {
        let far = far_end(model, &members, pose, point, hip);
        warnings.push(format!(
            "leg ending at link \"{}\": the foot \"{}\" sits at the knee; the foot point is taken at the far end of the leg's collision shapes, {:.3} m from the knee",
            model.links[h].name,
            model.links[foot_link].name,
            far.length()
        ));
        point = far;
    }
    (foot_link, point, radius)
}

/// The member of a group farthest from its head link's origin (a leaf on ties): the foot.
fn deepest_link(model: &RobotModel, members: &[usize], pose: &[Pose], h: usize) -> usize {
    let is_leaf = |l: usize| model.child_joints(l).next().is_none();
    let mut foot_link = h;
    let mut best = -1.0;
    for &m in members {
        let d = pose[m].translation.length();
        if d > best + 1e-6 || (d > best - 1e-6 && is_leaf(m) && !is_leaf(foot_link)) {
            best = d.max(best);
            foot_link = m;
        }
    }
    foot_link
}

/// The foot point and contact radius: the centre of the foot link's (last) sphere, else
/// the link origin with a 1 cm contact.
fn foot_sphere(model: &RobotModel, pose: &[Pose], foot_link: usize) -> (Vector, Real) {
    let mut point = pose[foot_link].translation;
    let mut radius = 0.01;
    for s in &model.links[foot_link].shapes {
        if let Geometry::Sphere { radius: r } = s.geometry {
            point = pose[foot_link].transform_point(s.pose.translation);
            radius = r;
        }
    }
    (point, radius)
}

/// The extreme point of the group's collision shapes farthest from `hip` (`from` if none is
/// farther).
fn far_end(
    model: &RobotModel,
    members: &[usize],
    pose: &[Pose],
    from: Vector,
    hip: Vector,
) -> Vector {
    let mut far = from;
    for &m in members {
        for s in &model.links[m].shapes {
            for e in s.geometry.extreme_points() {
                let p = pose[m].transform_point(s.pose.transform_point(e));
                if p.distance(hip) > far.distance(hip) + 1e-6 {
                    far = p;
                }
            }
        }
    }
    far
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

/// The three hinges of the leg starting with hinge `j0`, if it is one.
fn hinge_chain(model: &RobotModel, head: &[usize], j0: usize) -> Option<[usize; 3]> {
    <[usize; 3]>::try_from(hinge_path(model, head, j0)?).ok()
}

/// The kinematics and foot of the leg made of hinges `js`.
fn candidate(model: &RobotModel, head: &[usize], pose: &[Pose], js: [usize; 3]) -> Candidate {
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
fn keep_four(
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

/// The walking direction in the base frame, as configured or found.
fn forward_direction(
    model: &RobotModel,
    forward: ForwardAxis,
    candidates: &[Candidate],
    centre: Vector,
) -> Vector {
    match forward {
        ForwardAxis::PlusX => Vector::X,
        ForwardAxis::MinusX => -Vector::X,
        ForwardAxis::PlusY => Vector::Y,
        ForwardAxis::MinusY => -Vector::Y,
        ForwardAxis::Auto => auto_forward(model, candidates, centre),
    }
}

/// [`ForwardAxis::Auto`]: the long axis of the hips' rectangle, pointing to the legs named
/// front where the names say so, else towards positive x or y.
fn auto_forward(model: &RobotModel, candidates: &[Candidate], centre: Vector) -> Vector {
    // The spread of the hips along x and y: legs are further apart front to back.
    let (mut sx, mut sy) = (0.0f32, 0.0f32);
    for c in candidates {
        let d = c.chain.hip() - centre;
        sx += d.x.abs();
        sy += d.y.abs();
    }
    let axis = if sx >= sy { Vector::X } else { Vector::Y };
    // The sign from the legs' names, where they all say front or rear, two each.
    let ends: Vec<Option<bool>> = candidates
        .iter()
        .map(|c| named_end(model, c.joints))
        .collect();
    let named_front: Vec<Vector> = candidates
        .iter()
        .zip(&ends)
        .filter(|(_, e)| **e == Some(true))
        .map(|(c, _)| c.chain.hip())
        .collect();
    let along = (named_front.iter().fold(Vector::ZERO, |a, b| a + *b) * 0.5 - centre).dot(axis);
    let decisive = ends.iter().all(Option::is_some) && named_front.len() == 2;
    if decisive && along < 0.0 { -axis } else { axis }
}

/// Put each of the four legs at the corner of the body its hip sits at; two at one corner
/// is refused.
fn assign_corners(
    candidates: Vec<Candidate>,
    frame: &BodyFrame,
    centre: Vector,
) -> Result<[Leg; 4], NotAQuadruped> {
    let mut slots: [Option<Leg>; 4] = [None, None, None, None];
    for c in candidates {
        let d = c.chain.hip() - centre;
        let front = d.dot(frame.forward) > 0.0;
        let is_left = d.dot(frame.left) > 0.0;
        let position = match (front, is_left) {
            (true, true) => LegPosition::FrontLeft,
            (true, false) => LegPosition::FrontRight,
            (false, true) => LegPosition::RearLeft,
            (false, false) => LegPosition::RearRight,
        };
        let slot = LegPosition::ALL
            .iter()
            .position(|p| *p == position)
            .unwrap_or(0);
        if slots[slot].is_some() {
            return Err(NotAQuadruped(format!(
                "two legs sit at the {} corner; the hips do not form a rectangle around the body",
                position.name()
            )));
        }
        slots[slot] = Some(Leg {
            position,
            joints: c.joints,
            foot_link: c.foot_link,
            foot_radius: c.foot_radius,
            chain: c.chain,
        });
    }
    let [Some(a), Some(b), Some(c), Some(d)] = slots else {
        return Err(NotAQuadruped(
            "the four legs do not occupy the four corners of the body".into(),
        ));
    };
    Ok([a, b, c, d])
}

/// Why a robot's tree holds no quadruped's four legs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("not a quadruped: {0}")]
pub struct NotAQuadruped(pub String);

/// Find the four legs of a quadruped and the body frame they walk in. Of more than four
/// three-hinge chains the four with the lowest feet are the legs (with a warning).
pub fn find_legs(
    model: &RobotModel,
    forward: ForwardAxis,
    warnings: &mut Vec<String>,
) -> Result<Legs, NotAQuadruped> {
    let (head, pose) = rigid_groups(model);
    let mut candidates: Vec<Candidate> = hinges_out(model, &head, model.root)
        .into_iter()
        .filter_map(|j0| hinge_chain(model, &head, j0))
        .map(|js| candidate(model, &head, &pose, js))
        .collect();
    keep_four(model, &mut candidates, warnings)?;
    for c in &mut candidates {
        warnings.append(&mut c.foot_warnings);
    }
    let up = Vector::Z;
    let centre = candidates
        .iter()
        .map(|c| c.chain.hip())
        .fold(Vector::ZERO, |a, b| a + b)
        * 0.25;
    let forward = forward_direction(model, forward, &candidates, centre);
    let frame = BodyFrame {
        forward,
        left: up.cross(forward),
        up,
    };
    let legs = assign_corners(candidates, &frame, centre)?;
    Ok(Legs { legs, frame })
}

#[cfg(test)]
mod tests {
    use super::end_in_name;

    #[test]
    fn leg_names_say_front_or_rear_in_the_usual_conventions() {
        for front in [
            "leftFrontLegMotor",
            "FL_hip_joint",
            "fl_rotator",
            "legRF1",
            "fore_leg",
        ] {
            assert_eq!(end_in_name(front), Some(true), "{front}");
        }
        for rear in [
            "rightRearToe",
            "RL_calf",
            "hl_knee",
            "legLB2",
            "hind_left_hip",
        ] {
            assert_eq!(end_in_name(rear), Some(false), "{rear}");
        }
        for neither in ["hip", "leg1", "thigh_joint", "rotator", "base_link"] {
            assert_eq!(end_in_name(neither), None, "{neither}");
        }
    }
}
