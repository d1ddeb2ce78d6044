//! How the torso travelled relative to its own heading, and the work the joint motors did:
//! what a commanded-velocity gait is judged on (forward and sideways speed in the body's
//! frame, yaw rate, cost of transport), measured for every episode whatever it is scored on.

use rapier3d::math::{Real, Rotation, Vector};

use super::circle_fit::CircleFit;
use super::geometry::walking_direction;

/// Running sums over one episode.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Travel {
    /// Displacement along the torso's heading at the start of each control step, m.
    heading_distance_m: f64,
    /// Displacement along the torso's left (horizontal, normal to its heading), m.
    sideways_m: f64,
    /// Heading change, unwrapped (counter-clockwise positive seen from above), rad.
    heading_change_rad: f64,
    /// Positive mechanical work of the joint motors, J.
    positive_work_j: f64,
    /// The torso's horizontal path, its start and every control step's end.
    path: CircleFit,
    /// The torque each motor applies in the current physics step, N m.
    motor_torques: [Real; 12],
}

/// The heading of a torso whose body frame has world rotation `body_rotation`: the angle of
/// its walking direction from world +x, counter-clockwise seen from above, rad.
pub fn heading_rad(body_rotation: Rotation) -> Real {
    let f = walking_direction(body_rotation);
    f.y.atan2(f.x)
}

/// `angle` wrapped into [-pi, pi).
fn wrapped(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (angle + PI).rem_euclid(TAU) - PI
}

impl Travel {
    /// One control step from torso position `before` with body rotation `before_rotation`
    /// to `after`, `after_rotation`. Only the horizontal motion counts.
    pub(crate) fn record_step(
        &mut self,
        before: Vector,
        before_rotation: Rotation,
        after: Vector,
        after_rotation: Rotation,
    ) {
        let forward = walking_direction(before_rotation);
        let left = Vector::new(-forward.y, forward.x, 0.0);
        let moved = after - before;
        self.heading_distance_m += f64::from(moved.dot(forward));
        self.sideways_m += f64::from(moved.dot(left));
        let turned =
            f64::from(heading_rad(after_rotation)) - f64::from(heading_rad(before_rotation));
        self.heading_change_rad += wrapped(turned);
        if self.path == CircleFit::default() {
            self.path.add(f64::from(before.x), f64::from(before.y));
        }
        self.path.add(f64::from(after.x), f64::from(after.y));
    }

    /// The curvature of the circle fitted to the torso's path, 1/m, signed as the heading
    /// turned (counter-clockwise positive); 0 for a straight path.
    fn path_curvature_per_m(&self) -> f64 {
        self.path.curvature_per_m() * self.heading_change_rad.signum()
    }

    /// Motor `joint` applies `torque` (N m) in the coming physics step.
    pub(crate) fn set_motor_torque(&mut self, joint: usize, torque: Real) {
        self.motor_torques[joint] = torque;
    }

    /// One physics step of `dt` s ended with the joints at `velocities` (rad/s): each motor's
    /// power, torque times joint speed, counts where it is positive (the motor drives the
    /// joint; braking costs no work back into a battery that a servo has not got).
    pub(crate) fn record_power(&mut self, velocities: &[Real; 12], dt: Real) {
        let power: f64 = self
            .motor_torques
            .iter()
            .zip(velocities)
            .map(|(t, v)| f64::from(t * v).max(0.0))
            .sum();
        if power.is_finite() {
            self.positive_work_j += power * f64::from(dt);
        }
    }

    /// The sums as [`EpisodeMetrics`](super::EpisodeMetrics) reports them:
    /// (heading distance m, sideways m, heading change rad, positive work J, path curvature
    /// 1/m).
    pub(crate) fn totals(&self) -> [Real; 5] {
        [
            self.heading_distance_m,
            self.sideways_m,
            self.heading_change_rad,
            self.positive_work_j,
            self.path_curvature_per_m(),
        ]
        .map(|v| v as Real)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_circle_counter_clockwise_turns_a_quarter_and_walks_its_arc() {
        // A torso on a circle of radius 1 m about the origin, heading along the tangent.
        let mut travel = Travel::default();
        let steps = 90;
        let at = |k: usize| {
            let a = std::f32::consts::FRAC_PI_2 * k as f32 / steps as f32;
            let p = Vector::new(a.sin(), 1.0 - a.cos(), 0.3);
            (p, Rotation::from_rotation_z(a))
        };
        for k in 0..steps {
            let ((p0, r0), (p1, r1)) = (at(k), at(k + 1));
            travel.record_step(p0, r0, p1, r1);
        }
        let [ahead, sideways, turned, _, curvature] = travel.totals();
        assert!(
            (turned - std::f32::consts::FRAC_PI_2).abs() < 1e-4,
            "{turned}"
        );
        // The arc is pi/2 m; each chord is measured along the heading at its start.
        assert!(
            (ahead - std::f32::consts::FRAC_PI_2).abs() < 1e-3,
            "{ahead}"
        );
        assert!(sideways > 0.0 && sideways < 0.02, "{sideways}");
        // The path is the unit circle, turning counter-clockwise.
        assert!((curvature - 1.0).abs() < 1e-3, "{curvature}");
    }

    #[test]
    fn a_heading_crossing_pi_unwraps() {
        let mut travel = Travel::default();
        let (a, b) = (3.1f32, -3.1f32);
        travel.record_step(
            Vector::ZERO,
            Rotation::from_rotation_z(a),
            Vector::ZERO,
            Rotation::from_rotation_z(b),
        );
        let turned = travel.totals()[2];
        let expected = std::f32::consts::TAU - 6.2;
        assert!((turned - expected).abs() < 1e-4, "{turned}");
    }

    #[test]
    fn only_driving_power_is_work() {
        let mut travel = Travel::default();
        travel.set_motor_torque(0, 2.0);
        travel.set_motor_torque(1, -2.0);
        travel.set_motor_torque(2, 1.0);
        let mut velocities = [0.0; 12];
        velocities[0] = 3.0; // driving: 6 W
        velocities[1] = 3.0; // braking: no work
        velocities[2] = -0.5; // braking
        travel.record_power(&velocities, 0.01);
        travel.record_power(&velocities, 0.01);
        assert!((travel.totals()[3] - 0.12).abs() < 1e-6);
    }
}
