//! The quadruped half of `kestrel bench`: the bundled Aibo standing and trotting with the
//! default gait on flat ground (contacts and the servo model on), through the crates' own
//! objective and episode loop.

use std::time::Instant;

use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::run_episode;
use kestrel_tasks::gait::{GaitObjective, GaitObjectiveSection};

/// The gait objective of the bundled Aibo under `config`, scored as `kestrel gait` scores.
pub fn aibo_objective(config: &QuadrupedConfig) -> anyhow::Result<GaitObjective> {
    let robot = QuadrupedRobot::aibo(config)?;
    Ok(GaitObjective::new(
        robot,
        config.clone(),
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
        kestrel_tasks::gait::GaitEpisode::Ran(m) => m,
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
