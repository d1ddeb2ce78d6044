//! The environment interface every simulated task implements.
//!
//! It follows the Gymnasium / Brax convention users already know: `reset` with a
//! scenario seed returns the first observation, `step` applies one control action
//! (which may span several physics substeps) and reports the reward and whether the
//! episode ended by failure (`terminated`) or by its time limit (`truncated`).

/// What one control step returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Step<O> {
    /// The observation after the step.
    pub observation: O,
    /// Reward collected over the step.
    pub reward: f64,
    /// The episode ended by failure (crash, fall, divergence); further steps are invalid.
    pub terminated: bool,
    /// The episode reached its time limit.
    pub truncated: bool,
}

/// A simulated task that can be reset with a seed and stepped with actions.
pub trait Env {
    /// What the controller sees.
    type Observation;
    /// What the controller sends.
    type Action: ?Sized;

    /// Start a new episode whose randomness (gusts, wind, terrain) is drawn from `seed`.
    fn reset(&mut self, seed: u64) -> Self::Observation;

    /// Apply `action` for one control period.
    fn step(&mut self, action: &Self::Action) -> Step<Self::Observation>;
}
