//! The robot's state as the env reads it: the torso's pose, the observation, which feet bear
//! load, whether the state is still finite; and the tilt test hook.

use rapier3d::prelude::*;

use super::{BASE_ROTATION, BASE_TRANSLATION, HINGE_ANGLE, QuadrupedEnv, QuadrupedObservation};

impl QuadrupedEnv {
    /// Rotate the torso by `roll`, `pitch` (rad) about its own forward and left axes, keeping
    /// the hips' position: a test hook for the fall rule.
    pub fn tilt_torso(&mut self, roll: Real, pitch: Real) {
        let f = self.robot.legs.frame;
        let hips = self.robot.legs.hip_centre();
        let physics = self.world.physics_mut();
        let Some((mb, _)) = physics.multibody_joints.get_mut(self.handles.multibody) else {
            return;
        };
        let root = *mb.root().local_to_world();
        let rot = Rotation::from_axis_angle(root.rotation * f.left, pitch)
            * Rotation::from_axis_angle(root.rotation * f.forward, roll);
        let mut disp = vec![0.0; mb.ndofs()];
        let scaled = rot.to_scaled_axis();
        let centre = root.transform_point(hips);
        let moved = rot * (root.translation - centre) + centre;
        let dt = moved - root.translation;
        disp[BASE_TRANSLATION].copy_from_slice(&[dt.x, dt.y, dt.z]);
        disp[BASE_ROTATION].copy_from_slice(&[scaled.x, scaled.y, scaled.z]);
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&physics.bodies, false);
        mb.update_rigid_bodies(&mut physics.bodies, true);
    }

    /// Torso state: hip centre in the world, body-frame rotation, roll, pitch.
    pub(super) fn torso(&self) -> (Vector, Rotation, Real, Real) {
        let base = &self.world.physics().bodies[self.handles.base];
        let pose = *base.position();
        let f = self.robot.legs.frame;
        let centre = pose.transform_point(self.robot.legs.hip_centre());
        let fw = pose.rotation * f.forward;
        let lw = pose.rotation * f.left;
        let uw = pose.rotation * f.up;
        let pitch = (-fw.z).clamp(-1.0, 1.0).asin();
        let mut roll = lw.z.clamp(-1.0, 1.0).asin();
        if uw.z < 0.0 {
            // Upside down: report it as rolled over.
            roll = std::f32::consts::PI - roll;
        }
        let body_rot =
            pose.rotation * Rotation::from_mat3(&Matrix::from_cols(f.forward, f.left, f.up));
        (centre, body_rot, roll, pitch)
    }

    pub(super) fn observe(&self) -> QuadrupedObservation {
        let (centre, rot, roll, pitch) = self.torso();
        let base = &self.world.physics().bodies[self.handles.base];
        let v = base.velocity_at_point(centre);
        let w = base.angvel();
        let mut obs = QuadrupedObservation {
            time: self.time,
            torso_position: centre.to_array(),
            torso_orientation: rot.to_array(),
            roll_pitch: [roll, pitch],
            torso_linvel: v.to_array(),
            torso_angvel: w.to_array(),
            ..Default::default()
        };
        if let Some((mb, _)) = self
            .world
            .physics()
            .multibody_joints
            .get(self.handles.multibody)
        {
            let vel = mb.generalized_velocity();
            // An absent slot (a leg without abduction) reads 0.
            for i in 0..12 {
                if let Some(link) = self.links[i].and_then(|l| mb.link(l)) {
                    obs.joint_positions[i] = link.joint.coords()[HINGE_ANGLE];
                }
                if let Some(dof) = self.dofs[i] {
                    obs.joint_velocities[i] = vel[dof];
                }
            }
        }
        for l in 0..4 {
            obs.foot_contacts[l] = self.foot_in_contact(l);
        }
        obs
    }

    /// Whether a foot bears load: the ground pushed on it during the last physics step.
    ///
    /// Not `has_any_active_contact`: rapier makes solver contacts for speculative points
    /// within the prediction distance (at least `dt` times the closing speed), so a swing foot
    /// passing a few millimetres above the ground would count as touching it, and its swing
    /// speed as slip. A speculative contact that never closes gets no impulse.
    pub(super) fn foot_in_contact(&self, leg: usize) -> bool {
        self.ground.iter().any(|g| {
            self.world
                .physics()
                .contact_pair(self.handles.feet[leg], *g)
                .is_some_and(|p| p.total_impulse_magnitude() > 0.0)
        })
    }

    /// Whether the multibody's velocities and the base pose are finite and sane.
    pub(super) fn state_is_finite(&self) -> bool {
        let physics = self.world.physics();
        let base = physics.bodies[self.handles.base].position();
        if !base.is_finite() || base.translation.length() > 1.0e4 {
            return false;
        }
        physics
            .multibody_joints
            .get(self.handles.multibody)
            .is_none_or(|(mb, _)| {
                mb.generalized_velocity()
                    .iter()
                    .all(|v| v.is_finite() && v.abs() < 1.0e6)
                    && mb
                        .links()
                        .all(|l| l.joint.coords().iter().all(|c| c.is_finite()))
            })
    }
}
