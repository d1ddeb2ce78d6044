//! An [`Evaluator`] whose batches run elsewhere, through a Python object: how
//! `kestrel_rl.ray.RayEvaluator` (or an evaluator of your own) plugs into the Rust search.
//!
//! The search hands a batch to Rust's `Evaluator`; this one calls back into Python with the
//! objective's index in `Task::objectives()`, the points and the jobs. The Python side runs
//! the jobs wherever it likes (each worker builds the same task from the same resolved
//! config) and returns their results in job order; every sum over them is then taken here,
//! in Rust, in job order, so the search is bit-identical to a local one.
//!
//! The Python protocol: `evaluator._bind(task_name, config_toml)` returns a session with
//! `threads` (int), `rollouts(index, points, job_points, job_seeds)` returning the batch
//! tuple of [`wire`](crate::wire), and `explore(index, params, scenario_seeds,
//! exploration_seeds, sigma)` returning a list of exploring-rollout tuples.

use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use kestrel_optim::{
    Evaluator, EvaluatorError, ExploreJob, ExploredRollout, ExploringObjective, Job, Objective,
    Rollout,
};
use kestrel_tasks::Task;

use crate::wire;

/// Where a remote evaluator leaves the Python exception that stopped the search.
pub type Failure = Arc<Mutex<Option<PyErr>>>;

/// A batch evaluator in Python.
pub struct RemoteEvaluator {
    session: Py<PyAny>,
    threads: usize,
    /// Addresses of the task's objectives, in `Task::objectives()` order: how a batch's
    /// `&dyn Objective` is told apart (the search passes the task's own objects).
    objectives: Vec<usize>,
    failure: Failure,
}

/// The address of the object behind a trait object (its vtable ignored).
fn address<T: ?Sized>(object: &T) -> usize {
    std::ptr::from_ref(object).cast::<()>() as usize
}

impl RemoteEvaluator {
    /// Binds Python evaluator `evaluator` to `task` (attaching to Python to do so); a
    /// failure later is left in `failure`.
    pub fn bind<T: Task>(
        evaluator: &Py<PyAny>,
        task: &T,
        config_toml: &str,
        failure: Failure,
    ) -> PyResult<Self> {
        Python::attach(|py| {
            let session = evaluator
                .bind(py)
                .call_method1("_bind", (T::NAME, config_toml))?;
            let threads: usize = session.getattr("threads")?.extract()?;
            Ok(Self {
                session: session.unbind(),
                threads,
                objectives: task.objectives().into_iter().map(address).collect(),
                failure,
            })
        })
    }

    fn index_of(&self, object: usize) -> PyResult<usize> {
        self.objectives
            .iter()
            .position(|&a| a == object)
            .ok_or_else(|| {
                pyo3::exceptions::PyRuntimeError::new_err(
                    "a batch for an objective that is not one of the task's objectives()",
                )
            })
    }

    /// The result, or (on a Python error) the exception kept for the search's caller to
    /// raise as it was, and an error value that ends the search: made-up results must
    /// never reach a checkpoint, and the run directory keeps the checkpoint of the last
    /// completed iteration, so the run can be resumed.
    fn or_fail<R>(&self, result: PyResult<R>) -> Result<R, EvaluatorError> {
        result.map_err(|e| {
            let error = EvaluatorError::new("the Python evaluator", e.to_string());
            *self.failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
            error
        })
    }

    fn call_rollouts(
        &self,
        objective: &dyn Objective,
        points: &[f64],
        jobs: &[Job],
    ) -> PyResult<Vec<Rollout>> {
        let index = self.index_of(address(objective))?;
        let dim = objective.dim();
        Python::attach(|py| {
            let points = PyArray1::from_slice(py, points).reshape([points.len() / dim, dim])?;
            let job_points = PyArray1::from_vec(py, jobs.iter().map(|j| j.point as u64).collect());
            let job_seeds = PyArray1::from_vec(py, jobs.iter().map(|j| j.seed).collect());
            let batch = self
                .session
                .bind(py)
                .call_method1("rollouts", (index, points, job_points, job_seeds))?;
            wire::decode_rollouts(&batch, jobs.len())
        })
    }

    fn call_explore(
        &self,
        objective: &dyn ExploringObjective,
        params: &[f64],
        jobs: &[ExploreJob],
        sigma: f64,
        out: &mut Vec<ExploredRollout>,
    ) -> PyResult<()> {
        let index = self.index_of(address(objective))?;
        let dim = objective.dim();
        Python::attach(|py| {
            let scenario = PyArray1::from_vec(py, jobs.iter().map(|j| j.scenario_seed).collect());
            let exploration =
                PyArray1::from_vec(py, jobs.iter().map(|j| j.exploration_seed).collect());
            let params = PyArray1::from_slice(py, params);
            let items = self
                .session
                .bind(py)
                .call_method1("explore", (index, params, scenario, exploration, sigma))?;
            let items: Vec<Bound<'_, PyAny>> = items.extract()?;
            crate::arrays::same_length("explore's results", items.len(), "the batch", jobs.len())?;
            out.resize_with(jobs.len(), ExploredRollout::default);
            for (item, o) in items.iter().zip(out.iter_mut()) {
                wire::decode_explored(item, dim, o)?;
            }
            Ok(())
        })
    }
}

impl Evaluator for RemoteEvaluator {
    fn threads(&self) -> usize {
        self.threads
    }

    fn rollouts(
        &self,
        objective: &dyn Objective,
        points: &[f64],
        jobs: &[Job],
    ) -> Result<Vec<Rollout>, EvaluatorError> {
        self.or_fail(self.call_rollouts(objective, points, jobs))
    }

    fn explore(
        &self,
        objective: &dyn ExploringObjective,
        params: &[f64],
        jobs: &[ExploreJob],
        sigma: f64,
        out: &mut Vec<ExploredRollout>,
    ) -> Result<(), EvaluatorError> {
        self.or_fail(self.call_explore(objective, params, jobs, sigma, out))
    }
}
