//! The gait search objective: a [`GaitLocus`] trotting the robot, scored by forward speed.

use kestrel_optim::{Objective, Rollout, RolloutStatus};
use kestrel_policies::gait::GaitError;
use kestrel_policies::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::{EnvPool, Observer, run_episode};

use super::config::GaitObjectiveSection;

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
}

/// What one gait episode did, or why it could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum GaitEpisode {
    /// It ran.
    Ran(EpisodeMetrics),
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
    env: QuadrupedConfig,
    objective: GaitObjectiveSection,
    pool: EnvPool<QuadrupedEnv>,
}

impl GaitObjective {
    /// `robot` under `env` (validated), scored by `objective`.
    pub fn new(
        robot: QuadrupedRobot,
        env: QuadrupedConfig,
        objective: GaitObjectiveSection,
    ) -> Self {
        let pool = {
            let (robot, env) = (robot.clone(), env.clone());
            EnvPool::new(move || {
                QuadrupedEnv::new(robot.clone(), env.clone())
                    .expect("the config was validated when the robot loaded")
            })
        };
        Self {
            robot,
            env,
            objective,
            pool,
        }
    }

    /// The robot.
    pub fn robot(&self) -> &QuadrupedRobot {
        &self.robot
    }

    /// The simulation settings.
    pub fn env_config(&self) -> &QuadrupedConfig {
        &self.env
    }

    /// A fresh environment (the pool's are reused).
    pub fn env(&self) -> QuadrupedEnv {
        QuadrupedEnv::new(self.robot.clone(), self.env.clone())
            .expect("the config was validated when the robot loaded")
    }

    /// The controller for `params`, or why they are not a valid gait.
    pub fn controller(&self, params: &[f64]) -> Result<GaitController, GaitError> {
        let mut a = [0.0; 12];
        for (dst, src) in a.iter_mut().zip(params) {
            *dst = *src as f32;
        }
        GaitController::new(&self.robot.legs, GaitLocus::from_array(a))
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
        env.set_initial_joints(controller.starting_posture());
        GaitEpisode::Ran(run_episode(env, seed, &mut controller, observer).outcome)
    }

    /// The search's score of an episode: forward distance over the full episode time
    /// (so a fall also loses the distance it did not walk), minus the fall penalty, minus
    /// the saturation penalty ([`GaitObjectiveSection`]).
    pub fn episode_score(&self, episode: &GaitEpisode) -> f64 {
        let o = &self.objective;
        match episode {
            GaitEpisode::Ran(m) => {
                let speed = f64::from(m.distance_m) / f64::from(self.env.episode_s);
                let fall = if m.fell { o.fall_penalty_m_s } else { 0.0 };
                let excess = (f64::from(m.saturation) - o.saturation_allowance).max(0.0);
                speed - fall - o.saturation_penalty_m_s * excess
            }
            GaitEpisode::Invalid(_) => -o.fall_penalty_m_s,
        }
    }

    /// The episode as the search sees it.
    pub fn rollout_of(&self, episode: &GaitEpisode) -> Rollout {
        let episode_return = self.episode_score(episode);
        let m = match episode {
            GaitEpisode::Ran(m) => m,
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
        Rollout::new(episode_return, status, m.steps as u64).with_metrics(metrics)
    }
}

impl Objective for GaitObjective {
    fn dim(&self) -> usize {
        12
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        self.rollout_of(&self.episode(params, scenario_seed, &mut ()))
    }
}
