//! The quadruped task: a URDF robot on a rapier multibody with a floating base, PD servos
//! with a torque-speed line, on flat or rough ground, as a Gymnasium-like [`Env`].
//!
//! Build once with [`QuadrupedEnv::new`]; every [`Env::reset`] clones the robot's sets from
//! the template and adds the scenario's ground (terrain and friction drawn from the seed).
//! An action is 12 joint position targets, legs in [`LegPosition::ALL`] order, three joints
//! each from the body outwards. The reward is forward progress (m) of the torso along the
//! walking direction at reset. A fall (torso roll or pitch past `fall.max_tilt_deg`, or the
//! hips below `fall.min_height_m`) or a divergence (NaN) terminates the episode; it never
//! panics.

mod build;
mod config;
mod geometry;

use kestrel_config::KeyError;
use rand::RngExt;
use rapier3d::prelude::*;

pub use build::{AUTO_KP_ERROR_RAD, BodyShapes, Servo};
pub use config::{FallConfig, Gain, QuadrupedConfig, ServoConfig};
pub use geometry::walking_direction;

use crate::env::{Env, Step};
use crate::seeding::{Stream, scenario_rng};
use crate::urdf::{self, LegPosition, Legs, LoadOptions, RobotModel, UrdfError};
use build::{Handles, RobotSets};

/// Why a quadruped env could not be built.
#[derive(Debug, thiserror::Error)]
pub enum QuadrupedError {
    /// The URDF is bad or not a usable quadruped.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// A config value is out of range (keys relative to the quadruped's section).
    #[error("quadruped config: {0}")]
    Config(#[from] KeyError),
}

/// What the controller sees after each step. Fixed-size: no allocation per step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadrupedObservation {
    /// Simulated time since reset, s.
    pub time: Real,
    /// World position of the torso (the centre of the hips), m.
    pub torso_position: [Real; 3],
    /// Orientation of the body frame (forward, left, up) in the world, quaternion x, y, z, w.
    pub torso_orientation: [Real; 4],
    /// Torso roll and pitch, rad.
    pub roll_pitch: [Real; 2],
    /// Torso linear velocity in the world, m/s.
    pub torso_linvel: [Real; 3],
    /// Torso angular velocity in the world, rad/s.
    pub torso_angvel: [Real; 3],
    /// Leg joint angles, rad (leg-major, [`LegPosition::ALL`] order).
    pub joint_positions: [Real; 12],
    /// Leg joint speeds, rad/s.
    pub joint_velocities: [Real; 12],
    /// Whether each foot bears load (the ground pushed on it in the last physics step).
    pub foot_contacts: [bool; 4],
}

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
}

/// The project's own Aibo (`assets/aibo.urdf`), built in so that benchmarks and examples run
/// from any directory.
pub const AIBO_URDF: &str = include_str!("../../../assets/aibo.urdf");

/// A robot prepared for simulation: the model, its legs, servos and the loader's warnings.
#[derive(Clone, Debug)]
pub struct QuadrupedRobot {
    /// The loaded URDF.
    pub model: RobotModel,
    /// Its legs and walking frame.
    pub legs: Legs,
    /// The 12 leg servos.
    pub servos: [Servo; 12],
    /// Everything noticed while loading and building.
    pub warnings: Vec<String>,
}

impl QuadrupedRobot {
    /// Load a URDF with the config's loader options and find its legs.
    pub fn load(
        path: impl AsRef<std::path::Path>,
        config: &QuadrupedConfig,
    ) -> Result<Self, QuadrupedError> {
        let options = LoadOptions {
            repair: config.repair,
            recompute_inertia: config.recompute_inertia,
        };
        let model = urdf::load(path, &options)?;
        Self::from_model(model, config)
    }

    /// The bundled Aibo ([`AIBO_URDF`]) under `config`'s loader options.
    pub fn aibo(config: &QuadrupedConfig) -> Result<Self, QuadrupedError> {
        let options = LoadOptions {
            repair: config.repair,
            recompute_inertia: config.recompute_inertia,
        };
        let model = urdf::load_str("assets/aibo.urdf", AIBO_URDF, &options)?;
        Self::from_model(model, config)
    }

    /// Find the legs of a loaded model and set up its servos.
    pub fn from_model(model: RobotModel, config: &QuadrupedConfig) -> Result<Self, QuadrupedError> {
        config.validate()?;
        let mut warnings = model.warnings.clone();
        let legs = urdf::find_legs(&model, config.forward, &mut warnings).map_err(|e| {
            UrdfError::Unusable {
                file: model.source.clone(),
                message: e.to_string(),
            }
        })?;
        let servos = build::servos(&model, &legs, config, &mut warnings)?;
        Ok(Self {
            model,
            legs,
            servos,
            warnings,
        })
    }
}

/// Running sums for [`EpisodeMetrics`].
#[derive(Clone, Copy, Debug, Default)]
struct Accumulators {
    slip_sum: Real,
    slip_samples: usize,
    saturated: usize,
    joint_substeps: usize,
    max_tilt: Real,
}

/// The quadruped environment.
pub struct QuadrupedEnv {
    robot: QuadrupedRobot,
    config: QuadrupedConfig,
    template: RobotSets,
    handles: Handles,
    /// Multibody link index of each leg joint, and its dof index in the generalized vectors.
    links: [usize; 12],
    dofs: [usize; 12],
    sets: RobotSets,
    ground: Vec<ColliderHandle>,
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    ccd: CCDSolver,
    soft_bodies: SoftBodySet,
    initial_joints: [Real; 12],
    /// The last control step's targets: the servos' velocity reference is their rate.
    previous_targets: Option<[Real; 12]>,
    gravity: Vector,
    time: Real,
    steps: usize,
    start: Vector,
    forward_world: Vector,
    done: bool,
    metrics: EpisodeMetrics,
    acc: Accumulators,
    warnings: Vec<String>,
}

impl QuadrupedEnv {
    /// Build the env: the robot's template world, once.
    pub fn new(robot: QuadrupedRobot, config: QuadrupedConfig) -> Result<Self, QuadrupedError> {
        config.validate()?;
        let mut warnings = robot.warnings.clone();
        let (template, handles) = build::build_sets(
            &robot.model,
            &robot.legs,
            &robot.servos,
            &config,
            &mut warnings,
        );
        let mut links = [0; 12];
        let mut dofs = [0; 12];
        for (i, h) in handles.joints.iter().enumerate() {
            if let Some((mb, link)) = template.multibodies.get(*h) {
                links[i] = link;
                dofs[i] = mb.link(link).map_or(0, |l| l.assembly_id());
            }
        }
        let params = IntegrationParameters {
            dt: config.dt,
            num_solver_iterations: config.solver_iterations,
            num_internal_pgs_iterations: config.pgs_iterations,
            ..Default::default()
        };
        let sets = template.clone();
        let mut env = Self {
            robot,
            config,
            template,
            handles,
            links,
            dofs,
            sets,
            ground: Vec::new(),
            pipeline: PhysicsPipeline::new(),
            params,
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            soft_bodies: SoftBodySet::new(),
            initial_joints: [0.0; 12],
            previous_targets: None,
            gravity: Vector::new(0.0, 0.0, -9.81),
            time: 0.0,
            steps: 0,
            start: Vector::ZERO,
            forward_world: Vector::X,
            done: true,
            metrics: EpisodeMetrics::default(),
            acc: Accumulators::default(),
            warnings,
        };
        env.reset(0);
        Ok(env)
    }

    /// Load `path` and build the env.
    pub fn from_urdf(
        path: impl AsRef<std::path::Path>,
        config: QuadrupedConfig,
    ) -> Result<Self, QuadrupedError> {
        let robot = QuadrupedRobot::load(path, &config)?;
        Self::new(robot, config)
    }

    /// The robot.
    pub fn robot(&self) -> &QuadrupedRobot {
        &self.robot
    }

    /// The config.
    pub fn config(&self) -> &QuadrupedConfig {
        &self.config
    }

    /// Loader and builder warnings.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The simulated bodies as a viewer draws them: the base, then three per leg
    /// (leg-major, [`LegPosition::ALL`] order, body outwards). Poses from [`Self::body_poses`].
    pub fn body_shapes(&self) -> Vec<BodyShapes> {
        build::body_shapes(&self.robot.model, &self.robot.legs)
    }

    /// World poses of the simulated bodies, in [`Self::body_shapes`] order.
    pub fn body_poses(&self) -> [Pose; 13] {
        self.handles.bodies.map(|h| *self.sets.bodies[h].position())
    }

    /// The joint angles the robot starts each episode in (e.g. the gait's first posture);
    /// taken by the next reset.
    pub fn set_initial_joints(&mut self, q: [Real; 12]) {
        self.initial_joints = q;
    }

    /// Whether the episode has ended (terminated or truncated).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The damping vector of the robot's multibody: 6 floating-base dofs, then the joints.
    /// Exposed so tests can check the base's stays zero.
    pub fn multibody_damping(&self) -> Vec<Real> {
        self.sets
            .multibodies
            .get(self.handles.joints[0])
            .map(|(mb, _)| mb.damping().iter().copied().collect())
            .unwrap_or_default()
    }

    /// Rotate the torso by `roll`, `pitch` (rad) about its own forward and left axes, keeping
    /// the hips' position: a test hook for the fall rule.
    pub fn tilt_torso(&mut self, roll: Real, pitch: Real) {
        let f = self.robot.legs.frame;
        let hips = self.robot.legs.hip_centre();
        let Some((mb, _)) = self.sets.multibodies.get_mut(self.handles.joints[0]) else {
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
        disp[..3].copy_from_slice(&[dt.x, dt.y, dt.z]);
        disp[3..6].copy_from_slice(&[scaled.x, scaled.y, scaled.z]);
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&self.sets.bodies, false);
        mb.update_rigid_bodies(&mut self.sets.bodies, true);
    }

    /// Torso state: hip centre in the world, body-frame rotation, roll, pitch.
    fn torso(&self) -> (Vector, Rotation, Real, Real) {
        let base = &self.sets.bodies[self.handles.base];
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

    fn observe(&self) -> QuadrupedObservation {
        let (centre, rot, roll, pitch) = self.torso();
        let base = &self.sets.bodies[self.handles.base];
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
        if let Some((mb, _)) = self.sets.multibodies.get(self.handles.joints[0]) {
            let vel = mb.generalized_velocity();
            for i in 0..12 {
                if let Some(link) = mb.link(self.links[i]) {
                    obs.joint_positions[i] = link.joint.coords()[3];
                }
                obs.joint_velocities[i] = vel[self.dofs[i]];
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
    fn foot_in_contact(&self, leg: usize) -> bool {
        self.ground.iter().any(|g| {
            self.narrow_phase
                .contact_pair(self.handles.feet[leg], *g)
                .is_some_and(|p| p.total_impulse_magnitude() > 0.0)
        })
    }

    /// Whether the multibody's velocities and the base pose are finite and sane.
    fn state_is_finite(&self) -> bool {
        let base = self.sets.bodies[self.handles.base].position();
        if !base.is_finite() || base.translation.length() > 1.0e4 {
            return false;
        }
        self.sets
            .multibodies
            .get(self.handles.joints[0])
            .is_none_or(|(mb, _)| {
                mb.generalized_velocity()
                    .iter()
                    .all(|v| v.is_finite() && v.abs() < 1.0e6)
                    && mb.links().all(|l| {
                        let c = l.joint.coords();
                        (0..6).all(|k| c[k].is_finite())
                    })
            })
    }

    /// The servos' velocity reference for this control step's `targets`: how fast the
    /// targets moved since the last control step (their rate over one control period), at
    /// most each servo's no-load speed (no servo is asked to outrun itself, however far a
    /// target jumps), or zero where that is unknown (the first step, a non-finite target) or
    /// the servos track position only (`servo.velocity_feedforward` off).
    fn velocity_reference(&mut self, targets: &[Real; 12]) -> [Real; 12] {
        let mut reference = [0.0; 12];
        if !self.config.servo.velocity_feedforward {
            return reference;
        }
        if let Some(previous) = self.previous_targets {
            let rate = 1.0 / self.config.control_dt();
            for (i, r) in reference.iter_mut().enumerate() {
                let servo = &self.robot.servos[i];
                let [now, before] = [targets[i], previous[i]].map(|q| servo.clamp(q));
                let v = ((now - before) * rate)
                    .max(-servo.velocity)
                    .min(servo.velocity);
                *r = if v.is_finite() { v } else { 0.0 };
            }
        }
        self.previous_targets = Some(*targets);
        reference
    }

    /// Set the motors' targets, their velocity `reference` and the servo torque available at
    /// the current joint speeds.
    // Joint i indexes five parallel arrays (targets, references, servos, links, dofs).
    #[allow(clippy::needless_range_loop)]
    fn drive(&mut self, targets: &[Real; 12], reference: &[Real; 12]) {
        let servo_line = self.config.servo.enabled;
        let Some((mb, _)) = self.sets.multibodies.get_mut(self.handles.joints[0]) else {
            return;
        };
        for i in 0..12 {
            let s = self.robot.servos[i];
            let v = mb.generalized_velocity()[self.dofs[i]];
            let Some(link) = mb.link_mut(self.links[i]) else {
                continue;
            };
            let q = link.joint.coords()[3];
            let target = if targets[i].is_finite() {
                s.clamp(targets[i])
            } else {
                q
            };
            let torque = s.kp * (target - q) + s.kd * (reference[i] - v);
            // A DC servo's torque falls with back-EMF when driving along the motion; braking
            // against it keeps the full stall torque.
            let available = if servo_line && torque * v > 0.0 {
                s.effort * (1.0 - v.abs() / s.velocity).clamp(0.0, 1.0)
            } else {
                s.effort
            };
            let available = if available.is_finite() {
                available
            } else {
                0.0
            };
            if torque.abs() > available {
                self.acc.saturated += 1;
            }
            self.acc.joint_substeps += 1;
            link.joint
                .data
                .set_motor(JointAxis::AngX, target, reference[i], s.kp, s.kd)
                .set_motor_max_force(JointAxis::AngX, available);
        }
    }

    /// One physics step; `false` if rapier panicked (a state it cannot handle, which the
    /// finiteness checks did not foresee): the episode is then a diverged failure.
    fn physics_step(&mut self) -> bool {
        let sets = &mut self.sets;
        let pipeline = &mut self.pipeline;
        let (params, gravity) = (&self.params, self.gravity);
        let islands = &mut self.islands;
        let broad_phase = &mut self.broad_phase;
        let narrow_phase = &mut self.narrow_phase;
        let soft_bodies = &mut self.soft_bodies;
        let ccd = &mut self.ccd;
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pipeline.step(
                gravity,
                params,
                islands,
                broad_phase,
                narrow_phase,
                &mut sets.bodies,
                &mut sets.colliders,
                &mut sets.impulse_joints,
                &mut sets.multibodies,
                soft_bodies,
                ccd,
                &(),
                &(),
            );
        }))
        .is_ok()
    }

    fn record_slip(&mut self) {
        for l in 0..4 {
            if self.foot_in_contact(l) {
                let shin = &self.sets.bodies[self.handles.shins[l]];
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

    fn finish_metrics(&mut self, centre: Vector, fell: bool, diverged: bool) {
        let distance = if diverged {
            0.0
        } else {
            (centre - self.start).dot(self.forward_world)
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
        };
    }
}

impl Env for QuadrupedEnv {
    type Observation = QuadrupedObservation;
    type Action = [Real; 12];
    type Outcome = EpisodeMetrics;

    fn reset(&mut self, seed: u64) -> QuadrupedObservation {
        self.sets.clone_from(&self.template);
        self.islands = IslandManager::new();
        self.broad_phase = BroadPhaseBvh::new();
        self.narrow_phase = NarrowPhase::new();
        self.ccd = CCDSolver::new();
        self.pipeline = PhysicsPipeline::new();

        let mut rng = scenario_rng(seed, Stream::Friction);
        let [lo, hi] = self.config.friction;
        let friction = if hi > lo {
            rng.random_range(lo..=hi)
        } else {
            lo
        };
        self.ground.clear();
        for c in self.config.terrain.colliders(seed, friction) {
            self.ground.push(self.sets.colliders.insert(c));
        }
        // The scenario's friction is the foot-ground friction: rapier averages the two
        // colliders' coefficients by default, so give the robot's the same value.
        for (_, c) in self.sets.colliders.iter_mut() {
            c.set_friction(friction);
        }

        // Pose the robot: joints at the initial posture, feet just above the ground.
        let legs = &self.robot.legs;
        let mut q0 = self.initial_joints;
        let mut lowest = Real::INFINITY;
        for (l, leg) in legs.legs.iter().enumerate() {
            let q = leg.chain.clamp([q0[3 * l], q0[3 * l + 1], q0[3 * l + 2]]);
            q0[3 * l..3 * l + 3].copy_from_slice(&q);
            let foot = leg.chain.foot_position(q);
            lowest = lowest.min(foot.dot(legs.frame.up) - leg.foot_radius);
        }
        let ground_top = match self.config.terrain {
            crate::terrain::TerrainConfig::Flat => 0.0,
            crate::terrain::TerrainConfig::Rough { amplitude_m, .. } => 0.5 * amplitude_m,
        };
        let lift = ground_top - lowest + 0.002;
        if let Some((mb, _)) = self.sets.multibodies.get_mut(self.handles.joints[0]) {
            let mut disp = vec![0.0; mb.ndofs()];
            disp[2] = lift;
            for i in 0..12 {
                disp[self.dofs[i]] = q0[i];
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(&self.sets.bodies, false);
            mb.update_rigid_bodies(&mut self.sets.bodies, true);
        }
        self.time = 0.0;
        self.steps = 0;
        self.done = false;
        self.acc = Accumulators::default();
        self.previous_targets = None;
        let (centre, rot, _, _) = self.torso();
        self.start = centre;
        self.forward_world = walking_direction(rot);
        self.metrics = EpisodeMetrics::default();
        self.observe()
    }

    fn step(&mut self, action: &[Real; 12]) -> Step<QuadrupedObservation> {
        if self.done {
            return Step {
                observation: self.observe(),
                reward: 0.0,
                terminated: self.metrics.fell,
                truncated: !self.metrics.fell,
            };
        }
        let (before, _, _, _) = self.torso();
        let reference = self.velocity_reference(action);
        let mut state_finite = true;
        for _ in 0..self.config.control_substeps {
            // A non-finite state must not reach rapier again: its solver asserts on NaN.
            if !self.state_is_finite() {
                state_finite = false;
                break;
            }
            self.drive(action, &reference);
            if !self.physics_step() {
                state_finite = false;
                break;
            }
            self.record_slip();
        }
        state_finite &= self.state_is_finite();
        self.time += self.config.control_dt();
        self.steps += 1;
        let (centre, rot, roll, pitch) = self.torso();
        let diverged =
            !(state_finite && centre.is_finite() && rot.is_finite()) || centre.length() > 1.0e4;
        let tilt = roll.abs().max(pitch.abs());
        if tilt.is_finite() {
            self.acc.max_tilt = self.acc.max_tilt.max(tilt);
        }
        let fell = diverged
            || tilt > self.config.fall.max_tilt_deg.to_radians()
            || centre.z < self.config.fall.min_height_m;
        let truncated = !fell && self.steps >= self.config.episode_steps();
        let reward = if diverged {
            0.0
        } else {
            f64::from((centre - before).dot(self.forward_world))
        };
        if fell || truncated {
            self.done = true;
            self.finish_metrics(centre, fell, diverged);
        }
        let observation = if diverged {
            QuadrupedObservation {
                time: self.time,
                ..Default::default()
            }
        } else {
            self.observe()
        };
        Step {
            observation,
            reward,
            terminated: fell,
            truncated,
        }
    }

    /// The episode's metrics, filled in when it ends (terminated or truncated); all zero
    /// while it runs.
    fn outcome(&self) -> EpisodeMetrics {
        self.metrics
    }
}

/// Leg positions, re-exported for callers indexing actions.
pub const LEGS: [LegPosition; 4] = LegPosition::ALL;
