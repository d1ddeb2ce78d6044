//! The flight state and what is scored on it: the observation, the reward and the crash rule.

use nalgebra::{UnitQuaternion, Vector3};

use super::config::CrashConfig;

/// The helicopter's state, world frame NED, relative to the hover target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightState {
    /// Position minus target, world frame, m.
    pub position_error: Vector3<f64>,
    /// Velocity, world frame, m/s.
    pub velocity: Vector3<f64>,
    /// Angular rate (p, q, r), body frame, rad/s.
    pub body_rate: Vector3<f64>,
    /// Attitude: rotates body-frame vectors into the world frame.
    pub attitude: UnitQuaternion<f64>,
}

impl FlightState {
    /// At the target, at rest, level, facing north.
    pub fn hovering() -> Self {
        Self {
            position_error: Vector3::zeros(),
            velocity: Vector3::zeros(),
            body_rate: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
        }
    }

    /// The attitude quaternion's vector part (x, y, z), sign chosen so that w >= 0: the
    /// published observation's convention, and the one the reward uses.
    pub fn quaternion_xyz(&self) -> Vector3<f64> {
        let q = self.attitude.quaternion();
        let s = if q.w < 0.0 { -1.0 } else { 1.0 };
        q.vector() * s
    }

    /// Per-step reward: `-( |v|^2 + |pos err|^2 + |omega|^2 + qx^2 + qy^2 + qz^2 )`.
    pub fn reward(&self) -> f64 {
        -(self.velocity.norm_squared()
            + self.position_error.norm_squared()
            + self.body_rate.norm_squared()
            + self.quaternion_xyz().norm_squared())
    }

    /// Whether the published crash rule (with kestrel's altitude check) is violated, or the
    /// state is not finite.
    pub fn crashed(&self, limits: &CrashConfig) -> bool {
        self.crashed_within(limits, limits.min_abs_qw())
    }

    /// [`crashed`](Self::crashed) with the tilt bound given as `min_abs_qw`
    /// ([`CrashConfig::min_abs_qw`]), which a caller checking every substep computes once.
    pub fn crashed_within(&self, limits: &CrashConfig, min_abs_qw: f64) -> bool {
        // Written out component by component: this runs every substep, and the iterator
        // form cost as much as a third of the direct integration itself.
        let p = &self.position_error;
        let max_p = limits.max_position_m;
        let out_of_box =
            p.x.abs() > max_p || p.y.abs() > max_p || (limits.check_altitude && p.z.abs() > max_p);
        let v = &self.velocity;
        let max_v = limits.max_velocity_m_s;
        let too_fast = v.x.abs() > max_v || v.y.abs() > max_v || v.z.abs() > max_v;
        let r = &self.body_rate;
        let max_r = limits.max_rate_rad_s;
        let spinning = r.x.abs() > max_r || r.y.abs() > max_r || r.z.abs() > max_r;
        let tilted = self.attitude.quaternion().w.abs() < min_abs_qw;
        !self.is_finite() || out_of_box || too_fast || spinning || tilted
    }

    /// Every component is a finite number (a diverged simulation is not).
    pub fn is_finite(&self) -> bool {
        let q = &self.attitude.coords;
        [
            self.position_error.x,
            self.position_error.y,
            self.position_error.z,
            self.velocity.x,
            self.velocity.y,
            self.velocity.z,
            self.body_rate.x,
            self.body_rate.y,
            self.body_rate.z,
            q.x,
            q.y,
            q.z,
            q.w,
        ]
        .iter()
        .all(|c| c.is_finite())
    }

    /// The body-frame observation the controller sees, clipped as published.
    pub fn observe(&self) -> HoverObservation {
        let to_body = self.attitude.inverse();
        let clip = |v: Vector3<f64>, bound: f64| v.map(|c| c.clamp(-bound, bound)).into();
        HoverObservation {
            body_velocity: clip(to_body * self.velocity, 5.0),
            body_position_error: clip(to_body * self.position_error, 20.0),
            body_rate: clip(self.body_rate, 4.0 * std::f64::consts::PI),
            quaternion_xyz: clip(self.quaternion_xyz(), 1.0),
        }
    }
}

/// What the hover controller sees: the published "error state", body frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HoverObservation {
    /// (u, v, w), m/s, clipped to +-5.
    pub body_velocity: [f64; 3],
    /// Position minus target rotated into the body frame, m, clipped to +-20.
    pub body_position_error: [f64; 3],
    /// (p, q, r), rad/s, clipped to +-4 pi.
    pub body_rate: [f64; 3],
    /// Attitude quaternion (x, y, z) with w >= 0.
    pub quaternion_xyz: [f64; 3],
}

impl HoverObservation {
    /// The 12 numbers in the published order: velocity, position error, rate, quaternion.
    pub fn to_array(&self) -> [f64; 12] {
        let mut out = [0.0; 12];
        for (chunk, part) in out.chunks_mut(3).zip([
            self.body_velocity,
            self.body_position_error,
            self.body_rate,
            self.quaternion_xyz,
        ]) {
            chunk.copy_from_slice(&part);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reward_is_zero_at_hover_and_sums_squared_errors() {
        let mut s = FlightState::hovering();
        assert_eq!(s.reward(), 0.0);
        s.position_error = Vector3::new(1.0, 2.0, 0.0);
        s.velocity = Vector3::new(0.0, 0.0, 3.0);
        s.body_rate = Vector3::new(0.5, 0.0, 0.0);
        assert!((s.reward() + (5.0 + 9.0 + 0.25)).abs() < 1e-12);
        // A 60 degree yaw: q = (0, 0, sin 30, cos 30), the reward counts sin^2 30 = 0.25.
        let yawed = FlightState {
            attitude: UnitQuaternion::from_euler_angles(0.0, 0.0, 60f64.to_radians()),
            ..FlightState::hovering()
        };
        assert!((yawed.reward() + 0.25).abs() < 1e-12);
    }

    #[test]
    fn crash_rule_each_limit() {
        let limits = CrashConfig::default();
        let ok = FlightState::hovering();
        assert!(!ok.crashed(&limits));
        let with = |f: &dyn Fn(&mut FlightState)| {
            let mut s = ok;
            f(&mut s);
            s.crashed(&limits)
        };
        assert!(with(&|s| s.position_error.x = 20.5));
        assert!(!with(&|s| s.position_error.y = -19.5));
        assert!(with(&|s| s.position_error.z = 21.0));
        assert!(with(&|s| s.velocity.y = -5.1));
        assert!(!with(&|s| s.velocity.z = 4.9));
        assert!(with(&|s| s.body_rate.z = 13.0));
        assert!(with(
            &|s| s.attitude = UnitQuaternion::from_euler_angles(0.55, 0.0, 0.0)
        ));
        assert!(!with(
            &|s| s.attitude = UnitQuaternion::from_euler_angles(0.5, 0.0, 0.0)
        ));
        assert!(with(&|s| s.velocity.x = f64::NAN));
        // The original rule ignores altitude; kestrel checks it unless told not to.
        let original = CrashConfig {
            check_altitude: false,
            ..limits
        };
        let mut high = ok;
        high.position_error.z = 25.0;
        assert!(!high.crashed(&original));
    }

    #[test]
    fn observation_is_body_frame_and_clipped() {
        // Yawed 90 degrees right (facing east), 3 m north of the target: north is the body's
        // left (-y), so the body-frame error (position - target) is (0, -3, 0).
        let s = FlightState {
            position_error: Vector3::new(3.0, 0.0, 0.0),
            velocity: Vector3::new(0.0, 9.0, 0.0),
            attitude: UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            ..FlightState::hovering()
        };
        let o = s.observe();
        assert!((o.body_position_error[1] + 3.0).abs() < 1e-12, "{o:?}");
        assert!(o.body_position_error[0].abs() < 1e-12);
        assert!(
            (o.body_velocity[0] - 5.0).abs() < 1e-12,
            "east velocity is forward, clipped"
        );
    }
}
