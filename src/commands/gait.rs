//! `kestrel gait`: the gait task plugged into the shared search command.

use std::path::PathBuf;
use std::sync::Arc;

use kestrel_optim::{ParamSpace, SearchConfig};
use kestrel_policies::gait::PARAM_NAMES;
use serde::Serialize;

use crate::cli::SearchArgs;
use crate::commands::search::{self, SearchTask, TaskReport};
use crate::error::InputError;
use crate::run_dir;
use crate::tasks::gait::{
    GaitEpisode, GaitRunConfig, GaitTask, GaitTrajectoryRow, RobustnessRow, gait_samples,
    gait_scale, robustness, score,
};

/// The `eval` block of a gait summary.
#[derive(Debug, Serialize)]
pub struct GaitEvalBlock {
    /// Mean held-out score of the final gait (speed minus fall penalties), m/s.
    pub objective: f64,
    /// The same for the initial gait, same seeds.
    pub initial_objective: f64,
    /// Held-out episodes.
    pub episodes: usize,
    /// Episode length, s.
    pub episode_s: f32,
    /// Mean forward speed of the final gait, m/s.
    pub speed_m_s: f64,
    /// Mean forward speed of the initial gait, m/s.
    pub initial_speed_m_s: f64,
    /// Episodes of the final gait that fell.
    pub falls: u32,
    /// Episodes of the initial gait that fell.
    pub initial_falls: u32,
    /// Mean foot slip of the final gait while in contact, m/s.
    pub foot_slip_m_s: f64,
    /// Largest torso tilt of the final gait, degrees.
    pub max_tilt_deg: f64,
    /// Mean fraction of joint-substeps the final gait's servos were saturated.
    pub saturation: f64,
    /// Slowest mean speed of the final gait over the robustness sweep, m/s.
    pub robust_min_speed_m_s: Option<f64>,
    /// Falls of the final gait over the whole robustness sweep.
    pub robust_falls: Option<u32>,
    /// Each setting of the sweep.
    pub robustness: Vec<RobustnessRow>,
}

/// The gait task as the search command sees it.
pub struct Gait;

impl SearchTask for Gait {
    const NAME: &'static str = "gait";
    type Config = GaitRunConfig;
    type Objective = GaitTask;

    fn search_config(config: &GaitRunConfig) -> &SearchConfig {
        &config.search
    }

    fn held_out_episodes(config: &GaitRunConfig) -> usize {
        config.eval.episodes
    }

    fn input_files(config: &GaitRunConfig) -> Vec<(String, PathBuf)> {
        vec![("robot.urdf".to_owned(), config.robot.urdf.clone())]
    }

    fn build(config: &GaitRunConfig) -> Result<GaitTask, InputError> {
        config.task_instance()
    }

    fn space(config: &GaitRunConfig) -> Result<ParamSpace, InputError> {
        let task = config.task_instance()?;
        let (lower, upper) = task.bounds();
        ParamSpace::new(gait_scale(task.leg_length_m()))
            .and_then(|s| s.with_bounds(lower, upper))
            .map_err(|e| InputError::new(e.to_string()))
    }

    fn initial(config: &GaitRunConfig) -> Vec<f64> {
        // The default gait, overridden by `[initial]`, clamped into the search bounds.
        match config.task_instance() {
            Ok(task) => {
                let (lower, upper) = task.bounds();
                task.initial_params(&config.initial)
                    .iter()
                    .zip(lower.iter().zip(&upper))
                    .map(|(v, (lo, hi))| v.clamp(*lo, *hi))
                    .collect()
            }
            Err(_) => vec![f64::NAN; 12],
        }
    }

    fn param_names(_config: &GaitRunConfig) -> Vec<&'static str> {
        PARAM_NAMES.to_vec()
    }

    fn report(
        config: &GaitRunConfig,
        task: &GaitTask,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
        pool: &Arc<rayon::ThreadPool>,
    ) -> anyhow::Result<TaskReport> {
        let before = score(task, initial, seeds, pool);
        let after = score(task, theta, seeds, pool);
        let sweep_seeds = &seeds[..config.eval.robustness_episodes.min(seeds.len())];
        let sweep = if sweep_seeds.is_empty() {
            Vec::new()
        } else {
            robustness(task, theta, sweep_seeds, pool)
        };
        let mut trajectory = Vec::new();
        let mut observations = Vec::new();
        if let Some(&seed) = seeds.first() {
            let episode = task.episode_watched(theta, seed, |_, obs, action| {
                if action.is_some() {
                    trajectory.push(GaitTrajectoryRow::from_observation(obs));
                }
                observations.push(*obs);
            });
            // A diverged step's observation is blank (zeros), not a place the robot went.
            if matches!(episode, GaitEpisode::Ran(m) if m.diverged) {
                observations.pop();
            }
        }
        let samples = gait_samples(&task.robot().legs, &observations);
        let eval = GaitEvalBlock {
            objective: after.objective,
            initial_objective: before.objective,
            episodes: seeds.len(),
            episode_s: config.env.episode_s,
            speed_m_s: after.speed_m_s,
            initial_speed_m_s: before.speed_m_s,
            falls: after.falls,
            initial_falls: before.falls,
            foot_slip_m_s: after.foot_slip_m_s,
            max_tilt_deg: after.max_tilt_deg,
            saturation: after.saturation,
            robust_min_speed_m_s: sweep.iter().map(|r| r.speed_m_s).reduce(f64::min),
            robust_falls: (!sweep.is_empty()).then(|| sweep.iter().map(|r| r.falls).sum()),
            robustness: sweep,
        };
        let mut message = format!(
            "held-out ({} episodes of {} s): speed {:.3} m/s (initial {:.3}), falls {} \
             (initial {}), foot slip {:.3} m/s, max tilt {:.1} deg, saturation {:.1}%",
            eval.episodes,
            eval.episode_s,
            eval.speed_m_s,
            eval.initial_speed_m_s,
            eval.falls,
            eval.initial_falls,
            eval.foot_slip_m_s,
            eval.max_tilt_deg,
            100.0 * eval.saturation
        );
        for r in &eval.robustness {
            message.push_str(&format!(
                "\n  robustness {:<22} speed {:.3} m/s, falls {}",
                r.setting, r.speed_m_s, r.falls
            ));
        }
        Ok(TaskReport {
            held_out: [before.objective, after.objective],
            eval: serde_json::to_value(&eval)?,
            files: vec![
                (run_dir::TRAJECTORY, run_dir::rows_csv(&trajectory)?),
                (
                    run_dir::GAIT_PLOT,
                    crate::plots::gait_svg(&samples)
                        .map_err(|e| anyhow::anyhow!("cannot draw the gait plot: {e}"))?
                        .into_bytes(),
                ),
            ],
            message,
            summary: [(
                "robot".to_owned(),
                serde_json::json!(task.robot().model.name),
            )]
            .into_iter()
            .collect(),
        })
    }
}

/// Runs `kestrel gait`.
pub fn run(args: &SearchArgs) -> anyhow::Result<()> {
    search::run::<Gait>(args)
}
