//! The Python classes `HoverTask` and `GaitTask`: one macro, so that the two cannot drift.

use std::path::PathBuf;

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};

use kestrel_optim::ExploreJob;
use kestrel_tasks::{GaitTask, HoverTask, Task};

use super::Built;
use crate::{arrays, convert, pools, wire};

macro_rules! task_class {
    ($class:ident, $task:ty, $name:literal, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(frozen, module = "kestrel_rl._native", name = $name)]
        pub struct $class(pub Built<$task>);

        #[pymethods]
        impl $class {
            /// Builds the task from a config file, with overrides by dotted key
            /// (`{"search.seed": 2}`, the CLI's `--set search.seed=2`).
            #[classmethod]
            #[pyo3(signature = (path, overrides=None))]
            fn from_config(
                _cls: &Bound<'_, PyType>,
                py: Python<'_>,
                path: PathBuf,
                overrides: Option<&Bound<'_, PyDict>>,
            ) -> PyResult<Self> {
                let overrides = convert::overrides(overrides)?;
                py.detach(|| Built::from_config(&path, &overrides)).map(Self)
            }

            /// Builds the task from a resolved config's text (`config_toml`).
            #[classmethod]
            fn from_toml(_cls: &Bound<'_, PyType>, py: Python<'_>, text: String) -> PyResult<Self> {
                py.detach(|| Built::from_toml(&text)).map(Self)
            }

            /// The task's name (`"hover"`, `"gait"`).
            #[getter]
            fn name(&self) -> &'static str {
                <$task as Task>::NAME
            }

            /// Parameters per policy.
            #[getter]
            fn dim(&self) -> usize {
                self.0.task.space().dim()
            }

            /// The parameters' names, in vector order.
            #[getter]
            fn param_names(&self) -> Vec<&'static str> {
                self.0.task.param_names().to_vec()
            }

            /// The initial parameters (the config's `[initial]` over the task's default).
            #[getter]
            fn initial<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, self.0.task.initial())
            }

            /// Each parameter's natural size: the unit of the search's steps.
            #[getter]
            fn scales<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, self.0.task.space().scale())
            }

            /// The search's lower bounds (-inf where unbounded).
            #[getter]
            fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, self.0.task.space().lower())
            }

            /// The search's upper bounds (inf where unbounded).
            #[getter]
            fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, self.0.task.space().upper())
            }

            /// The resolved config (the file, its defaults and the overrides) as TOML.
            #[getter]
            fn config_toml(&self) -> &str {
                &self.0.config_toml
            }

            /// Held-out episodes of the config's `[eval]`.
            #[getter]
            fn held_out_episodes(&self) -> usize {
                self.0.task.held_out_episodes()
            }

            /// How many objectives the task's batches use (`_rollouts` numbers them).
            #[getter]
            fn n_objectives(&self) -> usize {
                self.0.task.objectives().len()
            }

            /// The first `n` held-out scenario seeds: never a seed the search uses.
            fn held_out_seeds<'py>(&self, py: Python<'py>, n: usize) -> Bound<'py, PyArray1<u64>> {
                PyArray1::from_vec(py, self.0.task.held_out_seeds(n))
            }

            /// The episode return of each row of `params` (float64 `[N, dim]`) on the scenario
            /// seed of the same row (uint64 `[N]`), as float64 `[N]`; in Rust on `threads`
            /// workers (default: one per core), with the GIL released.
            #[pyo3(signature = (params, seeds, threads=None))]
            fn evaluate<'py>(
                &self,
                py: Python<'py>,
                params: PyReadonlyArray2<'py, f64>,
                seeds: PyReadonlyArray1<'py, u64>,
                threads: Option<usize>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let (points, rows) = arrays::matrix("params", &params, self.dim())?;
                let seeds = arrays::vector("seeds", &seeds, None)?;
                arrays::same_length("seeds", seeds.len(), "params", rows)?;
                let evaluator = pools::evaluator(threads)?;
                let task = &self.0.task;
                let out = py.detach(|| super::returns(&evaluator, task.objective(), &points, &seeds));
                Ok(PyArray1::from_vec(py, out))
            }

            /// What `kestrel eval --json` reports for `params` (dim values) on the first
            /// `episodes` held-out seeds (default: the config's `eval.episodes`): a dict with
            /// `objective` and the task's metrics.
            #[pyo3(signature = (params, episodes=None, threads=None))]
            fn heldout<'py>(
                &self,
                py: Python<'py>,
                params: PyArrayLike1<'py, f64, AllowTypeChange>,
                episodes: Option<usize>,
                threads: Option<usize>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let params = arrays::vector("params", &params, Some(self.dim()))?;
                let task = &self.0.task;
                let episodes = episodes.unwrap_or_else(|| task.held_out_episodes());
                let evaluator = pools::evaluator(threads)?;
                let report = py.detach(|| task.score_report(&evaluator, &params, episodes));
                convert::to_python(py, &report)
            }

            /// Rollouts of objective `index` for jobs (point row, seed) given as two uint64
            /// columns, in the batch tuple of `kestrel_rl._native` (what a Ray actor runs).
            #[pyo3(signature = (index, points, job_points, job_seeds, threads=None))]
            fn _rollouts<'py>(
                &self,
                py: Python<'py>,
                index: usize,
                points: PyReadonlyArray2<'py, f64>,
                job_points: PyReadonlyArray1<'py, u64>,
                job_seeds: PyReadonlyArray1<'py, u64>,
                threads: Option<usize>,
            ) -> PyResult<Bound<'py, PyTuple>> {
                let objective = self.0.objective(index)?;
                let (points, n_points) = arrays::matrix("points", &points, objective.dim())?;
                let job_points = arrays::vector("job_points", &job_points, None)?;
                let job_seeds = arrays::vector("job_seeds", &job_seeds, Some(job_points.len()))?;
                let evaluator = pools::evaluator(threads)?;
                let rollouts = py.detach(|| {
                    super::rollouts(&evaluator, objective, &points, n_points, &job_points, &job_seeds)
                })?;
                wire::encode_rollouts(py, &rollouts)
            }

            /// Exploring rollouts (lr-action) of objective `index`, one tuple per
            /// (scenario seed, exploration seed) pair.
            #[pyo3(signature = (index, params, scenario_seeds, exploration_seeds, sigma, threads=None))]
            #[allow(clippy::too_many_arguments)] // Python's keyword arguments
            fn _explore<'py>(
                &self,
                py: Python<'py>,
                index: usize,
                params: PyReadonlyArray1<'py, f64>,
                scenario_seeds: PyReadonlyArray1<'py, u64>,
                exploration_seeds: PyReadonlyArray1<'py, u64>,
                sigma: f64,
                threads: Option<usize>,
            ) -> PyResult<Bound<'py, PyList>> {
                let objective = self.0.objective(index)?;
                let params = arrays::vector("params", &params, Some(objective.dim()))?;
                let scenario = arrays::vector("scenario_seeds", &scenario_seeds, None)?;
                let exploration =
                    arrays::vector("exploration_seeds", &exploration_seeds, Some(scenario.len()))?;
                let jobs: Vec<ExploreJob> = scenario
                    .iter()
                    .zip(&exploration)
                    .map(|(&scenario_seed, &exploration_seed)| ExploreJob {
                        scenario_seed,
                        exploration_seed,
                    })
                    .collect();
                let evaluator = pools::evaluator(threads)?;
                let explored =
                    py.detach(|| super::explore(&evaluator, objective, &params, &jobs, sigma))?;
                let items: PyResult<Vec<_>> =
                    explored.iter().map(|r| wire::encode_explored(py, r)).collect();
                PyList::new(py, items?)
            }

            /// Pickled as its resolved config: a copy (in a Ray actor, a `multiprocessing`
            /// worker) rebuilds the same task.
            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
                let rebuild = slf.get_type().getattr("from_toml")?;
                Ok((rebuild, (slf.get().0.config_toml.clone(),)))
            }

            fn __repr__(&self) -> String {
                format!(
                    "{}(dim={}, held_out_episodes={})",
                    $name,
                    self.dim(),
                    self.held_out_episodes()
                )
            }
        }
    };
}

task_class!(
    PyHoverTask,
    HoverTask,
    "HoverTask",
    "The hover task: the lecture's 12-parameter controller flying the rapier helicopter."
);
task_class!(
    PyGaitTask,
    GaitTask,
    "GaitTask",
    "The gait task: Kohl & Stone's 12-parameter trot on a URDF quadruped."
);
