//! The hover environment: one rapier rigid body flown by the published model's forces.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use super::body::HelicopterBody;
use super::config::{HoverEnvConfig, Integrator};
use super::disturbance::{Gusts, Wind};
use super::flight::{FlightState, HoverObservation};
use crate::config_error::InvalidValue;
use crate::env::{Env, Step};

/// How the current episode stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlightStatus {
    /// Still flying.
    Flying,
    /// Broke the crash rule.
    Crashed,
    /// The simulation produced a non-finite state.
    Diverged,
}

/// Controls in the published order: aileron, elevator, rudder, collective, each in [-1, 1].
pub type HoverAction = [f64; 4];

/// The hover task as an [`Env`]: `reset(seed)` draws the episode's gusts and wind; `step`
/// applies one control action for one control period (`substeps` physics steps).
///
/// The rapier world is NED (x north, y east, z down, gravity +z), the frame of the published
/// model, so no conversion is needed between rapier and the model.
///
/// ```
/// use kestrel_sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig};
/// use kestrel_sim::Env;
///
/// let mut env = HoverEnv::new(&HelicopterBody::bundled(), HoverEnvConfig::default()).unwrap();
/// let _first = env.reset(42);
/// let hover_collective = 9.81 / 42.15;
/// let step = env.step(&[0.0, 0.0, 0.0, hover_collective]);
/// assert!(step.reward <= 0.0);
/// assert!(!step.terminated);
/// ```
pub struct HoverEnv {
    config: HoverEnvConfig,
    world: PhysicsWorld,
    handle: RigidBodyHandle,
    mass_kg: f64,
    inertia_kg_m2: Matrix3<f64>,
    crash_penalty_per_step: f64,
    gusts: Gusts,
    wind: Wind,
    steps_done: u32,
    status: FlightStatus,
}

impl HoverEnv {
    /// An environment flying `body` under `config`.
    pub fn new(body: &HelicopterBody, config: HoverEnvConfig) -> Result<Self, InvalidValue> {
        config.validate()?;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, config.model.gravity as f32);
        world.integration_parameters.dt = config.substep_s() as f32;
        let i = body.inertia_kg_m2.map(|v| v as f32);
        let mass_props = MassProperties::with_inertia_matrix(
            Vector::ZERO,
            body.mass_kg as f32,
            Matrix::from_cols_array(&[
                i[(0, 0)],
                i[(1, 0)],
                i[(2, 0)],
                i[(0, 1)],
                i[(1, 1)],
                i[(2, 1)],
                i[(0, 2)],
                i[(1, 2)],
                i[(2, 2)],
            ]),
        );
        let rigid_body = RigidBodyBuilder::dynamic()
            .additional_mass_properties(mass_props)
            .can_sleep(false)
            .build();
        let handle = world.insert_body(rigid_body);
        for (shape, pose) in &body.shapes {
            // Mass comes from the URDF's inertials alone, so the shapes carry none.
            let collider = ColliderBuilder::new(shape.clone())
                .position(*pose)
                .density(0.0)
                .build();
            world.insert_collider(collider, Some(handle));
        }
        // The pipeline would compute the mass properties on its first step; the direct
        // integrator never runs it, so compute them now.
        let PhysicsWorld {
            bodies, colliders, ..
        } = &mut world;
        bodies[handle].recompute_mass_properties_from_colliders(colliders);
        let crash_penalty_per_step = config.crash.penalty_per_step();
        let mut env = Self {
            config,
            world,
            handle,
            mass_kg: body.mass_kg,
            inertia_kg_m2: body.inertia_kg_m2,
            crash_penalty_per_step,
            gusts: Gusts::new(0),
            wind: Wind::Still,
            steps_done: 0,
            status: FlightStatus::Flying,
        };
        env.reset(0);
        Ok(env)
    }

    /// The settings this environment runs with.
    pub fn config(&self) -> &HoverEnvConfig {
        &self.config
    }

    /// How the current episode stands.
    pub fn status(&self) -> FlightStatus {
        self.status
    }

    /// Control steps taken in this episode.
    pub fn steps_done(&self) -> u32 {
        self.steps_done
    }

    /// Seconds since the episode started.
    pub fn time_s(&self) -> f64 {
        f64::from(self.steps_done) * self.config.control_period_s
    }

    /// The cost of one crashed step (the published crash penalty).
    pub fn crash_penalty_per_step(&self) -> f64 {
        self.crash_penalty_per_step
    }

    /// The current state, relative to the target.
    pub fn state(&self) -> FlightState {
        let body = &self.world.bodies[self.handle];
        let p = body.translation();
        let v = body.linvel();
        let w = body.angvel();
        let r = body.rotation();
        let attitude = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
            f64::from(r.w),
            f64::from(r.x),
            f64::from(r.y),
            f64::from(r.z),
        ));
        let target = Vector3::from(self.config.target_m);
        let world_rate = Vector3::new(f64::from(w.x), f64::from(w.y), f64::from(w.z));
        FlightState {
            position_error: Vector3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z)) - target,
            velocity: Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z)),
            body_rate: attitude.inverse() * world_rate,
            attitude,
        }
    }

    /// The world wind (north, east) right now, m/s.
    pub fn wind_now(&self) -> [f64; 2] {
        self.wind.at(self.time_s())
    }

    fn start_pose(&self) -> Pose {
        let [x, y, z] = std::array::from_fn(|i| {
            (self.config.target_m[i] + self.config.start_offset_m[i]) as f32
        });
        let [roll, pitch, yaw] = self.config.start_rpy_deg.map(|d| d.to_radians());
        let q = UnitQuaternion::from_euler_angles(roll, pitch, yaw).into_inner();
        Pose::from_parts(
            Vector::new(x, y, z),
            Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
        )
    }

    /// One physics substep at time `t` under `action` (already clipped).
    fn substep(&mut self, t: f64, action: HoverAction) {
        let state = self.state();
        let to_body = state.attitude.inverse();
        let [wind_n, wind_e] = self.wind.at(t);
        let body_wind = to_body * Vector3::new(wind_n, wind_e, 0.0);
        let (linear, angular) = self.config.model.accelerations(
            (to_body * state.velocity).into(),
            state.body_rate.into(),
            body_wind.into(),
            action,
            &self.gusts.noise,
        );
        // force = m * (linear terms), torque = I * (angular terms), both rotated to world.
        let force = state.attitude * (Vector3::from(linear) * self.mass_kg);
        let torque = state.attitude * (self.inertia_kg_m2 * Vector3::from(angular));
        let force = Vector::new(force.x as f32, force.y as f32, force.z as f32);
        let torque = Vector::new(torque.x as f32, torque.y as f32, torque.z as f32);
        match self.config.integrator {
            Integrator::Pipeline => {
                let body = &mut self.world.bodies[self.handle];
                // rapier keeps user forces until reset: replace, never accumulate.
                body.reset_forces(false);
                body.reset_torques(false);
                body.add_force(force, false);
                body.add_torque(torque, false);
                self.world.step();
            }
            Integrator::Direct => self.integrate_directly(force, torque),
        }
    }

    /// One substep through rapier's public integration functions, in the pipeline's order:
    /// forces (with gravity) into velocities, the gyroscopic correction of the angular
    /// velocity, then the pose from the new velocities (semi-implicit Euler).
    fn integrate_directly(&mut self, force: Vector, torque: Vector) {
        let dt = self.world.integration_parameters.dt;
        let gravity = self.world.gravity;
        let body = &mut self.world.bodies[self.handle];
        let mprops = body.mass_properties();
        let mut forces = RigidBodyForces {
            user_force: force,
            user_torque: torque,
            ..RigidBodyForces::default()
        };
        forces.compute_effective_force_and_torque(gravity, mprops.effective_mass());
        let vels = forces.integrate(dt, body.vels(), mprops);
        body.set_vels(vels, false);
        let vels = RigidBodyVelocity::new(vels.linvel, body.angvel_with_gyroscopic_forces(dt));
        let mut pose = vels.integrate(dt, body.position(), &body.local_center_of_mass());
        // Without renormalising, the quaternion drifts and the gyroscopic term goes wrong.
        pose.rotation = pose.rotation.normalize();
        body.set_vels(vels, false);
        body.set_position(pose, false);
    }
}

impl Env for HoverEnv {
    type Observation = HoverObservation;
    type Action = HoverAction;

    fn reset(&mut self, seed: u64) -> HoverObservation {
        let pose = self.start_pose();
        let body = &mut self.world.bodies[self.handle];
        body.set_position(pose, true);
        body.set_vels(RigidBodyVelocity::zero(), true);
        body.reset_forces(true);
        body.reset_torques(true);
        self.gusts = Gusts::new(seed);
        self.wind = Wind::sample(&self.config.wind, seed);
        self.steps_done = 0;
        self.status = FlightStatus::Flying;
        self.state().observe()
    }

    fn step(&mut self, action: &HoverAction) -> Step<HoverObservation> {
        assert!(
            self.status == FlightStatus::Flying && self.steps_done < self.config.episode_steps,
            "step() called on a finished episode; call reset() first"
        );
        let remaining = self.config.episode_steps - self.steps_done;
        self.steps_done += 1;
        // A non-finite action (a diverged controller) ends the episode as a divergence.
        if !action.iter().all(|a| a.is_finite()) {
            return self.end(FlightStatus::Diverged, remaining);
        }
        let action = action.map(|a| a.clamp(-1.0, 1.0));
        self.gusts.advance(&self.config.gusts);
        let dt = self.config.substep_s();
        let t0 = f64::from(self.steps_done - 1) * self.config.control_period_s;
        let mut state = self.state();
        // The crash rule is checked after every physics substep, as published.
        for k in 0..self.config.substeps {
            self.substep(t0 + f64::from(k) * dt, action);
            state = self.state();
            if !state.is_finite() {
                return self.end(FlightStatus::Diverged, remaining);
            }
            if state.crashed(&self.config.crash) {
                return self.end(FlightStatus::Crashed, remaining);
            }
        }
        Step {
            observation: state.observe(),
            reward: state.reward(),
            terminated: false,
            truncated: self.steps_done == self.config.episode_steps,
        }
    }
}

impl HoverEnv {
    /// Ends the episode: the crash penalty for every step left, this one included.
    fn end(&mut self, status: FlightStatus, remaining: u32) -> Step<HoverObservation> {
        self.status = status;
        let state = self.state();
        let observation = if state.is_finite() {
            state.observe()
        } else {
            HoverObservation::default()
        };
        Step {
            observation,
            reward: -self.crash_penalty_per_step * f64::from(remaining),
            terminated: true,
            truncated: false,
        }
    }
}
