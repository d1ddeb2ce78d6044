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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Watched;
    use kestrel_optim::LocalEvaluator;

    fn short_task() -> HoverTask {
        let mut config = HoverConfig::default();
        config.env.episode_steps = 60;
        HoverTask::new(config).unwrap()
    }

    #[test]
    fn the_watched_episode_is_the_one_the_search_scores() {
        let task = short_task();
        let watched = task.watch(task.initial(), 3).unwrap();
        let rollout = task.objective().rollout(task.initial(), 3);
        let rewards: f64 = watched.rows().iter().map(|r| r.reward).sum();
        assert_eq!(rewards, rollout.episode_return);
        assert_eq!(watched.rows().len(), 60);
        assert_eq!(
            watched.scene().frames.len(),
            61,
            "the reset, then every step"
        );
        let last = watched.rows().last().unwrap();
        let squared: f64 = watched
            .rows
            .iter()
            .map(|r| r.x_m * r.x_m + r.y_m * r.y_m + r.z_m * r.z_m)
            .sum();
        assert!(last.time_s > 5.9);
        let recorded = rollout.metrics[metric::SUM_SQUARED_POSITION_M2];
        assert!((squared - recorded).abs() <= 1e-12 * recorded.max(1.0));
    }

    #[test]
    fn a_score_is_the_same_on_any_thread_count_and_counts_crashes() {
        let task = short_task();
        let seeds = task.held_out_seeds(6);
        let one = task.score(&LocalEvaluator::new(1).unwrap(), task.initial(), &seeds);
        let three = task.score(&LocalEvaluator::new(3).unwrap(), task.initial(), &seeds);
        assert_eq!(one, three);
        assert_eq!(one.crashes, 0);
        // Gains of 1e3 crash the helicopter at once, and the crash penalty is scored.
        let wild = vec![1e3; 12];
        let crashed = task.score(&LocalEvaluator::new(2).unwrap(), &wild, &seeds);
        assert_eq!(crashed.crashes, 6);
        assert!(
            crashed.objective < 100.0 * one.objective,
            "{crashed:?} vs {one:?}"
        );
    }

    #[test]
    fn a_bad_config_is_refused_naming_the_key() {
        let mut config = HoverConfig::default();
        config.env.ground_depth_m = 0.1;
        let e = HoverTask::new(config).err().expect("refused");
        assert!(
            matches!(&e, TaskError::Config(k) if k.key == "env.ground_depth_m"),
            "{e}"
        );
        let mut config = HoverConfig::default();
        config.initial.insert("collective_x".into(), 0.0);
        let e = HoverTask::new(config).err().expect("refused");
        assert!(
            matches!(&e, TaskError::Config(k) if k.key == "initial.collective_x"),
            "{e}"
        );
    }
}
