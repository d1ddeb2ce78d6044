//! One environment stepped from Python: its episode's state, so that a step after the end
//! is refused instead of reaching a simulator that asserts on it.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use kestrel_sim::Step;

use super::Sim;

/// An environment and whether its episode is running.
pub struct Stepper<E: Sim> {
    pub env: E,
    running: bool,
}

/// One step's results, numpy-ready.
pub struct Stepped<E: Sim> {
    pub observation: Vec<E::Obs>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    /// What the episode measured, once it ended.
    pub outcome: Option<E::Outcome>,
}

impl<E: Sim> Stepped<E> {
    /// `(observation, reward, terminated, truncated, info)`: Gymnasium's step; `info` holds
    /// the episode's outcome once it ended.
    pub fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let info = match &self.outcome {
            Some(outcome) => E::outcome_info(outcome, py)?,
            None => PyDict::new(py),
        };
        let observation = PyArray1::from_slice(py, &self.observation);
        (
            observation,
            self.reward,
            self.terminated,
            self.truncated,
            info,
        )
            .into_pyobject(py)
            .map(Bound::into_any)
    }
}

/// The flat observation of `observation`.
pub fn flat<E: Sim>(observation: &E::Observation) -> Vec<E::Obs> {
    let mut out = vec![E::Obs::default(); E::OBS_LEN];
    E::write_observation(observation, &mut out);
    out
}

impl<E: Sim> Stepper<E> {
    pub fn new(env: E) -> Self {
        Self {
            env,
            running: false,
        }
    }

    /// Starts an episode from scenario `seed`.
    pub fn reset(&mut self, seed: u64) -> Vec<E::Obs> {
        self.running = true;
        flat::<E>(&self.env.reset(seed))
    }

    /// One control step, or an error if no episode is running.
    pub fn step(&mut self, action: &[E::Act]) -> PyResult<Stepped<E>> {
        if !self.running {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "no episode is running (it ended, or never started): call reset() first",
            ));
        }
        let step = self.env.step(&E::action(action));
        self.running = !(step.terminated || step.truncated);
        let mut s = stepped::<E>(&step);
        if !self.running {
            s.outcome = Some(self.env.outcome());
        }
        Ok(s)
    }
}

/// A step's results, flattened.
pub fn stepped<E: Sim>(step: &Step<E::Observation>) -> Stepped<E> {
    Stepped {
        observation: flat::<E>(&step.observation),
        reward: step.reward,
        terminated: step.terminated,
        truncated: step.truncated,
        outcome: None,
    }
}
