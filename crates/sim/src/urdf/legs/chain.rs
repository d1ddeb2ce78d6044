//! [`LegChain`]: one leg's kinematics from the URDF, the forward kinematics IK works on.

use rapier3d::math::{Pose, Real, Vector};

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
    /// Joint position limits (continuous joints: +-pi); [0, 0] for a locked slot (a leg of
    /// two hinges has no abduction: its slot 0 is a locked hinge with an identity offset).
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

    /// Whether joint `k` cannot move: its limits are one angle (an absent abduction slot).
    pub fn is_locked(&self, k: usize) -> bool {
        self.limits[k][0] == self.limits[k][1]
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
