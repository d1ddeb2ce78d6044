//! The quadruped half of `kestrel bench`: the bundled Aibo standing and trotting with the
//! default gait on flat ground (contacts and the servo model on), and batches of gait
//! rollouts on reused worlds.

use std::time::Instant;

use kestrel_policies::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, run_episode};
use kestrel_sim::urdf::{self, LoadOptions};
use kestrel_sim::{Env, EnvPool};
use rayon::prelude::*;

/// The project's Aibo, built in so the benchmark runs from any directory.
const AIBO_URDF: &str = include_str!("../../../assets/aibo.urdf");

/// One worker's world and the default gait driving it (also used by `benches/quadruped.rs`).
pub struct Walker {
    env: QuadrupedEnv,
    gait: GaitController,
}

impl Walker {
    /// The bundled Aibo under `config`, with the default gait for its legs.
    pub fn new(config: &QuadrupedConfig) -> anyhow::Result<Self> {
        let options = LoadOptions {
            repair: config.repair,
            recompute_inertia: config.recompute_inertia,
        };
        let model = urdf::load_str("assets/aibo.urdf", AIBO_URDF, &options)?;
        let robot = kestrel_sim::quadruped::QuadrupedRobot::from_model(model, config)?;
        let mut env = QuadrupedEnv::new(robot, config.clone())?;
        let legs = env.robot().legs.clone();
        let mut gait = GaitController::new(&legs, GaitLocus::default_for(&legs))?;
        env.set_initial_joints(gait.starting_posture());
        Ok(Self { env, gait })
    }

    /// Physics steps per control step.
    pub fn substeps(&self) -> u64 {
        self.env.config().control_substeps as u64
    }

    /// One trotting episode on scenario `seed`.
    pub fn trot(&mut self, seed: u64) -> EpisodeMetrics {
        self.gait.reset();
        let gait = &mut self.gait;
        run_episode(&mut self.env, seed, |obs| gait.act(obs))
    }

    /// One episode holding the gait's first posture: standing, feet on the ground.
    pub fn stand(&mut self, seed: u64) -> EpisodeMetrics {
        let posture = self.gait.starting_posture();
        run_episode(&mut self.env, seed, |_| posture)
    }
}

/// Physics steps per second over `episodes` episodes flown by `fly`.
pub fn steps_per_s(
    walker: &mut Walker,
    episodes: u64,
    fly: fn(&mut Walker, u64) -> EpisodeMetrics,
) -> f64 {
    let substeps = walker.substeps();
    let start = Instant::now();
    let mut steps = 0;
    for seed in 0..episodes {
        steps += fly(walker, seed).steps as u64 * substeps;
    }
    steps as f64 / start.elapsed().as_secs_f64()
}

/// Trotting rollouts per second of one batch over `seeds` on `pool`, each on a reused world.
/// Returns the rate and each rollout's distance, in seed order.
pub fn rollouts_per_s(
    pool: &rayon::ThreadPool,
    walkers: &EnvPool<Walker>,
    seeds: &[u64],
) -> (f64, Vec<f32>) {
    let start = Instant::now();
    let distances: Vec<f32> = pool.install(|| {
        seeds
            .par_iter()
            .map(|&s| walkers.with(|w| w.trot(s).distance_m))
            .collect()
    });
    (
        seeds.len() as f64 / start.elapsed().as_secs_f64(),
        distances,
    )
}

/// Resets `walker` once so the first timed episode does not pay for a cold world.
pub fn warm(walker: &mut Walker) {
    walker.env.reset(0);
}
