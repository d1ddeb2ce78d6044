//! [`QuadrupedEnv`]: the robot's world built once, reset per scenario, stepped by joint
//! targets.

use kestrel_config::Valid;
use rand::RngExt;
use rapier3d::prelude::*;

use super::build::{self, Handles};
use super::metrics::Accumulators;
use super::{
    BodyShapes, EpisodeMetrics, QuadrupedConfig, QuadrupedError, QuadrupedObservation,
    QuadrupedRobot, walking_direction,
};
use crate::env::{Env, Step};
use crate::seeding::{Stream, scenario_rng};
use crate::world::SimWorld;

/// The quadruped environment.
pub struct QuadrupedEnv {
    pub(super) robot: QuadrupedRobot,
    pub(super) config: QuadrupedConfig,
    /// The robot (no ground) as built; every reset restores it and adds the scenario's ground.
    pub(super) world: SimWorld,
    pub(super) handles: Handles,
    /// Multibody link index of each leg joint, and its dof index in the generalized vectors
    /// (`None` for an absent slot: a leg without abduction).
    pub(super) links: [Option<usize>; 12],
    pub(super) dofs: [Option<usize>; 12],
    pub(super) ground: Vec<ColliderHandle>,
    pub(super) initial_joints: [Real; 12],
    /// The last control step's targets: the servos' velocity reference is their rate.
    pub(super) previous_targets: Option<[Real; 12]>,
    pub(super) time: Real,
    pub(super) steps: usize,
    pub(super) start: Vector,
    pub(super) forward_world: Vector,
    pub(super) done: bool,
    pub(super) metrics: EpisodeMetrics,
    pub(super) acc: Accumulators,
    pub(super) warnings: Vec<String>,
}

impl QuadrupedEnv {
    /// Build the env: the robot's template world, once.
    pub fn new(
        robot: QuadrupedRobot,
        config: Valid<QuadrupedConfig>,
    ) -> Result<Self, QuadrupedError> {
        let config = config.into_inner();
        let mut warnings = robot.warnings.clone();
        let (template, handles) =
            build::build_sets(&robot.model, &robot.legs, &robot.servos, &mut warnings);
        let mut links = [None; 12];
        let mut dofs = [None; 12];
        for (i, h) in handles.joints.iter().enumerate() {
            if let Some((mb, link)) = h.and_then(|h| template.multibodies.get(h)) {
                links[i] = Some(link);
                dofs[i] = Some(mb.link(link).map_or(0, |l| l.assembly_id()));
            }
        }
        let physics = PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -9.81),
            integration_parameters: IntegrationParameters {
                dt: config.dt,
                num_solver_iterations: config.solver_iterations,
                num_internal_pgs_iterations: config.pgs_iterations,
                ..Default::default()
            },
            bodies: template.bodies,
            colliders: template.colliders,
            impulse_joints: template.impulse_joints,
            multibody_joints: template.multibodies,
            ..PhysicsWorld::new()
        };
        let mut env = Self {
            robot,
            config,
            world: SimWorld::seal(physics),
            handles,
            links,
            dofs,
            ground: Vec::new(),
            initial_joints: [0.0; 12],
            previous_targets: None,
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
        config: Valid<QuadrupedConfig>,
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
        super::bodies::body_shapes(&self.robot.model, &self.robot.legs)
    }

    /// World poses of the simulated bodies, in [`Self::body_shapes`] order.
    pub fn body_poses(&self) -> [Pose; 13] {
        let bodies = &self.world.physics().bodies;
        self.handles.bodies.map(|h| *bodies[h].position())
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
        self.world
            .physics()
            .multibody_joints
            .get(self.handles.multibody)
            .map(|(mb, _)| mb.damping().iter().copied().collect())
            .unwrap_or_default()
    }

    /// One physics step; `false` if rapier panicked (a state it cannot handle, which the
    /// finiteness checks did not foresee): the episode is then a diverged failure.
    pub(super) fn physics_step(&mut self) -> bool {
        self.world.step().is_ok()
    }
}

impl Env for QuadrupedEnv {
    type Observation = QuadrupedObservation;
    type Action = [Real; 12];
    type Outcome = EpisodeMetrics;

    fn reset(&mut self, seed: u64) -> QuadrupedObservation {
        self.world.restore();
        let physics = self.world.physics_mut();

        let mut rng = scenario_rng(seed, Stream::Friction);
        let [lo, hi] = self.config.friction;
        let friction = if hi > lo {
            rng.random_range(lo..=hi)
        } else {
            lo
        };
        self.ground.clear();
        for c in self.config.terrain.colliders(seed, friction) {
            self.ground.push(physics.colliders.insert(c));
        }
        // The scenario's friction is the foot-ground friction: rapier averages the two
        // colliders' coefficients by default, so give the robot's the same value.
        for (_, c) in physics.colliders.iter_mut() {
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
        let physics = self.world.physics_mut();
        if let Some((mb, _)) = physics.multibody_joints.get_mut(self.handles.multibody) {
            let mut disp = vec![0.0; mb.ndofs()];
            disp[super::BASE_HEIGHT] = lift;
            for (dof, q) in self.dofs.iter().zip(q0) {
                if let Some(dof) = dof {
                    disp[*dof] = q;
                }
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(&physics.bodies, false);
            mb.update_rigid_bodies(&mut physics.bodies, true);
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
        let (before, before_rotation, _, _) = self.torso();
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
            self.record_power();
        }
        state_finite &= self.state_is_finite();
        self.time += self.config.control_dt();
        self.steps += 1;
        let (centre, rot, roll, pitch) = self.torso();
        let diverged =
            !(state_finite && centre.is_finite() && rot.is_finite()) || centre.length() > 1.0e4;
        if !diverged {
            self.acc
                .travel
                .record_step(before, before_rotation, centre, rot);
        }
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
