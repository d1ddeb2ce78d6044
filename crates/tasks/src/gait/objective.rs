//! The gait search objective: a [`GaitLocus`] trotting the robot, scored by forward speed
//! or by how closely it holds a commanded velocity ([`velocity`](super::velocity)).

use kestrel_config::Valid;
use kestrel_optim::{Objective, Rollout, RolloutStatus};
use kestrel_policies::gait::GaitError;
use kestrel_policies::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::{EnvPool, Observer, run_episode};

use super::config::{GaitObjectiveSection, GaitPolicySection};
use super::velocity::{Commanded, VelocityWeights, velocity_score};

/// Slots of a gait rollout's [`Rollout::metrics`].
pub mod metric {
    /// Forward speed over the simulated time, m/s.
    pub const SPEED_M_S: usize = 0;
    /// Mean horizontal speed of the loaded feet's contact points, m/s.
    pub const FOOT_SLIP_M_S: usize = 1;
    /// Fraction of joint-substeps the servos were saturated.
    pub const SATURATION: usize = 2;
    /// Largest torso roll or pitch, degrees.
    pub const MAX_TILT_DEG: usize = 3;
    /// Forward distance, m.
    pub const DISTANCE_M: usize = 4;
    /// The gait's peak commanded joint speed over the servo's no-load speed.
    pub const SERVO_DEMAND: usize = 5;
    /// Distance along the torso's own heading, m.
    pub const HEADING_DISTANCE_M: usize = 6;
    /// Displacement normal to the torso's heading (left positive), m.
    pub const SIDEWAYS_M: usize = 7;
    /// Heading change (counter-clockwise positive), rad.
    pub const HEADING_CHANGE_RAD: usize = 8;
    /// Positive mechanical work of the joint motors, J.
    pub const POSITIVE_WORK_J: usize = 9;
    /// Simulated time, s (shorter than the episode when it fell).
    pub const TIME_S: usize = 10;
    /// Curvature of the circle fitted to the torso's path, 1/m (counter-clockwise
    /// positive; 0 straight).
    pub const PATH_CURVATURE_PER_M: usize = 11;
}

/// Target samples per period for [`servo_demand`].
const DEMAND_SAMPLES: usize = 50;

/// What `controller`'s loci ask of `robot`'s servos: the largest ratio, over joints and one
/// period, of the commanded joint speed to the servo's no-load speed. Above 1 no servo can
/// follow; well below it the servo keeps torque in hand (the torque-speed line).
pub fn servo_demand(controller: &GaitController, robot: &QuadrupedRobot) -> f32 {
    controller
        .peak_target_speeds(DEMAND_SAMPLES)
        .iter()
        .zip(&robot.servos)
        .filter(|(_, servo)| !servo.is_absent())
        .map(|(v, servo)| v / servo.velocity)
        .fold(0.0, f32::max)
}

/// What one gait episode did, or why it could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum GaitEpisode {
    /// It ran: what the env measured, and the gait's [`servo_demand`].
    Ran(EpisodeMetrics, f32),
    /// The parameters are not a valid gait (IK out of reach, bounds): scored as a fall.
    Invalid(GaitError),
}

/// The gait objective for one robot under one set of simulation settings.
///
/// Its episodes reuse worlds from a pool (one per concurrent worker, built once, reset by
/// cloning the robot's template): sound because a reset restores everything an episode
/// depends on, the initial posture included.
pub struct GaitObjective {
    robot: QuadrupedRobot,
    env: Valid<QuadrupedConfig>,
    policy: GaitPolicySection,
    objective: GaitObjectiveSection,
    pool: EnvPool<QuadrupedEnv>,
}

impl GaitObjective {
    /// `robot` under `env`, driven as `policy` says, scored by `objective`.
    pub fn new(
        robot: QuadrupedRobot,
        env: Valid<QuadrupedConfig>,
        policy: GaitPolicySection,
        objective: GaitObjectiveSection,
    ) -> Self {
        let pool = {
            let (robot, env) = (robot.clone(), env.clone());
            EnvPool::new(move || {
                QuadrupedEnv::new(robot.clone(), env.clone())
                    .expect("the same robot and config built an env before")
            })
        };
        Self {
            robot,
            env,
            policy,
            objective,
            pool,
        }
    }

    /// The robot.
    pub fn robot(&self) -> &QuadrupedRobot {
        &self.robot
    }

    /// The simulation settings.
    pub fn env_config(&self) -> &Valid<QuadrupedConfig> {
        &self.env
    }

    /// A fresh environment (the pool's are reused).
    pub fn env(&self) -> QuadrupedEnv {
        QuadrupedEnv::new(self.robot.clone(), self.env.clone())
            .expect("the same robot and config built an env before")
    }

    /// The controller for `params`, or why they are not a valid gait: walking the
    /// commanded turn, if one is ([`GaitController::with_turn`]).
    pub fn controller(&self, params: &[f64]) -> Result<GaitController, GaitError> {
        let mut a = [0.0; 12];
        for (dst, src) in a.iter_mut().zip(params) {
            *dst = *src as f32;
        }
        let mut controller = GaitController::new(&self.robot.legs, GaitLocus::from_array(a))?;
        if let Some(c) = self.commanded(params) {
            controller = controller.with_turn(c.curvature_per_m() as f32);
        }
        Ok(match self.policy.target_speed_limits(&self.robot.servos) {
            Some(limits) => controller.with_target_speed_limits(limits),
            None => controller,
        })
    }

    /// Runs one episode of `params` on scenario `seed` on a pooled world, shown to
    /// `observer`.
    pub fn episode<W: Observer<QuadrupedEnv>>(
        &self,
        params: &[f64],
        seed: u64,
        observer: &mut W,
    ) -> GaitEpisode {
        self.pool.with(|env| self.walk(env, params, seed, observer))
    }

    /// [`episode`](Self::episode) on a given world.
    pub fn walk<W: Observer<QuadrupedEnv>>(
        &self,
        env: &mut QuadrupedEnv,
        params: &[f64],
        seed: u64,
        observer: &mut W,
    ) -> GaitEpisode {
        let mut controller = match self.controller(params) {
            Ok(c) => c,
            Err(e) => return GaitEpisode::Invalid(e),
        };
        // Start standing in the gait's first posture, as a robot does before it sets off,
        // rather than on straight legs it would spend the first steps crouching from.
        let demand = servo_demand(&controller, &self.robot);
        env.set_initial_joints(controller.starting_posture());
        GaitEpisode::Ran(
            run_episode(env, seed, &mut controller, observer).outcome,
            demand,
        )
    }

    /// The command for the gait `params` (`objective.kind = "velocity"`; a Froude number
    /// becomes a speed at the gait's hip height), or `None` for the max-speed objective.
    pub fn commanded(&self, params: &[f64]) -> Option<Commanded> {
        let command = self.objective.command()?;
        Some(command.for_hip_height(super::gait_point(params).hip_height_m()))
    }

    /// The velocity score's weights for this robot (`objective.scale_to_robot` applied).
    pub fn velocity_weights(&self) -> VelocityWeights {
        let o = &self.objective;
        VelocityWeights {
            speed_error: o.speed_error_weight,
            yaw_rate_error_m: o.yaw_rate_error_weight_m
                * o.length_scale(self.robot.legs.leg_length()),
            turning_radius_error: o.turning_radius_error_weight,
            cost_of_transport: o.cost_of_transport_penalty,
            mass_kg: f64::from(self.robot.model.mass()),
        }
    }

    /// The search's score of an episode: forward distance over the full episode time
    /// (so a fall also loses the distance it did not walk), or with a velocity `commanded`
    /// how closely it held it ([`velocity_score`]), minus the fall, saturation, slip, servo
    /// demand and tilt penalties ([`GaitObjectiveSection`]).
    pub fn episode_score(&self, episode: &GaitEpisode, commanded: Option<&Commanded>) -> f64 {
        let o = &self.objective;
        let k = self.speed_scale();
        match episode {
            GaitEpisode::Ran(m, demand) => {
                let episode_s = f64::from(self.env.episode_s);
                let speed = match commanded {
                    None => f64::from(m.distance_m) / episode_s,
                    Some(c) => velocity_score(m, episode_s, c, &self.velocity_weights()),
                };
                let fall = if m.fell { k * o.fall_penalty_m_s } else { 0.0 };
                let saturated = (f64::from(m.saturation) - o.saturation_allowance).max(0.0);
                let slipping = (f64::from(m.foot_slip_m_s) - k * o.slip_allowance_m_s).max(0.0);
                let demanding = (f64::from(*demand) - o.servo_demand_allowance).max(0.0);
                let tilting = (f64::from(m.max_tilt_deg) - o.tilt_allowance_deg).max(0.0);
                speed
                    - fall
                    - k * o.saturation_penalty_m_s * saturated
                    - o.slip_penalty * slipping
                    - k * o.servo_demand_penalty_m_s * demanding
                    - k * o.tilt_penalty_m_s * tilting
            }
            GaitEpisode::Invalid(_) => -k * o.fall_penalty_m_s,
        }
    }

    /// What the objective's speeds (`objective.*_m_s`) are multiplied by for this robot: the
    /// square root of its leg length over the ERS-210's, or 1 (`objective.scale_to_robot`).
    pub fn speed_scale(&self) -> f64 {
        self.objective.speed_scale(self.robot.legs.leg_length())
    }

    /// The episode as the search sees it, scored for `commanded` ([`Self::commanded`]).
    pub fn rollout_of(&self, episode: &GaitEpisode, commanded: Option<&Commanded>) -> Rollout {
        let episode_return = self.episode_score(episode, commanded);
        let (m, demand) = match episode {
            GaitEpisode::Ran(m, demand) => (m, *demand),
            GaitEpisode::Invalid(_) => {
                return Rollout::new(episode_return, RolloutStatus::Terminated, 0);
            }
        };
        let status = if m.diverged {
            RolloutStatus::Diverged
        } else if m.fell {
            RolloutStatus::Terminated
        } else {
            RolloutStatus::Completed
        };
        let mut metrics = [0.0; Rollout::METRICS];
        metrics[metric::SPEED_M_S] = f64::from(m.speed_m_s);
        metrics[metric::FOOT_SLIP_M_S] = f64::from(m.foot_slip_m_s);
        metrics[metric::SATURATION] = f64::from(m.saturation);
        metrics[metric::MAX_TILT_DEG] = f64::from(m.max_tilt_deg);
        metrics[metric::DISTANCE_M] = f64::from(m.distance_m);
        metrics[metric::SERVO_DEMAND] = f64::from(demand);
        metrics[metric::HEADING_DISTANCE_M] = f64::from(m.heading_distance_m);
        metrics[metric::SIDEWAYS_M] = f64::from(m.sideways_m);
        metrics[metric::HEADING_CHANGE_RAD] = f64::from(m.heading_change_rad);
        metrics[metric::POSITIVE_WORK_J] = f64::from(m.positive_work_j);
        metrics[metric::TIME_S] = f64::from(m.time_s);
        metrics[metric::PATH_CURVATURE_PER_M] = f64::from(m.path_curvature_per_m);
        Rollout::new(episode_return, status, m.steps as u64).with_metrics(metrics)
    }
}

impl Objective for GaitObjective {
    fn dim(&self) -> usize {
        12
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        let episode = self.episode(params, scenario_seed, &mut ());
        self.rollout_of(&episode, self.commanded(params).as_ref())
    }
}

#[cfg(test)]
mod tests;
