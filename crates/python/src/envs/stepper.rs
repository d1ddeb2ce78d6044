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
        let observation = self.env.reset(seed);
        self.env.observation(&observation)
    }

    /// One control step, or an error if no episode is running. `action` is
    /// [`Sim::action_len`] long (checked by the caller).
    pub fn step(&mut self, action: &[E::Act]) -> PyResult<Stepped<E>> {
        if !self.running {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "no episode is running (it ended, or never started): call reset() first",
            ));
        }
        let action = self.env.action(action);
        let step = self.env.step(&action);
        self.running = !(step.terminated || step.truncated);
        let mut s = stepped(&self.env, &step);
        if !self.running {
            s.outcome = Some(self.env.outcome());
        }
        Ok(s)
    }
}

/// `env`'s step's results, flattened.
pub fn stepped<E: Sim>(env: &E, step: &Step<E::Observation>) -> Stepped<E> {
    Stepped {
        observation: env.observation(&step.observation),
        reward: step.reward,
        terminated: step.terminated,
        truncated: step.truncated,
        outcome: None,
    }
}
