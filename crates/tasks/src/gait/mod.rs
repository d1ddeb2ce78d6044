//! The gait task: Kohl & Stone's 12-parameter trot on a URDF quadruped, scored by forward
//! speed or by how closely it holds a commanded velocity; held-out metrics (speed, falls,
//! foot slip, tilt, servo saturation, cost of transport, heading drift) and a robustness
//! sweep over simulator settings.

mod config;
mod objective;
mod playback;
mod score;
mod velocity;
mod watch;

pub use config::{
    GaitConfig, GaitEvalSection, GaitObjectiveSection, GaitPolicySection, GaitRobotSection,
    ObjectiveKind,
};
pub use objective::{GaitEpisode, GaitObjective, metric, servo_demand};
pub use playback::{GaitPlayback, PlaybackPolicy, joint_names, joint_slots, playback};
pub use score::{GaitEvaluation, GaitScore, RobotSize, RobustnessRow, Travel, robustness_settings};
pub use velocity::{
    Command, Commanded, CommandedSpeed, GRAVITY_M_S2, VelocityWeights, cost_of_transport,
    velocity_score,
};
pub use watch::{GaitSample, GaitTrajectoryRow, GaitWatched, gait_poses, gait_samples, gait_scene};

use kestrel_config::{Valid, Validate};
use kestrel_optim::{Evaluator, EvaluatorError, Objective, ParamSpace, SearchConfig};
use kestrel_policies::{GAIT_PARAM_NAMES, GaitLocus, GaitParams};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedRobot};

use crate::params::with_initial;
use crate::{EpisodeLength, Task, TaskError};

/// The gait task, built from a [`GaitConfig`]: the robot loaded once, the search objective
/// and one objective per setting of the robustness sweep.
pub struct GaitTask {
    config: Valid<GaitConfig>,
    space: ParamSpace,
    initial: Vec<f64>,
    /// The search's episodes (`objective.search_episode_s` long).
    search: GaitObjective,
    /// Held-out episodes (`env.episode_s` long): scores and the watched episode.
    held_out: GaitObjective,
    sweep: Vec<(String, GaitObjective)>,
}

impl GaitTask {
    /// The task for `config` walking `robot` (loaded already, e.g. the bundled Aibo);
    /// `config.robot` is not read.
    pub fn with_robot(config: Valid<GaitConfig>, robot: QuadrupedRobot) -> Result<Self, TaskError> {
        let env: Valid<QuadrupedConfig> = config.part();
        let space = space_for(&robot, config.robot.key())?;
        // The default gait (a velocity search's stepping slower), overridden by `[initial]`,
        // clamped into the search bounds.
        let start = starting_gait(&robot, &config.objective);
        let initial = with_initial(&GAIT_PARAM_NAMES, &start, &config.initial)
            .iter()
            .enumerate()
            .map(|(j, v)| space.clamp_coord(j, *v))
            .collect();
        let sweep = robustness_settings(&env)
            .map_err(|e| e.within("env"))?
            .into_iter()
            .map(|(setting, env)| {
                let objective = GaitObjective::new(
                    robot.clone(),
                    env,
                    config.policy.clone(),
                    config.objective.clone(),
                );
                (setting, objective)
            })
            .collect();
        // `objective.search_episode_s` was checked as the episode length it is here.
        let mut search_env = env.clone().into_inner();
        search_env.episode_s = config.objective.search_episode_s;
        let search_env = search_env.validated().map_err(|e| e.within("env"))?;
        let search = GaitObjective::new(
            robot.clone(),
            search_env,
            config.policy.clone(),
            config.objective.clone(),
        );
        let held_out =
            GaitObjective::new(robot, env, config.policy.clone(), config.objective.clone());
        Ok(Self {
            config,
            space,
            initial,
            search,
            held_out,
            sweep,
        })
    }

    /// The held-out objective (`env.episode_s` episodes), with its episodes.
    pub fn gait(&self) -> &GaitObjective {
        &self.held_out
    }

    /// The search's objective (`objective.search_episode_s` episodes).
    pub fn search_gait(&self) -> &GaitObjective {
        &self.search
    }

    /// The robot.
    pub fn robot(&self) -> &QuadrupedRobot {
        self.held_out.robot()
    }

    /// The robot's default initial gait (a deliberately poor trot (short quick steps) scaled to its legs).
    pub fn default_params(&self) -> Vec<f64> {
        default_gait(self.robot())
    }

    /// `params`' score on `objective`'s episodes from `seeds`.
    fn score_on(
        &self,
        objective: &GaitObjective,
        evaluator: &dyn Evaluator,
        params: &[f64],
        seeds: &[u64],
    ) -> Result<GaitScore, EvaluatorError> {
        Ok(GaitScore::of(
            &evaluator.evaluate(objective, params, seeds)?,
            &self.robot_size(params),
            objective.commanded(params).as_ref(),
        ))
    }

    /// The robot's size, with the hip height the gait `params` ask for.
    pub fn robot_size(&self, params: &[f64]) -> RobotSize {
        RobotSize {
            mass_kg: f64::from(self.robot().model.mass()),
            leg_length_m: f64::from(self.robot().legs.leg_length()),
            hip_height_m: gait_point(params).hip_height_m(),
        }
    }

    /// The final gait's speed and falls in each setting of the robustness sweep.
    pub fn robustness(
        &self,
        evaluator: &dyn Evaluator,
        params: &[f64],
        seeds: &[u64],
    ) -> Result<Vec<RobustnessRow>, EvaluatorError> {
        self.sweep
            .iter()
            .map(|(setting, objective)| {
                let s = self.score_on(objective, evaluator, params, seeds)?;
                Ok(RobustnessRow {
                    setting: setting.clone(),
                    speed_m_s: s.speed_m_s,
                    falls: s.falls,
                })
            })
            .collect()
    }
}

/// `robot`'s default gait: a deliberately poor trot (short quick steps) scaled to its legs,
/// standing as the robot file's standing posture (an MJCF `home` keyframe) where it gives one
/// for every leg joint.
pub fn default_gait(robot: &QuadrupedRobot) -> Vec<f64> {
    let locus = match robot.standing_posture() {
        Some(stance) => GaitLocus::default_from_stance(&robot.legs, &stance),
        None => GaitLocus::default_for(&robot.legs),
    };
    locus.to_array().iter().map(|&v| f64::from(v)).collect()
}

/// The gait a search starts from before `[initial]`: `robot`'s default gait, its period
/// times `objective.initial_period_scale` for a velocity search.
fn starting_gait(robot: &QuadrupedRobot, objective: &GaitObjectiveSection) -> Vec<f64> {
    let mut gait = gait_point(&default_gait(robot));
    if objective.kind == ObjectiveKind::Velocity {
        gait.period *= objective.initial_period_scale;
    }
    gait.to_array().to_vec()
}

/// A gait search point by name: the task's points are the space's 12 values (each caller's
/// input was checked against [`Task::space`] where it was read).
fn gait_point(params: &[f64]) -> GaitParams<f64> {
    GaitParams::from_slice(params).expect("a gait search point holds the 12 gait parameters")
}

/// The search space for `robot`'s legs: scales and bounds in proportion to their length,
/// the lateral parameters held fixed where legs have no abduction
/// ([`GaitLocus::lateral_fixed`]).
fn space_for(robot: &QuadrupedRobot, key: &'static str) -> Result<ParamSpace, TaskError> {
    let leg = robot.legs.leg_length();
    let (lo, hi) = GaitLocus::bounds_for(&robot.legs);
    let widen = |a: [f32; 12]| a.iter().map(|&v| f64::from(v)).collect::<Vec<_>>();
    let fixed: Vec<(&str, f32)> = GaitLocus::lateral_fixed(&robot.legs)
        .into_iter()
        .flatten()
        .collect();
    ParamSpace::new(GaitLocus::search_scale(f64::from(leg)).to_vec())
        .and_then(|s| s.with_bounds(widen(lo), widen(hi)))
        .and_then(|s| {
            fixed.iter().try_fold(s, |s, (name, value)| {
                s.with_fixed(param_index(name), f64::from(*value))
            })
        })
        .map_err(|e| TaskError::Robot {
            key,
            source: format!("the legs give no usable gait search space: {e}").into(),
        })
}

/// The index of a gait parameter by its name.
fn param_index(name: &str) -> usize {
    GAIT_PARAM_NAMES
        .iter()
        .position(|n| *n == name)
        .expect("a gait parameter's name")
}

impl Task for GaitTask {
    const NAME: &'static str = "gait";
    type Config = GaitConfig;
    type Score = GaitScore;
    type Evaluation = GaitEvaluation;
    type Watched = GaitWatched;

    fn new(config: Valid<GaitConfig>) -> Result<Self, TaskError> {
        let file = config.robot.file();
        let robot = QuadrupedRobot::load_file(&file, &config.part(), &config.robot.package_paths)
            .map_err(|e| TaskError::Robot {
            key: config.robot.key(),
            source: Box::new(e),
        })?;
        Self::with_robot(config, robot)
    }

    fn config(&self) -> &Valid<GaitConfig> {
        &self.config
    }

    fn search_config(&self) -> &SearchConfig {
        &self.config.search
    }

    fn held_out_episodes(&self) -> usize {
        self.config.eval.episodes
    }

    fn episode_length(&self) -> EpisodeLength {
        EpisodeLength::Seconds(self.config.env.episode_s)
    }

    fn param_names(&self) -> &'static [&'static str] {
        &GAIT_PARAM_NAMES
    }

    fn space(&self) -> &ParamSpace {
        &self.space
    }

    fn initial(&self) -> &[f64] {
        &self.initial
    }

    fn notes(&self) -> Vec<String> {
        GaitLocus::lateral_fixed(&self.robot().legs)
            .map(|fixed| {
                let held: Vec<String> = fixed
                    .iter()
                    .map(|(name, value)| format!("{name} = {value:.4}"))
                    .collect();
                vec![format!(
                    "{} fixed, not searched: the legs have no abduction joint (they walk in their sagittal planes)",
                    held.join(", ")
                )]
            })
            .unwrap_or_default()
    }

    fn objective(&self) -> &dyn Objective {
        &self.search
    }

    fn objectives(&self) -> Vec<&dyn Objective> {
        let mut all: Vec<&dyn Objective> = vec![&self.search, &self.held_out];
        all.extend(self.sweep.iter().map(|(_, o)| o as &dyn Objective));
        all
    }

    fn score(
        &self,
        evaluator: &dyn Evaluator,
        params: &[f64],
        seeds: &[u64],
    ) -> Result<GaitScore, EvaluatorError> {
        self.score_on(&self.held_out, evaluator, params, seeds)
    }

    fn evaluate(
        &self,
        evaluator: &dyn Evaluator,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
    ) -> Result<GaitEvaluation, EvaluatorError> {
        let before = self.score(evaluator, initial, seeds)?;
        let after = self.score(evaluator, theta, seeds)?;
        let sweep_seeds = &seeds[..self.config.eval.robustness_episodes.min(seeds.len())];
        let sweep = if sweep_seeds.is_empty() {
            Vec::new()
        } else {
            self.robustness(evaluator, theta, sweep_seeds)?
        };
        let robot = self.robot_size(theta);
        let length = self.config.env.episode_s;
        Ok(GaitEvaluation::new(
            &before,
            &after,
            seeds.len(),
            length,
            sweep,
            robot,
        ))
    }

    fn watch(&self, params: &[f64], seed: u64) -> Result<GaitWatched, TaskError> {
        let mut recorder = watch::Recorder::default();
        match self.held_out.episode(params, seed, &mut recorder) {
            GaitEpisode::Ran(metrics, _) => {
                let robot = self.robot();
                let mut watched = recorder.finish(&robot.model.name, &robot.legs, metrics);
                watched.commanded = self.held_out.commanded(params);
                Ok(watched)
            }
            GaitEpisode::Invalid(e) => Err(TaskError::InvalidParams {
                task: "gait",
                message: e.to_string(),
            }),
        }
    }

    fn robot_name(&self) -> Option<&str> {
        Some(&self.robot().model.name)
    }
}

#[cfg(test)]
mod tests;
