//! The hover task: the lecture's 12-parameter controller (or the 15-parameter one with
//! integral action, `policy.class`) flying the rapier helicopter in the published gusts;
//! scored by the episode return, the RMS position error and crashes, in the config's wind
//! and in each competition wind.

mod config;
mod explore;
mod gradient;
mod objective;
mod score;
mod watch;
mod wind;

pub use config::{HoverConfig, HoverRobotSection};
pub use objective::{HoverObjective, metric};
pub use score::{HoverEvaluation, HoverScore};
pub use watch::{HoverTrajectoryRow, HoverWatched, hover_poses, hover_scene};
pub use wind::{WIND_SWEEP, WindRow, wind_settings};

use kestrel_config::{KeyError, Valid};
use kestrel_optim::{Evaluator, EvaluatorError, Objective, ParamSpace, SearchConfig};
use kestrel_sim::helicopter::HelicopterBody;

use crate::params::with_initial;
use crate::{EpisodeLength, Task, TaskError};

/// The hover task, built from a [`HoverConfig`]: the search objective and one objective per
/// wind of the held-out wind sweep.
///
/// # Capabilities beside [`Objective`]
///
/// Its objective ([`Task::objective`], or [`HoverTask::hover`] for the concrete
/// [`HoverObjective`]) is an [`ExploringObjective`](kestrel_optim::ExploringObjective), for
/// `lr-action`, and on the direct integrator (`env.integrator = "direct"`, the default) a
/// [`Differentiable`](kestrel_optim::Differentiable) one: the exact gradient of a
/// scenario's return, for the `analytic` estimator and for an optimiser of your own. A
/// caller holding a `&dyn Objective` finds them at run time, as the search does:
/// `as_exploring()` and `as_differentiable()` return `None` where the task has no such
/// capability (the gait's contacts, the hover on the pipeline integrator).
///
/// ```
/// use kestrel_config::Validate;
/// use kestrel_optim::{Differentiable, Objective};
/// use kestrel_tasks::{HoverConfig, HoverTask, Task};
///
/// let config: HoverConfig = toml::from_str(r#"
///     task = "hover"
///     [env]
///     episode_steps = 50
/// "#).unwrap();
/// let task = HoverTask::new(config.validated().unwrap()).unwrap();
/// let exact: &dyn Differentiable = task
///     .objective()
///     .as_differentiable()
///     .expect("the hover on the direct integrator has an exact gradient");
/// let (theta, seed) = (task.initial(), task.held_out_seeds(1)[0]);
/// let mut gradient = vec![0.0; exact.dim()];
/// let rollout = exact.gradient(theta, seed, &mut gradient);
///
/// // The same episode as a rollout's, and a small step along the gradient raises its return.
/// let plain = task.objective().rollout(theta, seed).episode_return;
/// assert!((rollout.episode_return - plain).abs() <= 1e-6 * plain.abs());
/// let norm = gradient.iter().map(|g| g * g).sum::<f64>().sqrt();
/// let step: Vec<f64> = theta.iter().zip(&gradient).map(|(t, g)| t + 1e-3 * g / norm).collect();
/// assert!(task.objective().rollout(&step, seed).episode_return > plain);
///
/// // The pipeline integrator is not what the gradient differentiates: no capability.
/// let pipeline: HoverConfig = toml::from_str(r#"
///     task = "hover"
///     [env]
///     integrator = "pipeline"
/// "#).unwrap();
/// let pipeline = HoverTask::new(pipeline.validated().unwrap()).unwrap();
/// assert!(pipeline.objective().as_differentiable().is_none());
/// ```
pub struct HoverTask {
    config: Valid<HoverConfig>,
    space: ParamSpace,
    initial: Vec<f64>,
    objective: HoverObjective,
    wind: Vec<(String, HoverObjective)>,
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

    /// The initial and the final parameters in each wind of the sweep, on `seeds`.
    pub fn wind_sweep(
        &self,
        evaluator: &dyn Evaluator,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
    ) -> Result<Vec<WindRow>, EvaluatorError> {
        self.wind
            .iter()
            .map(|(setting, objective)| {
                let score = |params| {
                    let e = evaluator.evaluate(objective, params, seeds)?;
                    Ok::<_, EvaluatorError>(HoverScore::of(&e))
                };
                Ok(WindRow::new(setting, &score(initial)?, &score(theta)?))
            })
            .collect()
    }
}

impl Task for HoverTask {
    const NAME: &'static str = "hover";
    type Config = HoverConfig;
    type Score = HoverScore;
    type Evaluation = HoverEvaluation;
    type Watched = HoverWatched;

    fn new(config: Valid<HoverConfig>) -> Result<Self, TaskError> {
        let body = Self::load_body(&config)?;
        let objective_in = |env| {
            HoverObjective::new(body.clone(), env, config.policy.clone())
                .map_err(|e| e.within("env"))
        };
        let env = config.part();
        let objective = objective_in(env.clone())?;
        let wind = wind_settings(&env)
            .map_err(|e| e.within("env"))?
            .into_iter()
            .map(|(setting, env)| Ok((setting, objective_in(env)?)))
            .collect::<Result<_, KeyError>>()?;
        let class = config.policy.class;
        let initial = with_initial(class.names(), class.default_initial(), &config.initial);
        let space = ParamSpace::new(class.scale().to_vec())
            .expect("the hover scales are positive constants");
        Ok(Self {
            config,
            space,
            initial,
            objective,
            wind,
        })
    }

    fn config(&self) -> &Valid<HoverConfig> {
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
        self.config.policy.class.names()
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
        all.extend(self.wind.iter().map(|(_, o)| o as &dyn Objective));
        all
    }

    fn score(
        &self,
        evaluator: &dyn Evaluator,
        params: &[f64],
        seeds: &[u64],
    ) -> Result<HoverScore, EvaluatorError> {
        Ok(HoverScore::of(&evaluator.evaluate(
            &self.objective,
            params,
            seeds,
        )?))
    }

    fn evaluate(
        &self,
        evaluator: &dyn Evaluator,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
    ) -> Result<HoverEvaluation, EvaluatorError> {
        let before = self.score(evaluator, initial, seeds)?;
        let after = self.score(evaluator, theta, seeds)?;
        let wind = self.wind_sweep(evaluator, initial, theta, seeds)?;
        Ok(HoverEvaluation::new(
            &before,
            &after,
            seeds.len(),
            self.config.env.episode_steps,
            wind,
        ))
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
    use kestrel_config::Validate;
    use kestrel_optim::LocalEvaluator;

    /// The task for `config`, checked as a config file is: its refusals are `TaskError`s.
    fn build(config: HoverConfig) -> Result<HoverTask, TaskError> {
        HoverTask::new(config.validated()?)
    }

    fn short_task() -> HoverTask {
        let mut config = HoverConfig::default();
        config.env.episode_steps = 60;
        build(config).unwrap()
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
        let one = task
            .score(&LocalEvaluator::new(1).unwrap(), task.initial(), &seeds)
            .unwrap();
        let three = task
            .score(&LocalEvaluator::new(3).unwrap(), task.initial(), &seeds)
            .unwrap();
        assert_eq!(one, three);
        assert_eq!(one.crashes, 0);
        // Gains of 1e3 crash the helicopter at once, and the crash penalty is scored.
        let wild = vec![1e3; 12];
        let crashed = task
            .score(&LocalEvaluator::new(2).unwrap(), &wild, &seeds)
            .unwrap();
        assert_eq!(crashed.crashes, 6);
        assert!(
            crashed.objective < 100.0 * one.objective,
            "{crashed:?} vs {one:?}"
        );
    }

    #[test]
    fn the_integral_class_has_its_own_names_space_and_initial_point() {
        let mut config = HoverConfig::default();
        config.env.episode_steps = 60;
        config.policy.class = kestrel_policies::HoverClass::Integral15;
        config.initial.insert("aileron_iy".into(), 0.003);
        let task = build(config).unwrap();
        assert_eq!(task.param_names().len(), 15);
        assert_eq!(task.param_names()[14], "aileron_iy");
        assert_eq!(task.space().dim(), 15);
        assert_eq!(task.objective().dim(), 15);
        let mut expected = kestrel_policies::INTEGRAL_INITIAL;
        expected[14] = 0.003;
        assert_eq!(task.initial(), &expected[..]);
        assert!(task.objectives().iter().all(|o| o.dim() == 15));
        let watched = task.watch(task.initial(), 1).unwrap();
        assert_eq!(watched.rows().len(), 60);
        // An integral gain is no parameter of the lecture's class.
        let mut config = HoverConfig::default();
        config.initial.insert("aileron_iy".into(), 0.003);
        let e = build(config).err().expect("refused");
        assert!(
            matches!(&e, TaskError::Config(k) if k.key == "initial.aileron_iy"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_config_is_refused_naming_the_key() {
        let mut config = HoverConfig::default();
        config.env.ground_depth_m = 0.1;
        let e = build(config).err().expect("refused");
        assert!(
            matches!(&e, TaskError::Config(k) if k.key == "env.ground_depth_m"),
            "{e}"
        );
        let mut config = HoverConfig::default();
        config.initial.insert("collective_x".into(), 0.0);
        let e = build(config).err().expect("refused");
        assert!(
            matches!(&e, TaskError::Config(k) if k.key == "initial.collective_x"),
            "{e}"
        );
    }
}
