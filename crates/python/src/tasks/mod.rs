//! kestrel's tasks from Python: `HoverTask` and `GaitTask`, built once from a config, whose
//! batches run in Rust on this process's rayon pool with the GIL released.

mod classes;
mod replay;

pub use classes::{PyGaitTask, PyHoverTask};

use std::path::Path;

use kestrel_config::file::{load, peek_kind};
use kestrel_config::{ConfigFile, Override, Valid};
use kestrel_optim::{Evaluator, ExploreJob, ExploredRollout, Job, Objective, Rollout};
use kestrel_tasks::Task;
use pyo3::PyResult;

use crate::errors::{runtime_error, value_error};

/// A task and the resolved config it was built from (what a Ray actor builds its own from).
pub struct Built<T: Task> {
    pub task: T,
    pub config_toml: String,
}

impl<T: Task> Built<T> {
    /// From a config file with `--set`-style overrides, errors located as the CLI locates
    /// them (`FILE:LINE:COLUMN`, or `--set KEY`).
    pub fn from_config(path: &Path, overrides: &[Override]) -> PyResult<Self> {
        // The kind first: a gait config read as a hover one fails on its first gait key.
        let kind = peek_kind(path).map_err(value_error)?;
        if kind != T::Config::KIND {
            return Err(value_error(format!(
                "{}: key `task` is \"{}\" but a {} config was expected",
                path.display(),
                kind.name(),
                T::NAME
            )));
        }
        let (config, source) = load::<T::Config>(path, overrides).map_err(value_error)?;
        let config_toml = toml::to_string(&config).map_err(value_error)?;
        let task = kestrel_run::build_task::<T>(config, &source).map_err(value_error)?;
        Ok(Self { task, config_toml })
    }

    /// From a resolved config's text (`config_toml` of a task built by `from_config`).
    pub fn from_toml(text: &str) -> PyResult<Self> {
        let config: T::Config =
            toml::from_str(text).map_err(|e| value_error(format!("config text: {e}")))?;
        if config.kind() != T::Config::KIND {
            return Err(value_error(format!(
                "config text: key `task` is \"{}\" but a {} config was expected",
                config.kind().name(),
                T::NAME
            )));
        }
        let config_toml = text.to_owned();
        let config = Valid::new(config).map_err(|e| value_error(format!("config text: {e}")))?;
        let task = T::new(config).map_err(|e| value_error(format!("config text: {e}")))?;
        Ok(Self { task, config_toml })
    }

    /// The objective at `index` of [`Task::objectives`], the numbering every process that
    /// builds the same config agrees on.
    pub fn objective(&self, index: usize) -> PyResult<&dyn Objective> {
        let all = self.task.objectives();
        let n = all.len();
        all.get(index).copied().ok_or_else(|| {
            value_error(format!(
                "objective index {index} is out of range: {} has {n}",
                T::NAME
            ))
        })
    }
}

/// The return of each row of `points` on the seed of the same row.
pub fn returns(
    evaluator: &dyn Evaluator,
    objective: &dyn Objective,
    points: &[f64],
    seeds: &[u64],
) -> PyResult<Vec<f64>> {
    let jobs: Vec<Job> = seeds
        .iter()
        .enumerate()
        .map(|(point, &seed)| Job { point, seed })
        .collect();
    let rollouts = evaluator
        .rollouts(objective, points, &jobs)
        .map_err(runtime_error)?;
    Ok(rollouts.iter().map(|r| r.episode_return).collect())
}

/// The return of `params` on each of `seeds` and its exact gradient (`dim` values per seed,
/// row-major), in seed order: the analytic estimator's batch.
pub fn gradients(
    evaluator: &dyn Evaluator,
    objective: &dyn Objective,
    params: &[f64],
    seeds: &[u64],
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let differentiable = objective.as_differentiable().ok_or_else(|| {
        value_error(
            "this task's return has no exact gradient here: the analytic gradient \
             differentiates the direct integrator (env.integrator = \"direct\")",
        )
    })?;
    let mut gradients = Vec::new();
    let rollouts = evaluator
        .gradients(differentiable, params, seeds, &mut gradients)
        .map_err(runtime_error)?;
    Ok((
        rollouts.iter().map(|r| r.episode_return).collect(),
        gradients,
    ))
}

/// Rollouts of jobs given as two columns (point row, seed), in job order.
pub fn rollouts(
    evaluator: &dyn Evaluator,
    objective: &dyn Objective,
    points: &[f64],
    n_points: usize,
    job_points: &[u64],
    job_seeds: &[u64],
) -> PyResult<Vec<Rollout>> {
    let mut jobs = Vec::with_capacity(job_points.len());
    for (&point, &seed) in job_points.iter().zip(job_seeds) {
        let point = usize::try_from(point)
            .ok()
            .filter(|&p| p < n_points)
            .ok_or_else(|| {
                value_error(format!(
                    "job point {point} is out of range: the batch has {n_points} points"
                ))
            })?;
        jobs.push(Job { point, seed });
    }
    evaluator
        .rollouts(objective, points, &jobs)
        .map_err(runtime_error)
}

/// Exploring rollouts of `params` (lr-action), in job order.
pub fn explore(
    evaluator: &dyn Evaluator,
    objective: &dyn Objective,
    params: &[f64],
    jobs: &[ExploreJob],
    sigma: f64,
) -> PyResult<Vec<ExploredRollout>> {
    let exploring = objective
        .as_exploring()
        .ok_or_else(|| value_error("this objective does not explore (lr-action)"))?;
    let mut out = Vec::new();
    evaluator
        .explore(exploring, params, jobs, sigma, &mut out)
        .map_err(runtime_error)?;
    Ok(out)
}
