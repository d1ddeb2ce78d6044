//! What an episode measured: [`EpisodeMetrics`], summed up while it runs.

use rapier3d::prelude::*;

use super::QuadrupedEnv;

/// What one episode measured.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EpisodeMetrics {
    /// Control steps taken.
    pub steps: usize,
    /// Simulated time, s.
    pub time_s: Real,
    /// Forward progress of the torso along the initial walking direction, m.
    pub distance_m: Real,
    /// `distance_m / time_s`, m/s.
    pub speed_m_s: Real,
    /// The episode ended by a fall or divergence.
    pub fell: bool,
    /// The simulation produced a non-finite state.
    pub diverged: bool,
    /// Mean horizontal speed of the feet's contact points while they bear load, m/s.
    pub foot_slip_m_s: Real,
    /// Largest torso roll or pitch seen, degrees.
    pub max_tilt_deg: Real,
    /// Fraction of joint-substeps where the PD torque exceeded the available servo torque.
    pub saturation: Real,
    /// Distance along the torso's own heading (each control step's horizontal displacement
    /// along the heading it started with), m: the distance walked, turning or not.
    pub heading_distance_m: Real,
    /// Horizontal displacement along the torso's left, normal to its heading, m.
    pub sideways_m: Real,
    /// Heading change of the torso, unwrapped, counter-clockwise seen from above, rad.
    pub heading_change_rad: Real,
    /// Positive mechanical work of the joint motors (the servo's clamped PD torque times the
    /// joint speed, each physics step, where positive), J.
    pub positive_work_j: Real,
    /// Curvature of the least-squares circle through the torso's horizontal path (each
    /// control step's position, [`CircleFit`](super::CircleFit)), 1/m, counter-clockwise
    /// positive: 1 / the turning radius; 0 for a straight path.
    pub path_curvature_per_m: Real,
}

/// Running sums for [`EpisodeMetrics`].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Accumulators {
    pub(super) slip_sum: Real,
    pub(super) slip_samples: usize,
    pub(super) saturated: usize,
    pub(super) joint_substeps: usize,
    pub(super) max_tilt: Real,
    pub(super) travel: super::travel::Travel,
}

impl QuadrupedEnv {
    /// The motors' power over the physics step just taken.
    pub(super) fn record_power(&mut self) {
        let Some((mb, _)) = self
            .world
            .physics()
            .multibody_joints
            .get(self.handles.multibody)
        else {
            return;
        };
        let velocity = mb.generalized_velocity();
        let velocities = self.dofs.map(|d| d.map_or(0.0, |d| velocity[d]));
        self.acc.travel.record_power(&velocities, self.config.dt);
    }

    pub(super) fn record_slip(&mut self) {
        for l in 0..4 {
            if self.foot_in_contact(l) {
                let shin = &self.world.physics().bodies[self.handles.shins[l]];
                // At the contact point, not the sphere's centre: a rolling foot does not slip.
                let up = Vector::Z;
                let r = self.robot.legs.legs[l].foot_radius;
                let p = shin.position().transform_point(self.handles.foot_local[l]) - up * r;
                let v = shin.velocity_at_point(p);
                self.acc.slip_sum += (v.x * v.x + v.y * v.y).sqrt();
                self.acc.slip_samples += 1;
            }
        }
    }

    pub(super) fn finish_metrics(&mut self, centre: Vector, fell: bool, diverged: bool) {
        let distance = if diverged {
            0.0
        } else {
            (centre - self.start).dot(self.forward_world)
        };
        let [
            heading_distance_m,
            sideways_m,
            heading_change_rad,
            positive_work_j,
            path_curvature_per_m,
        ] = if diverged {
            [0.0; 5]
        } else {
            self.acc.travel.totals()
        };
        self.metrics = EpisodeMetrics {
            steps: self.steps,
            time_s: self.time,
            distance_m: distance,
            speed_m_s: if self.time > 0.0 {
                distance / self.time
            } else {
                0.0
            },
            fell,
            diverged,
            foot_slip_m_s: if self.acc.slip_samples > 0 {
                self.acc.slip_sum / self.acc.slip_samples as Real
            } else {
                0.0
            },
            max_tilt_deg: self.acc.max_tilt.to_degrees(),
            saturation: if self.acc.joint_substeps > 0 {
                self.acc.saturated as Real / self.acc.joint_substeps as Real
            } else {
                0.0
            },
            heading_distance_m,
            sideways_m,
            heading_change_rad,
            positive_work_j,
            path_curvature_per_m,
        };
    }
}
