//! The hover environment: one rapier rigid body flown by the published model's forces.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use super::airborne::{AirborneModel, AirborneState};
use super::body::HelicopterBody;
use super::config::{HoverEnvConfig, Integrator};
use super::disturbance::{Gusts, Wind};
use super::flight::{FlightState, HoverObservation};
use super::rotation::Quat;
use super::world::{HeliWorld, PhysicsPath};
use crate::env::{Env, Step};
use kestrel_config::{KeyError, Valid};

/// How the current episode stands.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FlightStatus {
    /// Still flying.
    #[default]
    Flying,
    /// Broke the crash rule.
    Crashed,
    /// The simulation produced a non-finite state.
    Diverged,
}

/// What one hover episode measured: [`HoverEnv`]'s [`Env::Outcome`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HoverOutcome {
    /// How the episode ended (or stands).
    pub status: FlightStatus,
    /// Control steps flown without breaking the crash rule.
    pub flown_steps: u32,
    /// Sum over the flown steps of the squared position error at the step's end, m^2.
    pub sum_squared_position_m2: f64,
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
/// use kestrel_config::Validate;
/// use kestrel_sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig};
/// use kestrel_sim::Env;
///
/// let config = HoverEnvConfig::default().validated().unwrap();
/// let mut env = HoverEnv::new(&HelicopterBody::bundled(), config).unwrap();
/// let _first = env.reset(42);
/// let hover_collective = 9.81 / 42.15;
/// let step = env.step(&[0.0, 0.0, 0.0, hover_collective]);
/// assert!(step.reward <= 0.0);
/// assert!(!step.terminated);
/// ```
///
/// It takes only a checked config:
///
/// ```compile_fail
/// use kestrel_sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig};
///
/// let config = HoverEnvConfig { substeps: 0, ..HoverEnvConfig::default() };
/// let env = HoverEnv::new(&HelicopterBody::bundled(), config);
/// ```
pub struct HoverEnv {
    config: HoverEnvConfig,
    world: HeliWorld,
    mass_kg: f64,
    inertia_kg_m2: Matrix3<f64>,
    crash_penalty_per_step: f64,
    /// The crash rule's tilt bound as the smallest allowed |q_w|, computed once: a cosine
    /// every substep cost as much as the rest of the crash rule.
    crash_tilt_cos: f64,
    gusts: Gusts,
    wind: Wind,
    steps_done: u32,
    pipeline_substeps: u32,
    outcome: HoverOutcome,
}

impl HoverEnv {
    /// An environment flying `body` under `config`, checked where it was built; refused
    /// only where the ground (`ground_depth_m`) would cut through the airframe at the start,
    /// which depends on the airframe.
    ///
    /// The rapier world is built here, once; [`reset`](Env::reset) restores it, so one
    /// environment can fly any number of episodes, each as if in a fresh world.
    pub fn new(body: &HelicopterBody, config: Valid<HoverEnvConfig>) -> Result<Self, KeyError> {
        let config = config.into_inner();
        let ground_z = config.target_m[2] + config.ground_depth_m;
        let world = HeliWorld::new(
            body,
            config.model.gravity as f32,
            config.substep_s() as f32,
            ground_z as f32,
        );
        let start_z = config.target_m[2] + config.start_offset_m[2];
        if start_z + f64::from(world.reach_m()) >= ground_z {
            return Err(KeyError::new(
                "ground_depth_m",
                format!(
                    "must be deep enough that the helicopter starts above the ground (its shapes reach \
                     {:.2} m from its centre of mass; got {} m below the target, start \
                     {} m below it)",
                    world.reach_m(),
                    config.ground_depth_m,
                    config.start_offset_m[2]
                ),
            ));
        }
        let crash_penalty_per_step = config.crash.penalty_per_step();
        let crash_tilt_cos = config.crash.min_abs_qw();
        let mut env = Self {
            config,
            world,
            mass_kg: body.mass_kg,
            inertia_kg_m2: body.inertia_kg_m2,
            crash_penalty_per_step,
            crash_tilt_cos,
            gusts: Gusts::new(0),
            wind: Wind::Still,
            steps_done: 0,
            pipeline_substeps: 0,
            outcome: HoverOutcome::default(),
        };
        env.reset(0);
        Ok(env)
    }

    /// Physics substeps of this episode that ran through rapier's full pipeline (every one
    /// with `integrator = "pipeline"`; with `"direct"`, those near the ground).
    pub fn pipeline_substeps(&self) -> u32 {
        self.pipeline_substeps
    }

    /// Constraint solver iterations of the pipeline steps.
    pub fn solver_iterations(&self) -> usize {
        self.world.solver_iterations()
    }

    /// The settings this environment runs with.
    pub fn config(&self) -> &HoverEnvConfig {
        &self.config
    }

    /// How the current episode stands.
    pub fn status(&self) -> FlightStatus {
        self.outcome.status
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
        let body = self.world.body();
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

    /// This environment's airborne dynamics over any scalar (for the analytic gradient):
    /// the same model, airframe, start, scenario streams and scoring.
    pub fn airborne_model(&self) -> AirborneModel {
        let pose = self.start_pose();
        let (p, r) = (pose.translation, pose.rotation);
        let attitude = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
            f64::from(r.w),
            f64::from(r.x),
            f64::from(r.y),
            f64::from(r.z),
        ));
        let rows = |m: &Matrix3<f64>| std::array::from_fn(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]);
        let inverse = self
            .inertia_kg_m2
            .try_inverse()
            .expect("the body's inertia is positive definite (checked when loaded)");
        AirborneModel {
            config: self.config.clone(),
            inertia: rows(&self.inertia_kg_m2),
            inv_inertia: rows(&inverse),
            start: AirborneState {
                position: [f64::from(p.x), f64::from(p.y), f64::from(p.z)],
                velocity: [0.0; 3],
                angvel: [0.0; 3],
                attitude: Quat {
                    w: attitude.w,
                    x: attitude.i,
                    y: attitude.j,
                    z: attitude.k,
                },
            },
            ground_limit_z: f64::from(self.world.ground_limit_z()),
            crash_penalty_per_step: self.crash_penalty_per_step,
            crash_tilt_cos: self.crash_tilt_cos,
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

    /// One physics substep at time `t` under `action` (already clipped), from `state`
    /// (what [`state`](Self::state) returns now: the caller has it from the last check).
    fn substep(&mut self, t: f64, action: HoverAction, state: &FlightState) {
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
        let allow_direct = self.config.integrator == Integrator::Direct;
        if self.world.advance(force, torque, allow_direct) == PhysicsPath::Pipeline {
            self.pipeline_substeps += 1;
        }
    }
}

impl Env for HoverEnv {
    type Observation = HoverObservation;
    type Action = HoverAction;
    type Outcome = HoverOutcome;

    fn reset(&mut self, seed: u64) -> HoverObservation {
        let pose = self.start_pose();
        self.world.reset(pose);
        self.pipeline_substeps = 0;
        self.gusts = Gusts::new(seed);
        self.wind = Wind::sample(&self.config.wind, seed);
        self.steps_done = 0;
        self.outcome = HoverOutcome::default();
        self.state().observe()
    }

    fn step(&mut self, action: &HoverAction) -> Step<HoverObservation> {
        assert!(
            self.outcome.status == FlightStatus::Flying
                && self.steps_done < self.config.episode_steps,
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
            self.substep(t0 + f64::from(k) * dt, action, &state);
            state = self.state();
            if !state.is_finite() {
                return self.end(FlightStatus::Diverged, remaining);
            }
            if state.crashed_within(&self.config.crash, self.crash_tilt_cos) {
                return self.end(FlightStatus::Crashed, remaining);
            }
        }
        self.outcome.flown_steps += 1;
        self.outcome.sum_squared_position_m2 += state.position_error.norm_squared();
        Step {
            observation: state.observe(),
            reward: state.reward(),
            terminated: false,
            truncated: self.steps_done == self.config.episode_steps,
        }
    }

    fn outcome(&self) -> HoverOutcome {
        self.outcome
    }
}

impl HoverEnv {
    /// Ends the episode: the crash penalty for every step left, this one included.
    fn end(&mut self, status: FlightStatus, remaining: u32) -> Step<HoverObservation> {
        self.outcome.status = status;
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

#[cfg(test)]
mod tests {
    use super::*;
    use kestrel_config::Validate;

    /// Ground 3 m below the target, and a crash rule loose enough that only the ground can
    /// stop a falling helicopter.
    fn low_ground(integrator: Integrator) -> HoverEnvConfig {
        let mut config = HoverEnvConfig {
            integrator,
            ground_depth_m: 3.0,
            episode_steps: 40,
            ..HoverEnvConfig::default()
        };
        config.gusts.scale = 0.0;
        config.crash.check_altitude = false;
        config.crash.max_velocity_m_s = 100.0;
        config.crash.max_rate_rad_s = 100.0;
        config.crash.max_tilt_deg = 179.0;
        config
    }

    const HOVER: HoverAction = [0.02, 0.0, 0.0, 9.81 / 42.15];
    /// No collective: the helicopter falls.
    const DROP: HoverAction = [0.0; 4];

    /// Flies `action` for the whole episode: each step's position (exact f32 bits) and
    /// whether it ran to the end.
    fn fly(env: &mut HoverEnv, seed: u64, action: HoverAction) -> (Vec<[u32; 3]>, bool) {
        env.reset(seed);
        let mut positions = Vec::new();
        loop {
            let step = env.step(&action);
            let p = env.world.body().translation();
            positions.push([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]);
            if step.terminated || step.truncated {
                return (positions, step.truncated);
            }
        }
    }

    #[test]
    fn a_helicopter_dropping_onto_the_ground_switches_to_the_pipeline_and_lands_on_it() {
        for integrator in [Integrator::Direct, Integrator::Pipeline] {
            let config = low_ground(integrator);
            let ground_z = config.ground_depth_m as f32;
            let mut env =
                HoverEnv::new(&HelicopterBody::bundled(), config.validated().unwrap()).unwrap();
            let (positions, completed) = fly(&mut env, 1, DROP);
            assert!(
                completed,
                "{integrator:?}: the loose crash rule never fired"
            );
            // Falling 4 s from rest would take it ~70 m down; the ground stops it at 3 m.
            let lowest = positions
                .iter()
                .map(|p| f32::from_bits(p[2]))
                .fold(f32::MIN, f32::max);
            let z = env.world.body().translation().z;
            let vz = env.world.body().linvel().z;
            assert!(
                lowest < ground_z,
                "{integrator:?}: fell through, z = {lowest}"
            );
            assert!(
                z > ground_z - env.world.reach_m() - 0.1,
                "{integrator:?}: resting above its shapes' reach: z = {z}"
            );
            assert!(vz.abs() < 0.5, "{integrator:?}: still moving at {vz} m/s");
            let substeps = 40 * env.config().substeps;
            match integrator {
                Integrator::Pipeline => assert_eq!(env.pipeline_substeps(), substeps),
                // It starts airborne on the direct path, then the pipeline takes over.
                Integrator::Direct => {
                    let n = env.pipeline_substeps();
                    assert!(n > 0 && n < substeps, "{n} pipeline substeps");
                }
            }
        }
    }

    #[test]
    fn a_hovering_helicopter_stays_on_the_direct_path() {
        let config = HoverEnvConfig::default().validated().unwrap();
        let mut env = HoverEnv::new(&HelicopterBody::bundled(), config).unwrap();
        let (positions, _) = fly(&mut env, 2, HOVER);
        assert!(positions.len() > 10);
        assert_eq!(env.pipeline_substeps(), 0);
    }

    #[test]
    fn a_reused_env_flies_exactly_what_a_fresh_one_does() {
        let body = HelicopterBody::bundled();
        for integrator in [Integrator::Direct, Integrator::Pipeline] {
            let mut config = low_ground(integrator);
            config.gusts.scale = 1.0;
            let config = config.validated().unwrap();
            let fresh = |seed, action| {
                let mut env = HoverEnv::new(&body, config.clone()).unwrap();
                fly(&mut env, seed, action)
            };
            let mut reused = HoverEnv::new(&body, config.clone()).unwrap();
            // Landings leave contacts and solver warm starts behind; reset must drop them.
            for (seed, action) in [(5, DROP), (6, HOVER), (5, DROP), (7, DROP), (6, HOVER)] {
                assert_eq!(
                    fly(&mut reused, seed, action),
                    fresh(seed, action),
                    "{integrator:?}, seed {seed}"
                );
            }
        }
    }

    #[test]
    fn a_ground_above_the_start_is_refused() {
        let config = HoverEnvConfig {
            ground_depth_m: 0.1,
            ..HoverEnvConfig::default()
        };
        let e = HoverEnv::new(&HelicopterBody::bundled(), config.validated().unwrap())
            .err()
            .expect("refused");
        assert_eq!(e.key, "ground_depth_m");
    }
}
