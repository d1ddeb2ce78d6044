//! The gait search objective: a [`GaitLocus`] trotting the robot, scored by forward speed.

use kestrel_optim::{Objective, Rollout, RolloutStatus};
use kestrel_policies::gait::GaitError;
use kestrel_policies::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::{EnvPool, Observer, run_episode};

use super::config::{GaitObjectiveSection, GaitPolicySection};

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
    env: QuadrupedConfig,
    policy: GaitPolicySection,
    objective: GaitObjectiveSection,
    pool: EnvPool<QuadrupedEnv>,
}

impl GaitObjective {
    /// `robot` under `env` (validated), driven as `policy` says, scored by `objective`.
    pub fn new(
        robot: QuadrupedRobot,
        env: QuadrupedConfig,
        policy: GaitPolicySection,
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
        let controller = GaitController::new(&self.robot.legs, GaitLocus::from_array(a))?;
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

    /// The search's score of an episode: forward distance over the full episode time
    /// (so a fall also loses the distance it did not walk), minus the fall, saturation and
    /// slip penalties ([`GaitObjectiveSection`]).
    pub fn episode_score(&self, episode: &GaitEpisode) -> f64 {
        let o = &self.objective;
        let k = self.speed_scale();
        match episode {
            GaitEpisode::Ran(m, demand) => {
                let speed = f64::from(m.distance_m) / f64::from(self.env.episode_s);
                let fall = if m.fell { k * o.fall_penalty_m_s } else { 0.0 };
                let saturated = (f64::from(m.saturation) - o.saturation_allowance).max(0.0);
                let slipping = (f64::from(m.foot_slip_m_s) - k * o.slip_allowance_m_s).max(0.0);
                let demanding = (f64::from(*demand) - o.servo_demand_allowance).max(0.0);
                speed
                    - fall
                    - k * o.saturation_penalty_m_s * saturated
                    - o.slip_penalty * slipping
                    - k * o.servo_demand_penalty_m_s * demanding
            }
            GaitEpisode::Invalid(_) => -k * o.fall_penalty_m_s,
        }
    }

    /// What the objective's speeds (`objective.*_m_s`) are multiplied by for this robot: the
    /// square root of its leg length over the ERS-210's, or 1 (`objective.scale_to_robot`).
    pub fn speed_scale(&self) -> f64 {
        self.objective.speed_scale(self.robot.legs.leg_length())
    }

    /// The episode as the search sees it.
    pub fn rollout_of(&self, episode: &GaitEpisode) -> Rollout {
        let episode_return = self.episode_score(episode);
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

#[cfg(test)]
mod tests {
    use super::*;
    use kestrel_optim::Objective;

    fn objective(env: QuadrupedConfig, section: GaitObjectiveSection) -> GaitObjective {
        let robot = QuadrupedRobot::aibo(&env).unwrap();
        GaitObjective::new(robot, env, GaitPolicySection::default(), section)
    }

    fn ran(distance_m: f32, fell: bool, saturation: f32) -> GaitEpisode {
        let m = EpisodeMetrics {
            distance_m,
            fell,
            saturation,
            foot_slip_m_s: 0.01,
            ..Default::default()
        };
        GaitEpisode::Ran(m, 0.5)
    }

    #[test]
    fn score_is_distance_over_the_full_episode_minus_penalties() {
        let t = objective(
            QuadrupedConfig::default(),
            GaitObjectiveSection {
                fall_penalty_m_s: 0.5,
                saturation_penalty_m_s: 1.0,
                saturation_allowance: 0.1,
                slip_penalty: 2.0,
                slip_allowance_m_s: 0.03,
                servo_demand_penalty_m_s: 1.0,
                servo_demand_allowance: 0.7,
                search_episode_s: 3.0,
                scale_to_robot: false,
            },
        );
        let s = f64::from(t.env_config().episode_s);
        // 8 s episodes: 2 m is 0.25 m/s, whether or not the episode ran to the end.
        assert!((t.episode_score(&ran(2.0, false, 0.05)) - 2.0 / s).abs() < 1e-9);
        assert!((t.episode_score(&ran(2.0, true, 0.05)) - (2.0 / s - 0.5)).abs() < 1e-9);
        // Saturation counts only above the allowance.
        let excess = f64::from(0.3f32) - 0.1;
        assert!((t.episode_score(&ran(2.0, false, 0.3)) - (2.0 / s - excess)).abs() < 1e-9);
        // So does slip: 0.01 m/s passes, 0.13 m/s costs 2 x 0.1.
        let slipping = EpisodeMetrics {
            distance_m: 2.0,
            foot_slip_m_s: 0.13,
            ..Default::default()
        };
        let slipping = GaitEpisode::Ran(slipping, 0.5);
        let slip = 2.0 * (f64::from(0.13f32) - 0.03);
        assert!((t.episode_score(&slipping) - (2.0 / s - slip)).abs() < 1e-9);
        // And a demand on the servos beyond the allowance: 0.9 costs 1 x 0.2.
        let demanding = GaitEpisode::Ran(
            EpisodeMetrics {
                distance_m: 2.0,
                ..Default::default()
            },
            0.9,
        );
        let demand = f64::from(0.9f32) - 0.7;
        assert!((t.episode_score(&demanding) - (2.0 / s - demand)).abs() < 1e-9);
        let invalid = GaitEpisode::Invalid(t.controller(&[f64::NAN; 12]).unwrap_err());
        assert_eq!(t.episode_score(&invalid), -0.5);
        assert_eq!(t.rollout_of(&invalid).status, RolloutStatus::Terminated);
    }

    #[test]
    fn the_default_objective_charges_saturation_and_slip_beyond_their_allowances() {
        let t = objective(QuadrupedConfig::default(), GaitObjectiveSection::default());
        let s = f64::from(t.env_config().episode_s);
        // The bundled Aibo's legs are 0.1330 m long: its speeds are the ERS-210's x 1.011.
        let k = t.speed_scale();
        let expected = (f64::from(t.robot().legs.leg_length()) / 0.1301).sqrt();
        assert!(
            (k - expected).abs() < 1e-6 && (k - 1.011).abs() < 1e-3,
            "{k}"
        );
        // Within the allowances (13% saturation, 0.035 m/s slip) a gait scores its speed.
        assert!((t.episode_score(&ran(2.0, false, 0.12)) - 2.0 / s).abs() < 1e-9);
        // Beyond them, 1 m/s per unit of saturation and 1 m/s per m/s of slip; a fall 0.5.
        let saturated = k * (f64::from(0.9f32) - 0.13);
        assert!((t.episode_score(&ran(2.0, false, 0.9)) - (2.0 / s - saturated)).abs() < 1e-9);
        assert!((t.episode_score(&ran(2.0, true, 0.1)) - (2.0 / s - k * 0.5)).abs() < 1e-9);
        let slipping = EpisodeMetrics {
            distance_m: 2.0,
            foot_slip_m_s: 0.15,
            ..Default::default()
        };
        let slip = f64::from(0.15f32) - k * 0.035;
        let score = t.episode_score(&GaitEpisode::Ran(slipping, 0.5));
        assert!((score - (2.0 / s - slip)).abs() < 1e-9, "{score}");
    }

    #[test]
    fn penalties_scale_with_the_robot_by_equal_froude_number() {
        let env = QuadrupedConfig::default();
        let industrial = format!(
            "{}/../../assets/industrial_quadruped.urdf",
            env!("CARGO_MANIFEST_DIR")
        );
        let robot = QuadrupedRobot::load(&industrial, &env).unwrap();
        let legs = f64::from(robot.legs.leg_length());
        let scaled = GaitObjective::new(
            robot.clone(),
            env.clone(),
            GaitPolicySection::default(),
            GaitObjectiveSection::default(),
        );
        assert!((scaled.speed_scale() - (legs / 0.1301).sqrt()).abs() < 1e-6);
        assert!(
            scaled.speed_scale() > 1.5,
            "the industrial quadruped's legs are over twice the Aibo's"
        );
        let as_given = GaitObjective::new(
            robot,
            env,
            GaitPolicySection::default(),
            GaitObjectiveSection {
                scale_to_robot: false,
                ..Default::default()
            },
        );
        assert_eq!(as_given.speed_scale(), 1.0);
        let fallen = ran(0.0, true, 0.0);
        assert!((as_given.episode_score(&fallen) + 0.5).abs() < 1e-9);
        assert!((scaled.episode_score(&fallen) + 0.5 * scaled.speed_scale()).abs() < 1e-9);
    }

    #[test]
    fn the_default_policy_holds_every_target_to_half_the_servo_speed() {
        let env = QuadrupedConfig::default();
        let limited = objective(env.clone(), GaitObjectiveSection::default());
        let robot = QuadrupedRobot::aibo(&env).unwrap();
        let free = GaitObjective::new(
            robot,
            env,
            GaitPolicySection {
                target_speed_fraction: 0.0,
            },
            GaitObjectiveSection::default(),
        );
        // A quick, long-strided trot asks several times the servos' no-load speed.
        let mut fast = super::super::default_gait(limited.robot());
        fast[6] = 0.08;
        fast[10] = 0.16;
        let demand = |t: &GaitObjective| servo_demand(&t.controller(&fast).unwrap(), t.robot());
        assert!(demand(&free) > 2.0, "{}", demand(&free));
        assert!(demand(&limited) <= 0.5 * 1.0001, "{}", demand(&limited));
    }

    #[test]
    fn pooled_episodes_match_fresh_worlds_on_any_thread_count() {
        let env = QuadrupedConfig {
            episode_s: 1.5,
            ..QuadrupedConfig::default()
        };
        let t = objective(env, GaitObjectiveSection::default());
        // The default gait, and one crouched so low and so fast that it falls: a pooled world
        // must come back clean from either.
        let walk = super::super::default_gait(t.robot());
        let mut stumble = walk.clone();
        stumble[8] *= 0.3;
        stumble[9] *= 0.3;
        stumble[10] *= 0.4;
        let jobs: Vec<(Vec<f64>, u64)> = (0..6)
            .map(|i| (if i % 2 == 0 { &walk } else { &stumble }.clone(), i))
            .collect();
        let fresh: Vec<Rollout> = jobs
            .iter()
            .map(|(p, s)| t.rollout_of(&t.walk(&mut t.env(), p, *s, &mut ())))
            .collect();
        // The stumbling gait falls, and its episode stops at once instead of running on.
        let full = t.env_config().episode_steps() as u64;
        assert!(
            fresh.iter().any(|r| r.status == RolloutStatus::Terminated
                && r.steps > 0
                && r.steps < full / 2),
            "no episode fell early: {fresh:?}"
        );
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let pooled: Vec<Rollout> = pool.install(|| {
                use rayon::prelude::*;
                jobs.par_iter().map(|(p, s)| t.rollout(p, *s)).collect()
            });
            assert_eq!(pooled, fresh, "{threads} threads");
        }
        assert!(t.pool.idle() >= 1, "episodes ran on pooled worlds");
    }
}
