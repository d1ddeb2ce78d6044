//! The Python classes `HoverTask` and `GaitTask`: one macro, so that the two cannot drift;
//! a task's own methods (the gait's replay in another engine) are passed to it as a block.

use std::path::PathBuf;

use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods,
    PyReadonlyArray1, PyReadonlyArray2,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};

use kestrel_optim::ExploreJob;
use kestrel_tasks::{GaitTask, HoverTask, Task};

use super::{Built, replay};
use crate::errors::{runtime_error, value_error};
use crate::joints::ActuatedJoints;
use crate::{arrays, convert, pools, wire};

/// A batch's returns (`[N]`) and their gradients (`[N, dim]`), as numpy arrays.
type ReturnsAndGradients<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

macro_rules! task_class {
    ($class:ident, $task:ty, $name:literal, $doc:literal $(, { $($own:tt)* })?) => {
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
                let out =
                    py.detach(|| super::returns(&evaluator, task.objective(), &points, &seeds))?;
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
                let report = py
                    .detach(|| task.score_report(&evaluator, &params, episodes))
                    .map_err(runtime_error)?;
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

            $($($own)*)?
        }
    };
}

task_class!(
    PyHoverTask,
    HoverTask,
    "HoverTask",
    "The hover task: the lecture's 12-parameter controller flying the rapier helicopter.",
    {
        /// The return of `params` (dim values) on each scenario seed (uint64 `[N]`) and its
        /// exact gradient with respect to the parameters, as float64 `[N]` and `[N, dim]`:
        /// forward-mode dual numbers through the whole rollout, as `search.method =
        /// "analytic"` computes it. A crashed episode's gradient is that of the flight before
        /// the crash. In Rust on `threads` workers (default: one per core), with the GIL
        /// released. `ValueError` where the config's integrator is not `"direct"`.
        #[pyo3(signature = (params, seeds, threads=None))]
        fn gradient<'py>(
            &self,
            py: Python<'py>,
            params: PyArrayLike1<'py, f64, AllowTypeChange>,
            seeds: PyReadonlyArray1<'py, u64>,
            threads: Option<usize>,
        ) -> PyResult<ReturnsAndGradients<'py>> {
            let params = arrays::vector("params", &params, Some(self.dim()))?;
            let seeds = arrays::vector("seeds", &seeds, None)?;
            let evaluator = pools::evaluator(threads)?;
            let task = &self.0.task;
            let (returns, gradients) =
                py.detach(|| super::gradients(&evaluator, task.objective(), &params, &seeds))?;
            let rows = returns.len();
            let gradients = PyArray1::from_vec(py, gradients).reshape([rows, self.dim()])?;
            Ok((PyArray1::from_vec(py, returns), gradients))
        }
    }
);
task_class!(
    PyGaitTask,
    GaitTask,
    "GaitTask",
    "The gait task: Kohl & Stone's 12-parameter trot on a URDF quadruped.",
    {
        /// The joint targets the gait of `params` sends at each control step of an episode
        /// `seconds` long (default: the held-out `env.episode_s`), as float32
        /// `[steps, n]` (`n` the robot's actuated joints, in the environment's action
        /// order), exactly the values an episode computes; row 0 is the starting posture.
        /// `ValueError` if `params` are not a valid gait.
        #[pyo3(signature = (params, seconds=None))]
        fn gait_targets<'py>(
            &self,
            py: Python<'py>,
            params: PyArrayLike1<'py, f64, AllowTypeChange>,
            seconds: Option<f32>,
        ) -> PyResult<Bound<'py, PyArray2<f32>>> {
            let params = arrays::vector("params", &params, Some(self.dim()))?;
            let objective = self.0.task.gait();
            let steps = replay::steps_in(objective.env_config(), seconds)?;
            let targets = replay::gait_targets(objective, &params, steps).map_err(value_error)?;
            let joints = ActuatedJoints::of(objective.robot());
            let flat: Vec<f32> = targets.iter().flat_map(|t| joints.pick(t)).collect();
            PyArray1::from_vec(py, flat).reshape([steps, joints.len()])
        }

        /// The posture (float32 `[n]`, as a row of `gait_targets`) the gait of `params`
        /// starts an episode standing in.
        fn starting_posture<'py>(
            &self,
            py: Python<'py>,
            params: PyArrayLike1<'py, f64, AllowTypeChange>,
        ) -> PyResult<Bound<'py, PyArray1<f32>>> {
            let params = arrays::vector("params", &params, Some(self.dim()))?;
            let objective = self.0.task.gait();
            let posture = replay::starting_posture(objective, &params).map_err(value_error)?;
            let joints = ActuatedJoints::of(objective.robot());
            Ok(PyArray1::from_iter(py, joints.pick(&posture)))
        }

        /// What a replay of the held-out episodes in another engine needs, as a dict: the
        /// URDF, each actuated leg joint's servo (name, effort, no-load speed, damping,
        /// limits, kp, kd) in target order, the armature, time steps, friction range, fall
        /// rule, body frame, hip centre, feet and the loader's warnings.
        fn replay_setup<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            convert::to_python(py, &replay::replay_setup(self.0.task.gait()))
        }

        /// kestrel's episode of `targets` (`[steps, n]`, one row per control step, as
        /// `gait_targets` gives them) under the held-out settings on flat ground with
        /// friction `friction` (default: the middle of `env.friction`), starting standing in
        /// `initial` (`[n]`, default: row 0), until the targets run out or the robot falls.
        /// A dict: `metrics` (the env's), `friction`, and per observation (the reset, then
        /// every step) `time_s`, `hip_position_m` `[T, 3]`, `roll_pitch_deg` `[T, 2]` and
        /// `joint_positions` `[T, n]`.
        #[pyo3(signature = (targets, initial=None, friction=None))]
        fn play<'py>(
            &self,
            py: Python<'py>,
            targets: PyArrayLike2<'py, f32, AllowTypeChange>,
            initial: Option<PyArrayLike1<'py, f32, AllowTypeChange>>,
            friction: Option<f32>,
        ) -> PyResult<Bound<'py, PyDict>> {
            let objective = self.0.task.gait();
            let joints = ActuatedJoints::of(objective.robot());
            let (flat, rows) = arrays::matrix("targets", &targets, joints.len())?;
            if rows == 0 {
                return Err(value_error("targets must have at least one row"));
            }
            let targets: Vec<[f32; 12]> = flat
                .chunks_exact(joints.len())
                .map(|row| joints.spread(row))
                .collect();
            let initial = match initial {
                Some(q) => joints.spread(&arrays::vector("initial", &q, Some(joints.len()))?),
                None => targets[0],
            };
            let config = objective.env_config();
            let friction = replay::friction_or_middle(config, friction)?;
            let flat_ground = replay::flat_config(config, friction, rows)?;
            let played = py
                .detach(|| replay::play(objective.robot(), flat_ground, initial, &targets))
                .map_err(value_error)?;
            played_dict(py, &played, joints, friction)
        }
    }
);

/// [`replay::Played`] as the dict `GaitTask.play` returns.
fn played_dict<'py>(
    py: Python<'py>,
    played: &replay::Played,
    joints: ActuatedJoints,
    friction: f32,
) -> PyResult<Bound<'py, PyDict>> {
    let obs = &played.observations;
    let n = obs.len();
    let time: Vec<f32> = obs.iter().map(|o| o.time).collect();
    let hips: Vec<f32> = obs.iter().flat_map(|o| o.torso_position).collect();
    let tilt: Vec<f32> = obs
        .iter()
        .flat_map(|o| o.roll_pitch.map(f32::to_degrees))
        .collect();
    let q: Vec<f32> = obs
        .iter()
        .flat_map(|o| joints.pick(&o.joint_positions))
        .collect();
    let out = PyDict::new(py);
    out.set_item("metrics", convert::to_python(py, &played.metrics)?)?;
    out.set_item("friction", friction)?;
    out.set_item("time_s", PyArray1::from_vec(py, time))?;
    out.set_item(
        "hip_position_m",
        PyArray1::from_vec(py, hips).reshape([n, 3])?,
    )?;
    out.set_item(
        "roll_pitch_deg",
        PyArray1::from_vec(py, tilt).reshape([n, 2])?,
    )?;
    out.set_item(
        "joint_positions",
        PyArray1::from_vec(py, q).reshape([n, joints.len()])?,
    )?;
    Ok(out)
}
