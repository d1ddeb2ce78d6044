//! The quadruped half of `kestrel bench`: the bundled Aibo standing and trotting with the
//! default gait on flat ground (contacts and the servo model on), through the crates' own
//! objective and episode loop.

use std::time::Instant;

use kestrel_config::{Valid, Validate};
use kestrel_optim::{Evaluator, Search};
use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::run_episode;
use kestrel_tasks::gait::{
    GaitConfig, GaitObjective, GaitObjectiveSection, GaitPolicySection, GaitScore,
};
use kestrel_tasks::{GaitTask, Task};

/// The gait objective of the bundled Aibo under `config`, scored as `kestrel gait` scores.
pub fn aibo_objective(config: &Valid<QuadrupedConfig>) -> anyhow::Result<GaitObjective> {
    let robot = QuadrupedRobot::aibo(config)?;
    Ok(GaitObjective::new(
        robot,
        config.clone(),
        GaitPolicySection::default(),
        GaitObjectiveSection::default(),
    ))
}

/// One trotting episode of `gait` on `env` from scenario `seed`.
pub fn trot(
    objective: &GaitObjective,
    env: &mut QuadrupedEnv,
    gait: &[f64],
    seed: u64,
) -> EpisodeMetrics {
    match objective.walk(env, gait, seed, &mut ()) {
        kestrel_tasks::gait::GaitEpisode::Ran(m, _) => m,
        kestrel_tasks::gait::GaitEpisode::Invalid(_) => EpisodeMetrics::default(),
    }
}

/// One episode holding `gait`'s first posture: standing, feet on the ground.
pub fn stand(
    objective: &GaitObjective,
    env: &mut QuadrupedEnv,
    gait: &[f64],
    seed: u64,
) -> EpisodeMetrics {
    let Ok(mut controller) = objective.controller(gait) else {
        return EpisodeMetrics::default();
    };
    let posture = controller.starting_posture();
    env.set_initial_joints(posture);
    run_episode(env, seed, &mut |_: &_| posture, &mut ()).outcome
}

/// Physics steps per second over `episodes` episodes run by `episode`.
pub fn steps_per_s(
    env: &mut QuadrupedEnv,
    episodes: u64,
    mut episode: impl FnMut(&mut QuadrupedEnv, u64) -> EpisodeMetrics,
) -> f64 {
    let substeps = env.config().control_substeps as u64;
    let start = Instant::now();
    let mut steps = 0;
    for seed in 0..episodes {
        steps += episode(env, seed).steps as u64 * substeps;
    }
    steps as f64 / start.elapsed().as_secs_f64()
}

/// The shipped gait config, built in so that the benchmark runs from any directory.
pub(super) const GAIT_CONFIG: &str = include_str!("../../../configs/gait.toml");

/// The speed the time-to-gait figure waits for, m/s.
pub const TARGET_SPEED_M_S: f64 = 0.43;

/// Wall seconds of search of the shipped gait config on the bundled Aibo until the current
/// gait's mean forward speed on the iteration's scenarios first reaches
/// [`TARGET_SPEED_M_S`] without a fall (the iteration that measures it included), and that
/// iteration; `None` if the configured iterations end first.
///
/// Speed, not the objective, so that a penalty in the objective does not change what is
/// measured. The search scores the current gait on its scenarios but keeps only the
/// return; its speed is measured again, on the same scenarios (the same rollouts), with
/// the clock stopped.
pub fn seconds_to_target(evaluator: &dyn Evaluator) -> anyhow::Result<Option<(f64, u64)>> {
    let config = toml::from_str::<GaitConfig>(GAIT_CONFIG)?.validated()?;
    let robot = QuadrupedRobot::aibo(&config.part())?;
    seconds_to_target_of(&GaitTask::with_robot(config, robot)?, evaluator)
}

/// [`seconds_to_target`] of any gait task.
pub fn seconds_to_target_of(
    task: &GaitTask,
    evaluator: &dyn Evaluator,
) -> anyhow::Result<Option<(f64, u64)>> {
    let search_config = task.search_config().clone();
    let mut search = Search::new(
        search_config.clone(),
        task.space().clone(),
        task.initial().to_vec(),
    )?;
    let mut seconds = 0.0;
    while !search.is_finished() {
        let iteration = search.state().iteration;
        let theta = search.state().theta.clone();
        let start = Instant::now();
        search.step(evaluator, task.objective())?;
        seconds += start.elapsed().as_secs_f64();
        let plan = search.seeds().scenario_plan(
            search_config.seeding,
            iteration,
            1,
            search_config.episodes,
        );
        let current = evaluator.evaluate(task.objective(), &theta, plan.seeds_for(0))?;
        let speed = GaitScore::of(&current, &task.robot_size(&theta), None);
        if speed.falls == 0 && speed.speed_m_s >= TARGET_SPEED_M_S {
            return Ok(Some((seconds, iteration)));
        }
    }
    Ok(None)
}
