//! The gait task: Kohl & Stone's 12-parameter trot on a URDF quadruped; its config, its
//! objective for the search, its held-out and robustness metrics.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use kestrel_optim::{Objective, Rollout, RolloutStatus, SearchConfig};
use kestrel_policies::gait::{GaitController, GaitLocus, PARAM_NAMES, leg_length};
use kestrel_sim::quadruped::{
    EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedObservation, QuadrupedRobot,
};
use kestrel_sim::urdf::Legs;
use kestrel_sim::{Env, EnvPool};
use rapier3d::math::{Rotation, Vector};
use serde::{Deserialize, Serialize};

use crate::config::{RunConfig, Task, resolve};
use crate::error::InputError;
use crate::tasks::check_initial;
use crate::tasks::hover::split_optim_error;

/// `[robot]`: which quadruped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitRobotSection {
    /// The robot's URDF: four legs of three actuated joints are found in its tree.
    pub urdf: PathBuf,
}

impl Default for GaitRobotSection {
    fn default() -> Self {
        Self {
            urdf: PathBuf::from("assets/aibo.urdf"),
        }
    }
}

/// `[objective]`: how an episode is scored for the search.
///
/// Score = forward distance / `env.episode_s` - `fall_penalty_m_s` if it fell
/// - `saturation_penalty_m_s` x (saturation - `saturation_allowance`, when positive).
///
/// Why a saturation term: without it the search drives the loci faster than the servos can
/// follow (swing feet commanded at several times the servo speed limit), the motors saturate
/// about half the time and the robot's real foot paths are no longer the ones the parameters
/// describe: the feet scuff through the swing and the body rocks. The spec's mark of a clean
/// trot is a few percent saturation; the allowance leaves room for that.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitObjectiveSection {
    /// Subtracted from the score of an episode that fell or diverged, m/s.
    pub fall_penalty_m_s: f64,
    /// Subtracted per unit of servo saturation (fraction of joint-substeps where the PD
    /// torque exceeded the available servo torque) above the allowance, m/s. 0: off.
    pub saturation_penalty_m_s: f64,
    /// Saturation fraction allowed without penalty, in [0, 1].
    pub saturation_allowance: f64,
}

impl Default for GaitObjectiveSection {
    fn default() -> Self {
        Self {
            fall_penalty_m_s: 0.5,
            saturation_penalty_m_s: 0.0,
            saturation_allowance: 0.1,
        }
    }
}

/// `[eval]`: the held-out evaluation and the robustness sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitEvalSection {
    /// Held-out episodes (terrain and friction seeds the search never saw).
    pub episodes: usize,
    /// Held-out episodes per setting of the robustness sweep (0 skips the sweep).
    pub robustness_episodes: usize,
}

impl Default for GaitEvalSection {
    fn default() -> Self {
        Self {
            episodes: 10,
            robustness_episodes: 5,
        }
    }
}

/// A whole `kestrel gait` config (`configs/gait.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitRunConfig {
    /// Must be `"gait"`.
    pub task: Task,
    /// The robot.
    #[serde(default)]
    pub robot: GaitRobotSection,
    /// The simulation: time step, solver, motors and servo model, ground, falls.
    #[serde(default)]
    pub env: QuadrupedConfig,
    /// Initial gait parameters by name; any not given take the robot's default gait (a
    /// deliberately slow trot scaled to its legs).
    #[serde(default)]
    pub initial: BTreeMap<String, f64>,
    /// How episodes are scored.
    #[serde(default)]
    pub objective: GaitObjectiveSection,
    /// The search.
    #[serde(default)]
    pub search: SearchConfig,
    /// The held-out evaluation.
    #[serde(default)]
    pub eval: GaitEvalSection,
}

impl RunConfig for GaitRunConfig {
    const TASK: Task = Task::Gait;

    fn task(&self) -> Task {
        self.task
    }

    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
        resolve(&mut self.robot.urdf, "robot.urdf", base, is_overridden);
    }

    fn validate(&self) -> Result<(), (String, String)> {
        self.env
            .validate()
            .map_err(|e| (format!("env.{}", e.key), e.message))?;
        check_initial(&self.initial, &PARAM_NAMES, "gait")?;
        for (key, p) in [
            ("fall_penalty_m_s", self.objective.fall_penalty_m_s),
            (
                "saturation_penalty_m_s",
                self.objective.saturation_penalty_m_s,
            ),
        ] {
            if !(p.is_finite() && p >= 0.0) {
                return Err((
                    format!("objective.{key}"),
                    format!("must be >= 0 (got {p})"),
                ));
            }
        }
        let a = self.objective.saturation_allowance;
        if !(0.0..=1.0).contains(&a) {
            return Err((
                "objective.saturation_allowance".into(),
                format!("must be in [0, 1] (got {a})"),
            ));
        }
        self.search.validate_for(12).map_err(split_optim_error)?;
        if self.eval.episodes == 0 {
            return Err(("eval.episodes".into(), "must be >= 1".into()));
        }
        Ok(())
    }
}

impl GaitRunConfig {
    /// Loads the robot and builds the task.
    pub fn task_instance(&self) -> Result<GaitTask, InputError> {
        let robot = QuadrupedRobot::load(&self.robot.urdf, &self.env)
            .map_err(|e| InputError::new(format!("{e} (key `robot.urdf`)")))?;
        Ok(GaitTask::new(
            robot,
            self.env.clone(),
            self.objective.clone(),
        ))
    }
}

/// Each gait parameter's search scale: the unit of perturbations and steps (metres for
/// lengths, seconds for the period), for an Aibo-sized robot scaled to `leg_length_m`.
pub fn gait_scale(leg_length_m: f64) -> Vec<f64> {
    let s = leg_length_m / f64::from(kestrel_policies::gait::AIBO_LEG_LENGTH_M);
    vec![
        0.004 * s,
        0.008 * s,
        0.004 * s,
        0.004 * s,
        0.008 * s,
        0.004 * s,
        0.008 * s,
        0.05,
        0.004 * s,
        0.004 * s,
        0.02 * s.sqrt(),
        0.03,
    ]
}

/// The gait task: a [`GaitLocus`] trotting the robot, scored by forward speed.
///
/// Its episodes reuse worlds from a pool (one per concurrent worker, built once, reset by
/// cloning the robot's template): sound because a reset restores everything an episode
/// depends on, the initial posture included (tests/gait_determinism.rs).
pub struct GaitTask {
    robot: QuadrupedRobot,
    env: QuadrupedConfig,
    objective: GaitObjectiveSection,
    pool: EnvPool<QuadrupedEnv>,
}

/// What one gait episode did, or why it could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum GaitEpisode {
    /// It ran.
    Ran(EpisodeMetrics),
    /// The parameters are not a valid gait (IK out of reach, bounds): scored as a fall.
    Invalid(String),
}

impl GaitTask {
    /// The robot.
    pub fn robot(&self) -> &QuadrupedRobot {
        &self.robot
    }

    /// The simulation settings.
    pub fn env_config(&self) -> &QuadrupedConfig {
        &self.env
    }

    /// The task for `robot` under `env`, scored by `objective`.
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

    /// The same task under other simulation settings (for robustness sweeps).
    pub fn with_env(&self, env: QuadrupedConfig) -> Self {
        Self::new(self.robot.clone(), env, self.objective.clone())
    }

    /// The robot's default initial gait.
    pub fn default_params(&self) -> Vec<f64> {
        GaitLocus::default_for(&self.robot.legs)
            .to_array()
            .iter()
            .map(|&v| f64::from(v))
            .collect()
    }

    /// The initial parameters: the default gait with `overrides` applied by name.
    pub fn initial_params(&self, overrides: &BTreeMap<String, f64>) -> Vec<f64> {
        PARAM_NAMES
            .iter()
            .zip(self.default_params())
            .map(|(name, default)| overrides.get(*name).copied().unwrap_or(default))
            .collect()
    }

    /// The robot's leg length, m.
    pub fn leg_length_m(&self) -> f64 {
        f64::from(leg_length(&self.robot.legs))
    }

    /// Search bounds (lower, upper).
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = GaitLocus::bounds(leg_length(&self.robot.legs));
        (
            lo.iter().map(|&v| f64::from(v)).collect(),
            hi.iter().map(|&v| f64::from(v)).collect(),
        )
    }

    /// The controller for `params`, or why they are not a valid gait.
    pub fn controller(&self, params: &[f64]) -> Result<GaitController, String> {
        let mut a = [0.0; 12];
        for (dst, src) in a.iter_mut().zip(params) {
            *dst = *src as f32;
        }
        let locus = GaitLocus::from_array(a);
        locus.validate().map_err(|e| e.to_string())?;
        GaitController::new(&self.robot.legs, locus).map_err(|e| e.to_string())
    }

    /// A fresh environment for this task.
    pub fn env(&self) -> QuadrupedEnv {
        QuadrupedEnv::new(self.robot.clone(), self.env.clone())
            .expect("the config was validated when the robot loaded")
    }

    /// Runs one episode of `params` on scenario `seed`, calling `record` after every
    /// control step.
    pub fn episode(
        &self,
        params: &[f64],
        seed: u64,
        mut record: impl FnMut(&QuadrupedObservation, &[f32; 12]),
    ) -> GaitEpisode {
        self.episode_watched(params, seed, |_, obs, action| {
            if let Some(action) = action {
                record(obs, action);
            }
        })
    }

    /// [`Self::episode`], showing `watch` the env too, and the state after the reset
    /// (with no action) as well as after every control step (with the action that led
    /// to it). The replay and the run's plots record through this, so they see exactly
    /// the episode the search's scoring runs.
    pub fn episode_watched(
        &self,
        params: &[f64],
        seed: u64,
        mut watch: impl FnMut(&QuadrupedEnv, &QuadrupedObservation, Option<&[f32; 12]>),
    ) -> GaitEpisode {
        let mut controller = match self.controller(params) {
            Ok(c) => c,
            Err(message) => return GaitEpisode::Invalid(message),
        };
        // Start standing in the gait's first posture, as a robot does before it sets off,
        // rather than on straight legs it would spend the first steps crouching from.
        let posture = controller.starting_posture();
        self.pool.with(|env| {
            env.set_initial_joints(posture);
            let mut obs = env.reset(seed);
            watch(env, &obs, None);
            loop {
                let action = controller.act(&obs);
                let step = env.step(&action);
                watch(env, &step.observation, Some(&action));
                obs = step.observation;
                if step.terminated || step.truncated {
                    return GaitEpisode::Ran(env.metrics());
                }
            }
        })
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
}

impl Objective for GaitTask {
    fn dim(&self) -> usize {
        12
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        let episode = self.episode(params, scenario_seed, |_, _| {});
        let episode_return = self.episode_score(&episode);
        let (status, steps) = match &episode {
            GaitEpisode::Ran(m) if m.diverged => (RolloutStatus::Diverged, m.steps),
            GaitEpisode::Ran(m) if m.fell => (RolloutStatus::Terminated, m.steps),
            GaitEpisode::Ran(m) => (RolloutStatus::Completed, m.steps),
            GaitEpisode::Invalid(_) => (RolloutStatus::Terminated, 0),
        };
        Rollout {
            episode_return,
            status,
            steps: steps as u64,
        }
    }
}

/// The held-out metrics of one gait.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitScore {
    /// Mean search score (speed over the full episode, minus fall penalties), m/s.
    pub objective: f64,
    /// Mean forward speed over the episodes, m/s.
    pub speed_m_s: f64,
    /// Episodes that fell (or diverged, or were not a valid gait).
    pub falls: u32,
    /// Mean foot slip while in contact, m/s.
    pub foot_slip_m_s: f64,
    /// Largest torso tilt seen, degrees.
    pub max_tilt_deg: f64,
    /// Mean fraction of joint-substeps where the servos could not give the PD torque.
    pub saturation: f64,
}

/// Scores `params` on `seeds`, in parallel on `pool`, reduced in seed order.
pub fn score(
    task: &GaitTask,
    params: &[f64],
    seeds: &[u64],
    pool: &rayon::ThreadPool,
) -> GaitScore {
    use rayon::prelude::*;
    let episodes: Vec<GaitEpisode> = pool.install(|| {
        seeds
            .par_iter()
            .map(|&s| task.episode(params, s, |_, _| {}))
            .collect()
    });
    let n = episodes.len().max(1) as f64;
    let mut out = GaitScore {
        objective: 0.0,
        speed_m_s: 0.0,
        falls: 0,
        foot_slip_m_s: 0.0,
        max_tilt_deg: 0.0,
        saturation: 0.0,
    };
    for e in &episodes {
        out.objective += task.episode_score(e) / n;
        match e {
            GaitEpisode::Ran(m) => {
                out.speed_m_s += f64::from(m.speed_m_s) / n;
                out.foot_slip_m_s += f64::from(m.foot_slip_m_s) / n;
                out.saturation += f64::from(m.saturation) / n;
                out.max_tilt_deg = out.max_tilt_deg.max(f64::from(m.max_tilt_deg));
                out.falls += u32::from(m.fell);
            }
            GaitEpisode::Invalid(_) => out.falls += 1,
        }
    }
    out
}

/// One setting of the robustness sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessRow {
    /// What was changed from the config, e.g. `dt=0.0025`.
    pub setting: String,
    /// Mean forward speed, m/s.
    pub speed_m_s: f64,
    /// Episodes that fell.
    pub falls: u32,
}

/// The simulator settings the final gait must hold across: dt 0.0025 and 0.005 (control
/// period kept), solver iterations 2 and 4, friction 0.6 and 1.0.
pub fn robustness_settings(base: &QuadrupedConfig) -> Vec<(String, QuadrupedConfig)> {
    let control_period = base.dt * base.control_substeps as f32;
    let mut out = Vec::new();
    for dt in [0.0025f32, 0.005] {
        let mut c = base.clone();
        c.dt = dt;
        c.control_substeps = ((control_period / dt).round() as usize).max(1);
        out.push((format!("dt={dt}"), c));
    }
    for iterations in [2usize, 4] {
        let mut c = base.clone();
        c.solver_iterations = iterations;
        out.push((format!("solver_iterations={iterations}"), c));
    }
    for friction in [0.6f32, 1.0] {
        let mut c = base.clone();
        c.friction = [friction, friction];
        out.push((format!("friction={friction}"), c));
    }
    out
}

/// Runs the robustness sweep of `params` on `seeds`.
pub fn robustness(
    task: &GaitTask,
    params: &[f64],
    seeds: &[u64],
    pool: &rayon::ThreadPool,
) -> Vec<RobustnessRow> {
    robustness_settings(task.env_config())
        .into_iter()
        .map(|(setting, env)| {
            let s = score(&task.with_env(env), params, seeds, pool);
            RobustnessRow {
                setting,
                speed_m_s: s.speed_m_s,
                falls: s.falls,
            }
        })
        .collect()
}

/// One control step of a recorded gait episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitTrajectoryRow {
    /// Time, s.
    pub time_s: f32,
    /// Torso position, world, m.
    pub x_m: f32,
    /// See `x_m`.
    pub y_m: f32,
    /// See `x_m`.
    pub z_m: f32,
    /// Torso roll, degrees.
    pub roll_deg: f32,
    /// Torso pitch, degrees.
    pub pitch_deg: f32,
    /// Torso world velocity along x, m/s.
    pub vx_m_s: f32,
    /// Foot contacts (1 = touching), legs in front-left, front-right, rear-left, rear-right
    /// order.
    pub contact_fl: u8,
    /// See `contact_fl`.
    pub contact_fr: u8,
    /// See `contact_fl`.
    pub contact_rl: u8,
    /// See `contact_fl`.
    pub contact_rr: u8,
}

impl GaitTrajectoryRow {
    /// The row for an observation.
    pub fn from_observation(o: &QuadrupedObservation) -> Self {
        let [x, y, z] = o.torso_position;
        Self {
            time_s: o.time,
            x_m: x,
            y_m: y,
            z_m: z,
            roll_deg: o.roll_pitch[0].to_degrees(),
            pitch_deg: o.roll_pitch[1].to_degrees(),
            vx_m_s: o.torso_linvel[0],
            contact_fl: u8::from(o.foot_contacts[0]),
            contact_fr: u8::from(o.foot_contacts[1]),
            contact_rl: u8::from(o.foot_contacts[2]),
            contact_rr: u8::from(o.foot_contacts[3]),
        }
    }
}

/// One instant of a recorded gait episode, as the plots and the replay show it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitSample {
    /// Time, s.
    pub time_s: f32,
    /// Torso (hip centre) position in the world, m.
    pub position_m: [f32; 3],
    /// Forward progress since the start along the initial walking direction, m: the
    /// episode's distance as the env scores it.
    pub distance_m: f32,
    /// Torso velocity along the initial walking direction, m/s.
    pub forward_speed_m_s: f32,
    /// Torso roll and pitch, degrees.
    pub roll_pitch_deg: [f32; 2],
    /// Each foot point relative to the hip centre in the body frame (forward, left, up), m,
    /// legs in [`LEGS`](kestrel_sim::quadruped::LEGS) order. From the measured joint angles
    /// through the leg chain's forward kinematics: where the feet went, not where the
    /// locus asked them to go.
    pub feet_m: [[f32; 3]; 4],
    /// Whether each foot bears load.
    pub contacts: [bool; 4],
}

/// The samples of an episode's observations, the first being the state after the reset
/// (it fixes the start and the walking direction, as the env does at reset).
pub fn gait_samples(legs: &Legs, observations: &[QuadrupedObservation]) -> Vec<GaitSample> {
    let Some(first) = observations.first() else {
        return Vec::new();
    };
    let start = Vector::from_array(first.torso_position);
    // The body frame's forward axis in the world, made horizontal: the env's walking
    // direction, so `distance_m` is its distance.
    let [qx, qy, qz, qw] = first.torso_orientation;
    let f = Rotation::from_xyzw(qx, qy, qz, qw) * Vector::X;
    let forward = Vector::new(f.x, f.y, 0.0).normalize_or(Vector::X);
    let hips = legs
        .legs
        .iter()
        .map(|l| l.chain.hip())
        .fold(Vector::ZERO, |a, b| a + b)
        * 0.25;
    observations
        .iter()
        .map(|o| {
            let q = &o.joint_positions;
            let feet = std::array::from_fn(|l| {
                let foot = legs.legs[l]
                    .chain
                    .foot_position([q[3 * l], q[3 * l + 1], q[3 * l + 2]]);
                legs.frame.from_base(foot - hips).to_array()
            });
            let p = Vector::from_array(o.torso_position);
            GaitSample {
                time_s: o.time,
                position_m: o.torso_position,
                distance_m: (p - start).dot(forward),
                forward_speed_m_s: Vector::from_array(o.torso_linvel).dot(forward),
                roll_pitch_deg: o.roll_pitch.map(f32::to_degrees),
                feet_m: feet,
                contacts: o.foot_contacts,
            }
        })
        .collect()
}

/// Parameters as (name, value) pairs, in parameter order.
pub fn named_params(params: &[f64]) -> Vec<(&'static str, f64)> {
    PARAM_NAMES
        .iter()
        .copied()
        .zip(params.iter().copied())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(objective: GaitObjectiveSection) -> GaitTask {
        aibo_task(QuadrupedConfig::default(), objective)
    }

    /// The bundled Aibo's gait task with `episode_s` episodes and the default objective.
    fn short_task(episode_s: f32) -> GaitTask {
        let env = QuadrupedConfig {
            episode_s,
            ..Default::default()
        };
        aibo_task(env, GaitObjectiveSection::default())
    }

    fn aibo_task(env: QuadrupedConfig, objective: GaitObjectiveSection) -> GaitTask {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/aibo.urdf");
        GaitTask::new(QuadrupedRobot::load(urdf, &env).unwrap(), env, objective)
    }

    fn ran(distance_m: f32, fell: bool, saturation: f32) -> GaitEpisode {
        GaitEpisode::Ran(EpisodeMetrics {
            distance_m,
            fell,
            saturation,
            ..Default::default()
        })
    }

    #[test]
    fn score_is_distance_over_the_full_episode_minus_penalties() {
        let t = task(GaitObjectiveSection {
            fall_penalty_m_s: 0.5,
            saturation_penalty_m_s: 1.0,
            saturation_allowance: 0.1,
        });
        let s = f64::from(t.env_config().episode_s);
        // 8 s episodes: 2 m is 0.25 m/s, whether or not the episode ran to the end.
        assert!((t.episode_score(&ran(2.0, false, 0.05)) - 2.0 / s).abs() < 1e-9);
        assert!((t.episode_score(&ran(2.0, true, 0.05)) - (2.0 / s - 0.5)).abs() < 1e-9);
        // Saturation counts only above the allowance.
        let excess = f64::from(0.3f32) - 0.1;
        assert!((t.episode_score(&ran(2.0, false, 0.3)) - (2.0 / s - excess)).abs() < 1e-9);
        assert_eq!(t.episode_score(&GaitEpisode::Invalid("x".into())), -0.5);
    }

    #[test]
    fn samples_measure_the_episode_as_the_env_does() {
        let t = short_task(1.0);
        let params = t.default_params();
        let mut observations = Vec::new();
        let GaitEpisode::Ran(m) = t.episode_watched(&params, 5, |_, obs, _| {
            observations.push(*obs);
        }) else {
            panic!("the default gait is valid");
        };
        assert_eq!(
            observations.len(),
            m.steps + 1,
            "the reset, then every step"
        );
        let samples = gait_samples(&t.robot.legs, &observations);
        assert_eq!(samples.len(), observations.len());
        let last = samples.last().unwrap();
        assert!(m.distance_m > 0.02, "{m:?}");
        assert!(
            (last.distance_m - m.distance_m).abs() < 1e-5,
            "{last:?} vs {m:?}"
        );
        assert_eq!(samples[0].distance_m, 0.0);
        // Feet below the hips, front feet ahead of them and rear feet behind, left feet to
        // the left: the body frame's axes, from the joint angles.
        for s in &samples {
            for (l, foot) in s.feet_m.iter().enumerate() {
                let leg = kestrel_sim::quadruped::LEGS[l];
                assert!(foot[2] < -0.05, "{leg:?} {foot:?}");
                assert_eq!(foot[0] > 0.0, leg.is_front(), "{leg:?} {foot:?}");
                assert_eq!(foot[1] > 0.0, leg.is_left(), "{leg:?} {foot:?}");
            }
        }
        // Some foot bears load at some time, and not every foot all the time: a trot.
        assert!(samples.iter().any(|s| s.contacts.iter().any(|&c| c)));
        assert!(samples.iter().any(|s| s.contacts.iter().any(|&c| !c)));
    }

    #[test]
    fn the_default_objective_has_no_saturation_term() {
        let t = task(GaitObjectiveSection::default());
        let s = f64::from(t.env_config().episode_s);
        assert!((t.episode_score(&ran(2.0, false, 0.9)) - 2.0 / s).abs() < 1e-9);
    }

    /// An episode on a world built for it alone.
    fn fresh_episode(t: &GaitTask, params: &[f64], seed: u64) -> GaitEpisode {
        let mut controller = t.controller(params).unwrap();
        let mut env = t.env();
        env.set_initial_joints(controller.starting_posture());
        let mut obs = env.reset(seed);
        loop {
            let step = env.step(&controller.act(&obs));
            obs = step.observation;
            if step.terminated || step.truncated {
                return GaitEpisode::Ran(env.metrics());
            }
        }
    }

    #[test]
    fn pooled_episodes_match_fresh_worlds_on_any_thread_count() {
        let t = short_task(1.5);
        // The default gait, and one crouched so low and so fast that it falls: a pooled world
        // must come back clean from either.
        let walk = t.default_params();
        let mut stumble = walk.clone();
        stumble[8] *= 0.3;
        stumble[9] *= 0.3;
        stumble[10] *= 0.4;
        let jobs: Vec<(Vec<f64>, u64)> = (0..6)
            .map(|i| (if i % 2 == 0 { &walk } else { &stumble }.clone(), i))
            .collect();
        let fresh: Vec<GaitEpisode> = jobs.iter().map(|(p, s)| fresh_episode(&t, p, *s)).collect();
        // The stumbling gait falls, and its episode stops at once instead of running on.
        let full = t.env_config().episode_steps();
        assert!(
            fresh.iter().any(
                |e| matches!(e, GaitEpisode::Ran(m) if m.fell && m.steps > 0 && m.steps < full / 2)
            ),
            "no episode fell early: {fresh:?}"
        );
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let pooled: Vec<GaitEpisode> = pool.install(|| {
                use rayon::prelude::*;
                jobs.par_iter()
                    .map(|(p, s)| t.episode(p, *s, |_, _| {}))
                    .collect()
            });
            assert_eq!(pooled, fresh, "{threads} threads");
        }
        assert!(t.pool.idle() >= 1, "episodes ran on pooled worlds");
    }
}
