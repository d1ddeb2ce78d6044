//! How rollouts travel between processes through Python (Ray actors and the driver): numpy
//! arrays, so that every f64 arrives bit for bit.
//!
//! A batch of rollouts is the tuple `(returns f64[J], status u8[J], steps u64[J],
//! metrics f64[J, METRICS])`; an exploring rollout is `(rewards f64[T], scores f64[T, dim],
//! status u8)`.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use kestrel_optim::{ExploredRollout, Rollout, RolloutStatus};

use crate::arrays;
use crate::errors::value_error;

fn status_code(status: RolloutStatus) -> u8 {
    match status {
        RolloutStatus::Completed => 0,
        RolloutStatus::Terminated => 1,
        RolloutStatus::Diverged => 2,
    }
}

fn status_of(code: u8) -> PyResult<RolloutStatus> {
    match code {
        0 => Ok(RolloutStatus::Completed),
        1 => Ok(RolloutStatus::Terminated),
        2 => Ok(RolloutStatus::Diverged),
        other => Err(value_error(format!(
            "rollout status {other} is not 0, 1 or 2"
        ))),
    }
}

/// Rollouts as the batch tuple.
pub fn encode_rollouts<'py>(
    py: Python<'py>,
    rollouts: &[Rollout],
) -> PyResult<Bound<'py, PyTuple>> {
    let returns: Vec<f64> = rollouts.iter().map(|r| r.episode_return).collect();
    let status: Vec<u8> = rollouts.iter().map(|r| status_code(r.status)).collect();
    let steps: Vec<u64> = rollouts.iter().map(|r| r.steps).collect();
    let metrics: Vec<f64> = rollouts.iter().flat_map(|r| r.metrics).collect();
    let metrics = PyArray1::from_vec(py, metrics).reshape([rollouts.len(), Rollout::METRICS])?;
    PyTuple::new(
        py,
        [
            PyArray1::from_vec(py, returns).into_any(),
            PyArray1::from_vec(py, status).into_any(),
            PyArray1::from_vec(py, steps).into_any(),
            metrics.into_any(),
        ],
    )
}

/// The batch tuple of `jobs` rollouts back as rollouts.
pub fn decode_rollouts(batch: &Bound<'_, PyAny>, jobs: usize) -> PyResult<Vec<Rollout>> {
    let (returns, status, steps, metrics): (
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, u8>,
        PyReadonlyArray1<'_, u64>,
        PyReadonlyArray2<'_, f64>,
    ) = batch.extract()?;
    let returns = arrays::vector("returns", &returns, Some(jobs))?;
    let status = arrays::vector("status", &status, Some(jobs))?;
    let steps = arrays::vector("steps", &steps, Some(jobs))?;
    let (metrics, rows) = arrays::matrix("metrics", &metrics, Rollout::METRICS)?;
    arrays::same_length("metrics", rows, "the batch", jobs)?;
    (0..jobs)
        .map(|j| {
            let mut m = [0.0; Rollout::METRICS];
            m.copy_from_slice(&metrics[j * Rollout::METRICS..(j + 1) * Rollout::METRICS]);
            Ok(Rollout::new(returns[j], status_of(status[j])?, steps[j]).with_metrics(m))
        })
        .collect()
}

/// One exploring rollout as its tuple.
pub fn encode_explored<'py>(py: Python<'py>, r: &ExploredRollout) -> PyResult<Bound<'py, PyTuple>> {
    let scores = PyArray1::from_slice(py, &r.scores).reshape([r.steps(), r.dim()])?;
    PyTuple::new(
        py,
        [
            PyArray1::from_slice(py, &r.rewards).into_any(),
            scores.into_any(),
            status_code(r.status).into_pyobject(py)?.into_any(),
        ],
    )
}

/// An exploring rollout's tuple written into `out` (its buffers reused).
pub fn decode_explored(
    item: &Bound<'_, PyAny>,
    dim: usize,
    out: &mut ExploredRollout,
) -> PyResult<()> {
    let (rewards, scores, status): (PyReadonlyArray1<'_, f64>, PyReadonlyArray2<'_, f64>, u8) =
        item.extract()?;
    let rewards = arrays::vector("rewards", &rewards, None)?;
    let (scores, rows) = arrays::matrix("scores", &scores, dim)?;
    arrays::same_length("scores", rows, "rewards", rewards.len())?;
    out.clear(dim);
    for (t, reward) in rewards.iter().enumerate() {
        out.push_step(*reward, &scores[t * dim..(t + 1) * dim]);
    }
    out.status = status_of(status)?;
    Ok(())
}
