//! The airborne hover written once over any [`Scalar`]: the model's forces and moments, the
//! gusts and wind of the scenario seed, and the free body's integration as rapier's direct
//! path does it (semi-implicit Euler with rapier's gyroscopic correction), with the
//! observation, reward and crash rule of [`HoverEnv`](super::HoverEnv).
//!
//! Evaluated in `f64` it reproduces the rapier-stepped episode to f32 rounding (tested
//! against it); evaluated in [`Dual`](crate::autodiff::Dual) numbers it carries the
//! derivative of every state and reward with respect to the policy's parameters: the
//! analytic policy gradient, step by step from time 0 (the lecture's RTRL recursion).
//!
//! # Where the return is not differentiable
//! - A crash (or a non-finite state) ends the episode with a penalty per remaining step that
//!   does not depend on the parameters: the return's derivative is that of the rewards
//!   flown before it (the smooth part), and the episode reports the crash.
//! - The ground: contacts are not modelled here. Where rapier would hand the body to its
//!   full pipeline (the airframe could reach the ground within a substep) the episode stops
//!   with [`AirborneEpisode::reached_ground`] set and the return of the steps flown so far.
//! - Clips (controls, observations, saturations) pass the derivative of the side the value is
//!   on: 0 where clipped.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::config::HoverEnvConfig;
use super::disturbance::{Gusts, Wind};
use super::env::FlightStatus;
use super::flight::{FlightState, HoverObservation};
use super::rotation::{Quat, Vec3, add, cross, dot, mat_vec, scale, scale_by, sub};
use crate::autodiff::Scalar;

/// The body's state: world frame NED, absolute position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirborneState<S> {
    /// Centre of mass, world, m.
    pub position: Vec3<S>,
    /// Velocity, world, m/s.
    pub velocity: Vec3<S>,
    /// Angular velocity, world frame (rapier's convention), rad/s.
    pub angvel: Vec3<S>,
    /// Attitude: rotates body-frame vectors into the world frame.
    pub attitude: Quat<S>,
}

/// [`HoverObservation`] over any scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenericObservation<S> {
    /// (u, v, w), m/s, clipped to +-5.
    pub body_velocity: [S; 3],
    /// Position minus target rotated into the body frame, m, clipped to +-20.
    pub body_position_error: [S; 3],
    /// (p, q, r), rad/s, clipped to +-4 pi.
    pub body_rate: [S; 3],
    /// Attitude quaternion (x, y, z) with w >= 0.
    pub quaternion_xyz: [S; 3],
}

impl From<&HoverObservation> for GenericObservation<f64> {
    fn from(o: &HoverObservation) -> Self {
        Self {
            body_velocity: o.body_velocity,
            body_position_error: o.body_position_error,
            body_rate: o.body_rate,
            quaternion_xyz: o.quaternion_xyz,
        }
    }
}

/// How one generic episode went.
#[derive(Clone, Copy, Debug)]
pub struct AirborneEpisode<S> {
    /// Sum of the rewards (the crash penalty included, a constant).
    pub episode_return: S,
    /// How it ended: still `Flying` when it ran to its horizon or reached the ground.
    pub status: FlightStatus,
    /// Control steps flown without breaking the crash rule.
    pub flown_steps: u32,
    /// It stopped where rapier's full pipeline (contacts) would take over.
    pub reached_ground: bool,
    /// Sum over the flown steps of the squared position error at the step's end, m^2.
    pub sum_squared_position_m2: f64,
    /// The state when it ended.
    pub last: AirborneState<S>,
}

/// The hover environment's airborne dynamics, episode and scoring, over any scalar; built
/// by [`HoverEnv::airborne_model`](super::HoverEnv::airborne_model).
#[derive(Clone, Debug)]
pub struct AirborneModel {
    pub(crate) config: HoverEnvConfig,
    /// Inertia about the centre of mass, body frame, and its inverse (row-major).
    pub(crate) inertia: [[f64; 3]; 3],
    pub(crate) inv_inertia: [[f64; 3]; 3],
    /// The start as rapier holds it (its f32 pose, widened).
    pub(crate) start: AirborneState<f64>,
    /// World z from which rapier's pipeline takes over, before this substep's travel.
    pub(crate) ground_limit_z: f64,
    pub(crate) crash_penalty_per_step: f64,
    pub(crate) crash_tilt_cos: f64,
}

fn constant3<S: Scalar>(v: Vec3<f64>) -> Vec3<S> {
    v.map(S::constant)
}

impl AirborneModel {
    /// The environment's settings.
    pub fn config(&self) -> &HoverEnvConfig {
        &self.config
    }

    /// The start state, as constants of `S`.
    pub fn start<S: Scalar>(&self) -> AirborneState<S> {
        let s = &self.start;
        let q = s.attitude;
        AirborneState {
            position: constant3(s.position),
            velocity: constant3(s.velocity),
            angvel: constant3(s.angvel),
            attitude: Quat {
                w: S::constant(q.w),
                x: S::constant(q.x),
                y: S::constant(q.y),
                z: S::constant(q.z),
            },
        }
    }

    /// One physics substep at time `t` under `action` (clipped): the model's body-frame
    /// accelerations rotated to the world, gravity, the gyroscopic correction, then the pose
    /// from the new velocities, in the order of rapier's direct path.
    pub fn substep<S: Scalar>(
        &self,
        s: &mut AirborneState<S>,
        t: f64,
        action: [S; 4],
        noise: &[f64; 6],
        wind: &Wind,
    ) {
        let dt = self.config.substep_s();
        let to_body = s.attitude.conjugate();
        let [wind_n, wind_e] = wind.at(t);
        let body_wind = to_body.rotate(constant3([wind_n, wind_e, 0.0]));
        let body_vel = to_body.rotate(s.velocity);
        let body_rate = to_body.rotate(s.angvel);
        let (linear, angular) = self
            .config
            .model
            .accelerations(body_vel, body_rate, body_wind, action, noise);
        // force = m R linear and torque = R I angular, so rapier's accelerations are
        // R linear + g and (R I R^T)^-1 R I angular = R angular.
        let mut accel = s.attitude.rotate(linear);
        accel[2] = accel[2] + self.config.model.gravity;
        s.velocity = add(s.velocity, scale(accel, dt));
        let angvel = add(s.angvel, scale(s.attitude.rotate(angular), dt));
        s.angvel = self.gyroscopic(&s.attitude, angvel, dt);
        s.position = add(s.position, scale(s.velocity, dt));
        let turn = Quat::from_rotation_vector(scale(s.angvel, dt));
        s.attitude = turn.mul(&s.attitude).normalize();
    }

    /// rapier's explicit gyroscopic term with the angular momentum's norm preserved
    /// (`gyroscopic_corrected_angvel`), in the body frame.
    fn gyroscopic<S: Scalar>(&self, attitude: &Quat<S>, angvel: Vec3<S>, dt: f64) -> Vec3<S> {
        let w = attitude.conjugate().rotate(angvel);
        let momentum = mat_vec(&self.inertia, w);
        let total = sub(momentum, scale(cross(w, momentum), dt));
        let total_sq = dot(total, total);
        if total_sq.re() == 0.0 {
            return angvel;
        }
        let capped = scale_by(total, (dot(momentum, momentum) / total_sq).sqrt());
        attitude.rotate(mat_vec(&self.inv_inertia, capped))
    }

    /// The body rate (p, q, r).
    fn body_rate<S: Scalar>(s: &AirborneState<S>) -> Vec3<S> {
        s.attitude.conjugate().rotate(s.angvel)
    }

    /// The quaternion's vector part with the sign that makes w >= 0.
    fn quaternion_xyz<S: Scalar>(s: &AirborneState<S>) -> Vec3<S> {
        let v = s.attitude.vector();
        if s.attitude.w.re() < 0.0 {
            v.map(|c| -c)
        } else {
            v
        }
    }

    fn position_error<S: Scalar>(&self, s: &AirborneState<S>) -> Vec3<S> {
        sub(s.position, constant3(self.config.target_m))
    }

    /// What the controller sees (as [`FlightState::observe`]).
    pub fn observe<S: Scalar>(&self, s: &AirborneState<S>) -> GenericObservation<S> {
        let to_body = s.attitude.conjugate();
        let clip = |v: Vec3<S>, bound: f64| v.map(|c| c.clamp(-bound, bound));
        GenericObservation {
            body_velocity: clip(to_body.rotate(s.velocity), 5.0),
            body_position_error: clip(to_body.rotate(self.position_error(s)), 20.0),
            body_rate: clip(Self::body_rate(s), 4.0 * std::f64::consts::PI),
            quaternion_xyz: clip(Self::quaternion_xyz(s), 1.0),
        }
    }

    /// The per-step reward (as [`FlightState::reward`]).
    pub fn reward<S: Scalar>(&self, s: &AirborneState<S>) -> S {
        let v = s.velocity;
        let e = self.position_error(s);
        let r = Self::body_rate(s);
        let q = Self::quaternion_xyz(s);
        -(dot(v, v) + dot(e, e) + dot(r, r) + dot(q, q))
    }

    /// The state's values as the environment's [`FlightState`] (for the crash rule).
    pub fn flight_state<S: Scalar>(&self, s: &AirborneState<S>) -> FlightState {
        let re = |v: Vec3<S>| Vector3::new(v[0].re(), v[1].re(), v[2].re());
        let q = &s.attitude;
        let attitude =
            UnitQuaternion::new_unchecked(Quaternion::new(q.w.re(), q.x.re(), q.y.re(), q.z.re()));
        FlightState {
            position_error: re(self.position_error(s)),
            velocity: re(s.velocity),
            body_rate: re(Self::body_rate(s)),
            attitude,
        }
    }

    /// Whether rapier would step the coming substep through its full pipeline.
    fn near_ground<S: Scalar>(&self, s: &AirborneState<S>) -> bool {
        let travel = 2.0 * s.velocity[2].re().abs() * self.config.substep_s();
        s.position[2].re() + travel >= self.ground_limit_z
    }

    /// One episode of scenario `seed` under `policy` (observation in, unclipped controls out;
    /// give it fresh, its memory at rest), as [`HoverEnv`](super::HoverEnv) and
    /// [`run_episode`](crate::run_episode) fly it.
    pub fn fly<S: Scalar>(
        &self,
        seed: u64,
        mut policy: impl FnMut(&GenericObservation<S>) -> [S; 4],
    ) -> AirborneEpisode<S> {
        let c = &self.config;
        let mut gusts = Gusts::new(seed);
        let wind = Wind::sample(&c.wind, seed);
        let mut episode = AirborneEpisode {
            episode_return: S::constant(0.0),
            status: FlightStatus::Flying,
            flown_steps: 0,
            reached_ground: false,
            sum_squared_position_m2: 0.0,
            last: self.start(),
        };
        let mut observation = self.observe(&episode.last);
        let dt = c.substep_s();
        for step in 0..c.episode_steps {
            let remaining = f64::from(c.episode_steps - step);
            let action = policy(&observation);
            if !action.iter().all(|a| a.re().is_finite()) {
                return self.end(episode, FlightStatus::Diverged, remaining);
            }
            let action = action.map(|a| a.clamp(-1.0, 1.0));
            gusts.advance(&c.gusts);
            let t0 = f64::from(step) * c.control_period_s;
            for k in 0..c.substeps {
                if self.near_ground(&episode.last) {
                    episode.reached_ground = true;
                    return episode;
                }
                let t = t0 + f64::from(k) * dt;
                self.substep(&mut episode.last, t, action, &gusts.noise, &wind);
                let flight = self.flight_state(&episode.last);
                if !flight.is_finite() {
                    return self.end(episode, FlightStatus::Diverged, remaining);
                }
                if flight.crashed_within(&c.crash, self.crash_tilt_cos) {
                    return self.end(episode, FlightStatus::Crashed, remaining);
                }
            }
            episode.flown_steps += 1;
            let error = self.flight_state(&episode.last).position_error;
            episode.sum_squared_position_m2 += error.norm_squared();
            episode.episode_return += self.reward(&episode.last);
            observation = self.observe(&episode.last);
        }
        episode
    }

    /// Ends `episode` as `status`: the crash penalty for every step left, this one included.
    fn end<S: Scalar>(
        &self,
        mut episode: AirborneEpisode<S>,
        status: FlightStatus,
        remaining: f64,
    ) -> AirborneEpisode<S> {
        episode.status = status;
        episode.episode_return += S::constant(-self.crash_penalty_per_step * remaining);
        episode
    }
}
