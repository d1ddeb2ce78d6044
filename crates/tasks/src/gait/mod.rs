//! The gait task: Kohl & Stone's 12-parameter trot on a URDF quadruped, scored by forward
//! speed; held-out metrics (speed, falls, foot slip, tilt, servo saturation) and a
//! robustness sweep over simulator settings.

mod config;
mod objective;
mod score;
mod watch;

pub use config::{GaitConfig, GaitEvalSection, GaitObjectiveSection, GaitRobotSection};
pub use objective::{GaitEpisode, GaitObjective, metric};
pub use score::{GaitEvaluation, GaitScore, RobustnessRow, robustness_settings};
pub use watch::{GaitSample, GaitTrajectoryRow, GaitWatched, gait_samples};

use kestrel_config::ConfigFile;
use kestrel_optim::{Evaluator, Objective, ParamSpace, SearchConfig};
use kestrel_policies::{GAIT_PARAM_NAMES, GaitLocus};
use kestrel_sim::quadruped::{QuadrupedError, QuadrupedRobot};

use crate::params::with_initial;
use crate::{EpisodeLength, Task, TaskError};

/// The gait task, built from a [`GaitConfig`]: the robot loaded once, the search objective
/// and one objective per setting of the robustness sweep.
pub struct GaitTask {
    config: GaitConfig,
    space: ParamSpace,
    initial: Vec<f64>,
    objective: GaitObjective,
    sweep: Vec<(String, GaitObjective)>,
}

impl GaitTask {
    /// The search objective, with its episodes.
    pub fn gait(&self) -> &GaitObjective {
        &self.objective
    }

    /// The robot.
    pub fn robot(&self) -> &QuadrupedRobot {
        self.objective.robot()
    }

    /// The robot's default initial gait (a deliberately slow trot scaled to its legs).
    pub fn default_params(&self) -> Vec<f64> {
        default_gait(self.robot())
    }

    /// The final gait's speed and falls in each setting of the robustness sweep.
    pub fn robustness(
        &self,
        evaluator: &dyn Evaluator,
        params: &[f64],
        seeds: &[u64],
    ) -> Vec<RobustnessRow> {
        self.sweep
            .iter()
            .map(|(setting, objective)| {
                let s = GaitScore::of(&evaluator.evaluate(objective, params, seeds));
                RobustnessRow {
                    setting: setting.clone(),
                    speed_m_s: s.speed_m_s,
                    falls: s.falls,
                }
            })
            .collect()
    }
}

/// `robot`'s default gait: a deliberately slow trot scaled to its legs.
pub fn default_gait(robot: &QuadrupedRobot) -> Vec<f64> {
    GaitLocus::default_for(&robot.legs)
        .to_array()
        .iter()
        .map(|&v| f64::from(v))
        .collect()
}

/// The search space for `robot`'s legs: scales and bounds in proportion to their length.
fn space_for(robot: &QuadrupedRobot) -> Result<ParamSpace, TaskError> {
    let leg = robot.legs.leg_length();
    let (lo, hi) = GaitLocus::bounds(leg);
    let widen = |a: [f32; 12]| a.iter().map(|&v| f64::from(v)).collect::<Vec<_>>();
    ParamSpace::new(GaitLocus::search_scale(f64::from(leg)).to_vec())
        .and_then(|s| s.with_bounds(widen(lo), widen(hi)))
        .map_err(|e| TaskError::Robot {
            key: "robot.urdf",
            source: format!("the legs give no usable gait search space: {e}").into(),
        })
}

impl Task for GaitTask {
    const NAME: &'static str = "gait";
    type Config = GaitConfig;
    type Score = GaitScore;
    type Evaluation = GaitEvaluation;
    type Watched = GaitWatched;

    fn new(config: GaitConfig) -> Result<Self, TaskError> {
        config.validate()?;
        let robot = QuadrupedRobot::load(&config.robot.urdf, &config.env).map_err(|e| match e {
            QuadrupedError::Config(e) => TaskError::Config(e.within("env")),
            other => TaskError::Robot {
                key: "robot.urdf",
                source: Box::new(other),
            },
        })?;
        let space = space_for(&robot)?;
        // The default gait, overridden by `[initial]`, clamped into the search bounds.
        let initial = with_initial(&GAIT_PARAM_NAMES, &default_gait(&robot), &config.initial)
            .iter()
            .enumerate()
            .map(|(j, v)| space.clamp_coord(j, *v))
            .collect();
        let sweep = robustness_settings(&config.env)
            .into_iter()
            .map(|(setting, env)| {
                let objective = GaitObjective::new(robot.clone(), env, config.objective.clone());
                (setting, objective)
            })
            .collect();
        let objective = GaitObjective::new(robot, config.env.clone(), config.objective.clone());
        Ok(Self {
            config,
            space,
            initial,
            objective,
            sweep,
        })
    }

    fn config(&self) -> &GaitConfig {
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

    fn objective(&self) -> &dyn Objective {
        &self.objective
    }

    fn objectives(&self) -> Vec<&dyn Objective> {
        let mut all: Vec<&dyn Objective> = vec![&self.objective];
        all.extend(self.sweep.iter().map(|(_, o)| o as &dyn Objective));
        all
    }

    fn score(&self, evaluator: &dyn Evaluator, params: &[f64], seeds: &[u64]) -> GaitScore {
        GaitScore::of(&evaluator.evaluate(&self.objective, params, seeds))
    }

    fn evaluate(
        &self,
        evaluator: &dyn Evaluator,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
    ) -> GaitEvaluation {
        let before = self.score(evaluator, initial, seeds);
        let after = self.score(evaluator, theta, seeds);
        let sweep_seeds = &seeds[..self.config.eval.robustness_episodes.min(seeds.len())];
        let sweep = if sweep_seeds.is_empty() {
            Vec::new()
        } else {
            self.robustness(evaluator, theta, sweep_seeds)
        };
        GaitEvaluation::new(
            &before,
            &after,
            seeds.len(),
            self.config.env.episode_s,
            sweep,
        )
    }

    fn watch(&self, params: &[f64], seed: u64) -> Result<GaitWatched, TaskError> {
        let mut recorder = watch::Recorder::default();
        match self.objective.episode(params, seed, &mut recorder) {
            GaitEpisode::Ran(metrics) => {
                let robot = self.robot();
                Ok(recorder.finish(&robot.model.name, &robot.legs, metrics))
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
