//! Leg discovery from the kinematic tree, and the leg chains inverse kinematics works on.
//!
//! A leg is a chain of three actuated hinges (revolute or continuous) from the base's rigid
//! group to a foot, each intermediate rigid group having exactly one actuated child and the
//! last having none; on a robot with fewer than four such chains, a chain of two hinges (hip
//! pitch and knee, no abduction) is a leg too, its abduction slot absent. Links joined by non-actuated joints (fixed, floating, ...) are one rigid
//! group at q = 0. No link or joint name is looked at.

mod candidates;
mod chain;
mod corners;
mod foot;
mod names;

use rapier3d::math::{Pose, Real, Vector};

pub use chain::LegChain;

use super::model::{RobotModel, groups_joined_by};
use candidates::{Candidate, candidate, keep_four, leg_slots};
use corners::{assign_corners, forward_direction};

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

/// One leg found in the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// Where it sits.
    pub position: LegPosition,
    /// Indices of its hinges in [`RobotModel::joints`] by slot: abduction, hip pitch, knee
    /// (body outwards). A leg of two hinges has no abduction joint: slot 0 is `None`, and
    /// its chain holds that slot as a locked hinge at 0 (no simulated joint, no servo).
    pub joints: [Option<usize>; 3],
    /// The link carrying the foot point.
    pub foot_link: usize,
    /// Foot contact radius (a sphere on the foot link, else a default 1 cm).
    pub foot_radius: Real,
    /// Its kinematics.
    pub chain: LegChain,
}

impl Leg {
    /// Its actuated joints (indices in [`RobotModel::joints`]), body outwards: 3, or 2 for a
    /// leg without abduction.
    pub fn actuated_joints(&self) -> impl Iterator<Item = usize> + '_ {
        self.joints.iter().flatten().copied()
    }

    /// Whether it has an abduction joint (slot 0).
    pub fn has_abduction(&self) -> bool {
        self.joints[0].is_some()
    }
}

/// The four legs and the body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Legs {
    /// Legs in [`LegPosition::ALL`] order.
    pub legs: [Leg; 4],
    /// The walking frame.
    pub frame: BodyFrame,
}

impl Legs {
    /// Which of the 12 joint slots (leg-major, 3 per leg) hold an actuated joint; an absent
    /// slot (a missing abduction) has no simulated joint and its target is ignored.
    pub fn actuated_slots(&self) -> [bool; 12] {
        std::array::from_fn(|i| self.legs[i / 3].joints[i % 3].is_some())
    }

    /// Whether every leg has an abduction joint (no leg of two hinges).
    pub fn all_have_abduction(&self) -> bool {
        self.legs.iter().all(Leg::has_abduction)
    }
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

/// Why a robot's tree holds no quadruped's four legs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("not a quadruped: {0}")]
pub struct NotAQuadruped(pub String);

/// Find the four legs of a quadruped and the body frame they walk in. Of more than four
/// chains the four with the lowest feet are the legs (with a warning).
pub fn find_legs(
    model: &RobotModel,
    forward: ForwardAxis,
    warnings: &mut Vec<String>,
) -> Result<Legs, NotAQuadruped> {
    let (head, pose) = rigid_groups(model);
    let mut candidates: Vec<Candidate> = leg_slots(model, &head)
        .into_iter()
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
