//! The Python classes: `HoverEnv` and `QuadrupedEnv` (one environment, what the Gymnasium
//! classes wrap) and `HoverVecEnv` and `QuadrupedVecEnv` (many, stepped together).
//!
//! Each holds its environments behind a mutex that is never held by a thread waiting for
//! the GIL: a step takes it with the GIL released and drops it before taking the GIL back,
//! so a thread holding the GIL and waiting for the mutex only waits for the step.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use numpy::{
    AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2, PyArrayMethods, PyReadonlyArray1,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;

use kestrel_sim::helicopter::HoverEnv;
use kestrel_sim::quadruped::QuadrupedEnv;

use super::render::Camera;
use super::stepper::Stepper;
use super::vector::VecStepper;
use super::{Sim, reference};
use crate::{arrays, pools};

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic cannot leave an environment half-stepped here: steps do not panic.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A flat row-major buffer as a numpy `[rows, cols]` array.
fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let rows = values.len() / cols;
    Ok(PyArray1::from_vec(py, values)
        .reshape([rows, cols])?
        .into_any())
}

/// RGB images of `width` x `height`, row-major, as a numpy `uint8 [height, width, 3]` (one
/// environment's) or `[n, height, width, 3]` (a batch of `n`, a vector env's).
fn image(
    py: Python<'_>,
    rgb: Vec<u8>,
    batch: Option<usize>,
    width: u32,
    height: u32,
) -> PyResult<Bound<'_, PyAny>> {
    let (w, h) = (width as usize, height as usize);
    let array = PyArray1::from_vec(py, rgb);
    Ok(match batch {
        None => array.reshape([h, w, 3])?.into_any(),
        Some(n) => array.reshape([n, h, w, 3])?.into_any(),
    })
}

/// The lengths of an environment's observations and actions, fixed when it is built (all of
/// a vector env's environments share its settings, and so its lengths).
#[derive(Clone, Copy)]
struct Lengths {
    observation: usize,
    action: usize,
}

impl Lengths {
    fn of<E: Sim>(env: &E) -> Self {
        Self {
            observation: env.observation_len(),
            action: env.action_len(),
        }
    }
}

/// The bounds and names both classes of a simulator report.
fn describe<'py, E: Sim>(py: Python<'py>, env: &E) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let [low, high] = env.observation_bounds();
    d.set_item("observation_low", PyArray1::from_vec(py, low))?;
    d.set_item("observation_high", PyArray1::from_vec(py, high))?;
    let [low, high] = env.action_bounds();
    d.set_item("action_low", PyArray1::from_vec(py, low))?;
    d.set_item("action_high", PyArray1::from_vec(py, high))?;
    d.set_item("observation_names", env.observation_names())?;
    d.set_item("action_names", env.action_names())?;
    d.set_item("episode_steps", env.episode_steps())?;
    d.set_item("control_hz", env.control_hz())?;
    Ok(d)
}

macro_rules! env_classes {
    ($single:ident, $vector:ident, $sim:ty, $name:literal, $vec_name:literal) => {
        #[doc = concat!("One kestrel ", $name, ": reset with a scenario seed, stepped with flat actions.")]
        #[pyclass(frozen, module = "kestrel_rl._native", name = $name)]
        pub struct $single {
            settings: <$sim as Sim>::Settings,
            lengths: Lengths,
            stepper: Mutex<Stepper<$sim>>,
            /// Taken after `stepper`, never before it.
            camera: Mutex<Camera>,
        }

        #[pymethods]
        impl $single {
            /// `config`: a task config whose `[env]` (and `[robot]`) to start from; `env`: a
            /// dict of `[env]` keys written over it; `urdf`: the robot's URDF.
            #[new]
            #[pyo3(signature = (config=None, env=None, urdf=None))]
            fn new(
                config: Option<PathBuf>,
                env: Option<&Bound<'_, PyDict>>,
                urdf: Option<PathBuf>,
            ) -> PyResult<Self> {
                let settings = <$sim>::settings(config, env, urdf)?;
                let env = <$sim>::build(&settings)?;
                let lengths = Lengths::of(&env);
                let stepper = Mutex::new(Stepper::new(env));
                Ok(Self { settings, lengths, stepper, camera: Mutex::default() })
            }

            /// Observation and action bounds, names and the episode length.
            fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                describe(py, &lock(&self.stepper).env)
            }

            /// Starts an episode from scenario `seed`; returns the first observation.
            fn reset<'py>(&self, py: Python<'py>, seed: u64) -> Bound<'py, PyArray1<<$sim as Sim>::Obs>> {
                let observation = py.detach(|| {
                    let observation = lock(&self.stepper).reset(seed);
                    lock(&self.camera).reframe();
                    observation
                });
                PyArray1::from_vec(py, observation)
            }

            /// The robot now, drawn on the CPU: RGB `uint8 [height, width, 3]`.
            fn render<'py>(
                &self,
                py: Python<'py>,
                width: u32,
                height: u32,
            ) -> PyResult<Bound<'py, PyAny>> {
                let rgb = py.detach(|| {
                    let stepper = lock(&self.stepper);
                    lock(&self.camera).frame(&stepper.env, &self.settings, width, height)
                })?;
                image(py, rgb, None, width, height)
            }

            /// One control step: `(observation, reward, terminated, truncated, info)`.
            fn step<'py>(
                &self,
                py: Python<'py>,
                action: PyArrayLike1<'py, <$sim as Sim>::Act, AllowTypeChange>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let action = arrays::vector("action", &action, Some(self.lengths.action))?;
                let stepped = py.detach(|| lock(&self.stepper).step(&action))?;
                stepped.to_python(py)
            }

            /// A whole episode from `seed` on a fresh environment through kestrel's own
            /// episode loop, playing the rows of `actions` in turn: `(observations [T+1, n],
            /// rewards [T], terminated [T], truncated [T])`. What the tests compare with.
            fn _reference_episode<'py>(
                &self,
                py: Python<'py>,
                seed: u64,
                actions: PyArrayLike2<'py, <$sim as Sim>::Act, AllowTypeChange>,
            ) -> PyResult<Bound<'py, PyTuple>> {
                let (actions, rows) = arrays::matrix("actions", &actions, self.lengths.action)?;
                if rows == 0 {
                    return Err(crate::errors::value_error("actions must have at least one row"));
                }
                let mut env = <$sim>::build(&self.settings)?;
                let r = py.detach(|| reference::episode(&mut env, seed, &actions));
                PyTuple::new(
                    py,
                    [
                        matrix(py, r.observations, self.lengths.observation)?,
                        PyArray1::from_vec(py, r.rewards).into_any(),
                        PyArray1::from_vec(py, r.terminated).into_any(),
                        PyArray1::from_vec(py, r.truncated).into_any(),
                    ],
                )
            }

            /// Seconds a fresh environment takes in Rust for `steps` steps of `action`,
            /// reset with seeds 0, 1, 2, ... as episodes end (the benchmark's Rust side).
            fn _rust_seconds(
                &self,
                py: Python<'_>,
                steps: usize,
                action: PyArrayLike1<'_, <$sim as Sim>::Act, AllowTypeChange>,
            ) -> PyResult<f64> {
                let action = arrays::vector("action", &action, Some(self.lengths.action))?;
                let mut env = <$sim>::build(&self.settings)?;
                Ok(py.detach(|| reference::seconds_for(&mut env, steps, &action)))
            }
        }

        #[doc = concat!("Many kestrel ", $name, "s stepped together in Rust, with next-step autoreset.")]
        #[pyclass(frozen, module = "kestrel_rl._native", name = $vec_name)]
        pub struct $vector {
            settings: <$sim as Sim>::Settings,
            lengths: Lengths,
            threads: Option<usize>,
            envs: Mutex<VecStepper<$sim>>,
            /// One per environment; taken after `envs`, never before it.
            cameras: Mutex<Vec<Camera>>,
        }

        #[pymethods]
        impl $vector {
            /// `num_envs` environments of the same settings as the single class; steps run
            /// on `threads` workers (default: one per core).
            #[new]
            #[pyo3(signature = (num_envs, config=None, env=None, urdf=None, threads=None))]
            fn new(
                num_envs: usize,
                config: Option<PathBuf>,
                env: Option<&Bound<'_, PyDict>>,
                urdf: Option<PathBuf>,
                threads: Option<usize>,
            ) -> PyResult<Self> {
                if num_envs == 0 {
                    return Err(crate::errors::value_error("num_envs must be at least 1"));
                }
                pools::pool(threads)?; // a bad thread count fails here, not at the first step
                let settings = <$sim>::settings(config, env, urdf)?;
                let envs: Vec<_> =
                    (0..num_envs).map(|_| <$sim>::build(&settings)).collect::<PyResult<_>>()?;
                let lengths = Lengths::of(&envs[0]);
                let cameras = Mutex::new((0..num_envs).map(|_| Camera::default()).collect());
                let envs = Mutex::new(VecStepper::new(envs));
                Ok(Self { settings, lengths, threads, envs, cameras })
            }

            /// Observation and action bounds of one environment, names and episode length.
            fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                describe(py, lock(&self.envs).first())
            }

            /// Resets environment i from `seeds[i]`: observations `[N, n]`.
            fn reset<'py>(
                &self,
                py: Python<'py>,
                seeds: PyReadonlyArray1<'py, u64>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let n = lock(&self.envs).len();
                let seeds = arrays::vector("seeds", &seeds, Some(n))?;
                let pool = pools::pool(self.threads)?;
                let observations = py.detach(|| {
                    let observations = pool.install(|| lock(&self.envs).reset(&seeds));
                    lock(&self.cameras).iter_mut().for_each(Camera::reframe);
                    observations
                });
                matrix(py, observations, self.lengths.observation)
            }

            /// Every environment's robot now, drawn on the CPU in parallel: RGB `uint8
            /// [N, height, width, 3]`.
            fn render<'py>(
                &self,
                py: Python<'py>,
                width: u32,
                height: u32,
            ) -> PyResult<Bound<'py, PyAny>> {
                let pool = pools::pool(self.threads)?;
                let frames: PyResult<Vec<Vec<u8>>> = py.detach(|| {
                    let envs = lock(&self.envs);
                    let mut cameras = lock(&self.cameras);
                    let (envs, cameras) = (&*envs, &mut *cameras);
                    pool.install(|| {
                        envs.envs()
                            .zip(cameras.par_iter_mut())
                            .map(|(env, camera)| camera.frame(env, &self.settings, width, height))
                            .collect()
                    })
                });
                let frames = frames?;
                let n = frames.len();
                image(py, frames.concat(), Some(n), width, height)
            }

            /// Steps every environment with its row of `actions` (`[N, m]`), or resets it if
            /// its last step ended its episode: `(observations, rewards, terminated,
            /// truncated)`.
            fn step<'py>(
                &self,
                py: Python<'py>,
                actions: PyArrayLike2<'py, <$sim as Sim>::Act, AllowTypeChange>,
            ) -> PyResult<Bound<'py, PyTuple>> {
                let n = lock(&self.envs).len();
                let (actions, rows) = arrays::matrix("actions", &actions, self.lengths.action)?;
                arrays::same_length("actions", rows, "the vector env", n)?;
                let pool = pools::pool(self.threads)?;
                let b = py.detach(|| pool.install(|| lock(&self.envs).step(&actions)));
                PyTuple::new(
                    py,
                    [
                        matrix(py, b.observations, self.lengths.observation)?,
                        PyArray1::from_vec(py, b.rewards).into_any(),
                        PyArray1::from_vec(py, b.terminated).into_any(),
                        PyArray1::from_vec(py, b.truncated).into_any(),
                    ],
                )
            }
        }
    };
}

env_classes!(
    PyHoverEnv,
    PyHoverVecEnv,
    HoverEnv,
    "HoverEnv",
    "HoverVecEnv"
);
env_classes!(
    PyQuadrupedEnv,
    PyQuadrupedVecEnv,
    QuadrupedEnv,
    "QuadrupedEnv",
    "QuadrupedVecEnv"
);
