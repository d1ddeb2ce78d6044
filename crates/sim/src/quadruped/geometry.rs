//! Leg geometry every user of a quadruped shares, computed in one place: the hip centre (the
//! torso point kestrel reports and scores), leg lengths, feet in the body frame, and the
//! walking direction in the world.

use rapier3d::math::{Real, Rotation, Vector};

use crate::urdf::{Leg, Legs};

impl Leg {
    /// Straight-leg (q = 0) distance from the hip to the foot point, m.
    pub fn length(&self) -> Real {
        self.chain
            .foot_position([0.0; 3])
            .distance(self.chain.hip())
    }
}

impl Legs {
    /// The centre of the four hips in the base frame: the torso's reported position.
    pub fn hip_centre(&self) -> Vector {
        self.legs
            .iter()
            .map(|l| l.chain.hip())
            .fold(Vector::ZERO, |a, b| a + b)
            * 0.25
    }

    /// Mean straight-leg length of the four legs, m: the robot's size for scaling gaits.
    pub fn leg_length(&self) -> Real {
        self.legs.iter().map(Leg::length).sum::<Real>() / 4.0
    }

    /// The longest straight leg, m.
    pub fn longest_leg(&self) -> Real {
        self.legs.iter().map(Leg::length).fold(0.0, Real::max)
    }

    /// Leg `l`'s foot point at joint angles `q`, relative to the hip centre, in the body
    /// frame (forward, left, up), m.
    pub fn foot_in_body(&self, l: usize, q: [Real; 3]) -> Vector {
        let foot = self.legs[l].chain.foot_position(q);
        self.frame.from_base(foot - self.hip_centre())
    }
}

/// The walking direction in the world for a torso whose body frame (forward, left, up) has
/// world rotation `body_rotation`: its forward axis made horizontal (world +x if it points
/// straight up or down).
pub fn walking_direction(body_rotation: Rotation) -> Vector {
    let f = body_rotation * Vector::X;
    Vector::new(f.x, f.y, 0.0).normalize_or(Vector::X)
}
