//! `kestrel hover`: the hover task plugged into the shared search command.

use std::path::PathBuf;
use std::sync::Arc;

use kestrel_optim::{ParamSpace, SearchConfig};
use kestrel_policies::HOVER_PARAM_NAMES;
use serde::Serialize;

use crate::cli::SearchArgs;
use crate::commands::search::{self, SearchTask, TaskReport};
use crate::error::InputError;
use crate::run_dir;
use crate::tasks::hover::{HoverRunConfig, HoverTask, score};

/// The `eval` block of a hover summary.
#[derive(Debug, Serialize)]
pub struct HoverEvalBlock {
    /// Mean held-out return of the final parameters.
    pub objective: f64,
    /// Mean held-out return of the initial parameters, same seeds.
    pub initial_objective: f64,
    /// Held-out episodes.
    pub episodes: usize,
    /// Control steps per episode.
    pub episode_steps: u32,
    /// RMS position error of the final parameters, m.
    pub rms_position_m: f64,
    /// RMS position error of the initial parameters, m.
    pub initial_rms_position_m: f64,
    /// Episodes of the final parameters that crashed.
    pub crashes: u32,
    /// Episodes of the initial parameters that crashed.
    pub initial_crashes: u32,
}

/// The hover task as the search command sees it.
pub struct Hover;

impl SearchTask for Hover {
    const NAME: &'static str = "hover";
    type Config = HoverRunConfig;
    type Objective = HoverTask;

    fn search_config(config: &HoverRunConfig) -> &SearchConfig {
        &config.search
    }

    fn held_out_episodes(config: &HoverRunConfig) -> usize {
        config.eval.episodes
    }

    fn input_files(config: &HoverRunConfig) -> Vec<(String, PathBuf)> {
        config
            .robot
            .urdf
            .iter()
            .map(|p| ("robot.urdf".to_owned(), p.clone()))
            .collect()
    }

    fn build(config: &HoverRunConfig) -> Result<HoverTask, InputError> {
        config.task_instance()
    }

    fn space(_config: &HoverRunConfig) -> Result<ParamSpace, InputError> {
        ParamSpace::new(HoverTask::scale()).map_err(|e| InputError::new(e.to_string()))
    }

    fn initial(config: &HoverRunConfig) -> Vec<f64> {
        config.initial_params()
    }

    fn param_names(_config: &HoverRunConfig) -> Vec<&'static str> {
        HOVER_PARAM_NAMES.to_vec()
    }

    fn report(
        config: &HoverRunConfig,
        task: &HoverTask,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
        pool: &Arc<rayon::ThreadPool>,
    ) -> anyhow::Result<TaskReport> {
        let before = score(task, initial, seeds, pool);
        let after = score(task, theta, seeds, pool);
        let mut trajectory = Vec::new();
        if let Some(&seed) = seeds.first() {
            task.episode(theta, seed, Some(&mut trajectory));
        }
        let eval = HoverEvalBlock {
            objective: after.objective,
            initial_objective: before.objective,
            episodes: seeds.len(),
            episode_steps: config.env.episode_steps,
            rms_position_m: after.rms_position_m,
            initial_rms_position_m: before.rms_position_m,
            crashes: after.crashes,
            initial_crashes: before.crashes,
        };
        let message = format!(
            "held-out ({} episodes of {} steps): objective {:.3} (initial {:.3}, ratio of costs \
             {:.3}), rms position {:.3} m (initial {:.3} m), crashes {} (initial {})",
            eval.episodes,
            eval.episode_steps,
            eval.objective,
            eval.initial_objective,
            eval.objective / eval.initial_objective,
            eval.rms_position_m,
            eval.initial_rms_position_m,
            eval.crashes,
            eval.initial_crashes
        );
        Ok(TaskReport {
            held_out: [before.objective, after.objective],
            eval: serde_json::to_value(&eval)?,
            files: vec![
                (run_dir::TRAJECTORY, run_dir::rows_csv(&trajectory)?),
                (
                    run_dir::FLIGHT_PLOT,
                    crate::plots::hover_flight_svg(&trajectory)
                        .map_err(|e| anyhow::anyhow!("cannot draw the flight plot: {e}"))?
                        .into_bytes(),
                ),
            ],
            message,
            summary: serde_json::Map::new(),
        })
    }
}

/// Runs `kestrel hover`.
pub fn run(args: &SearchArgs) -> anyhow::Result<()> {
    search::run::<Hover>(args)
}
