//! The hover task: the lecture's 12-parameter controller flying the rapier helicopter in
//! the published gusts; scored by the episode return, the RMS position error and crashes.

mod config;
mod explore;
mod objective;
mod score;
mod watch;

pub use config::{HoverConfig, HoverRobotSection};
pub use objective::{HoverObjective, metric};
pub use score::{HoverEvaluation, HoverScore};
pub use watch::{HoverTrajectoryRow, HoverWatched};

use kestrel_config::ConfigFile;
use kestrel_optim::{Evaluator, Objective, ParamSpace, SearchConfig};
use kestrel_policies::{HOVER_PARAM_NAMES, HOVER_PARAM_SCALE, WEAK_BASELINE};
use kestrel_sim::helicopter::HelicopterBody;

use crate::params::with_initial;
use crate::{EpisodeLength, Task, TaskError};

/// The hover task, built from a [`HoverConfig`].
pub struct HoverTask {
    config: HoverConfig,
    space: ParamSpace,
    initial: Vec<f64>,
    objective: HoverObjective,
}

impl HoverTask {
    /// The objective itself, with its episodes.
    pub fn hover(&self) -> &HoverObjective {
        &self.objective
    }

    /// The airframe: the config's URDF, or the bundled one.
    fn load_body(config: &HoverConfig) -> Result<HelicopterBody, TaskError> {
        match &config.robot.urdf {
            Some(path) => HelicopterBody::from_file(path).map_err(|e| TaskError::Robot {
                key: "robot.urdf",
                source: Box::new(e),
            }),
            None => Ok(HelicopterBody::bundled()),
        }
    }
}

impl Task for HoverTask {
    const NAME: &'static str = "hover";
    type Config = HoverConfig;
    type Score = HoverScore;
    type Evaluation = HoverEvaluation;
    type Watched = HoverWatched;

    fn new(config: HoverConfig) -> Result<Self, TaskError> {
        config.validate()?;
        let body = Self::load_body(&config)?;
        let objective = HoverObjective::new(body, config.env.clone(), config.policy.clone())
            .map_err(|e| e.within("env"))?;
        let initial = with_initial(&HOVER_PARAM_NAMES, &WEAK_BASELINE, &config.initial);
        let space = ParamSpace::new(HOVER_PARAM_SCALE.to_vec())
            .expect("the hover scales are positive constants");
        Ok(Self {
            config,
            space,
            initial,
            objective,
        })
    }

    fn config(&self) -> &HoverConfig {
        &self.config
    }

    fn search_config(&self) -> &SearchConfig {
        &self.config.search
    }

    fn held_out_episodes(&self) -> usize {
        self.config.eval.episodes
    }

    fn episode_length(&self) -> EpisodeLength {
        EpisodeLength::Steps(self.config.env.episode_steps)
    }

    fn param_names(&self) -> &'static [&'static str] {
        &HOVER_PARAM_NAMES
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
        vec![&self.objective]
    }

    fn score(&self, evaluator: &dyn Evaluator, params: &[f64], seeds: &[u64]) -> HoverScore {
        HoverScore::of(&evaluator.evaluate(&self.objective, params, seeds))
    }

    fn evaluate(
        &self,
        evaluator: &dyn Evaluator,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
    ) -> HoverEvaluation {
        let before = self.score(evaluator, initial, seeds);
        let after = self.score(evaluator, theta, seeds);
        HoverEvaluation::new(&before, &after, seeds.len(), self.config.env.episode_steps)
    }

    fn watch(&self, params: &[f64], seed: u64) -> Result<HoverWatched, TaskError> {
        let mut recorder = watch::Recorder::default();
        self.objective.episode(params, seed, &mut recorder);
        Ok(recorder.finish(self.objective.body()))
    }
}
