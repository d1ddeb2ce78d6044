//! The environment protocol every simulated task implements, and the one loop that runs an
//! episode of it.
//!
//! It follows the Gymnasium / Brax convention users already know: `reset` with a scenario
//! seed returns the first observation; `step` applies one control action (which may span
//! several physics substeps) and reports the reward and whether the episode ended by failure
//! (`terminated`) or by its time limit (`truncated`); and what the episode measured along
//! the way (Gymnasium's `info`, Brax's `metrics`) is the env's [`Outcome`](Env::Outcome).
//!
//! [`run_episode`] is the loop: every episode kestrel flies or walks goes through it, so the
//! search, the held-out scores, the plots and the replay all see the same episode.
//!
//! ```
//! use kestrel_sim::{Env, Step, run_episode};
//!
//! /// A point that moves by its action each step and is rewarded for staying near 0.
//! struct Line { x: f64, steps: u32 }
//! impl Env for Line {
//!     type Observation = f64;
//!     type Action = f64;
//!     type Outcome = u32;
//!     fn reset(&mut self, seed: u64) -> f64 {
//!         (self.x, self.steps) = (seed as f64, 0);
//!         self.x
//!     }
//!     fn step(&mut self, action: &f64) -> Step<f64> {
//!         self.x += action;
//!         self.steps += 1;
//!         Step { observation: self.x, reward: -self.x.abs(), terminated: false,
//!                truncated: self.steps == 10 }
//!     }
//!     fn outcome(&self) -> u32 { self.steps }
//! }
//! // A proportional controller as a closure policy; no observer.
//! let episode = run_episode(&mut Line { x: 0.0, steps: 0 }, 4, &mut |x: &f64| -0.5 * x, &mut ());
//! assert_eq!(episode.steps, 10);
//! assert_eq!(episode.outcome, 10);
//! assert!(!episode.terminated && episode.episode_return < 0.0);
//! ```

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
    type Action;
    /// What an episode measured (distance walked, time flown, failures): complete once a
    /// step has returned `terminated` or `truncated`.
    type Outcome;

    /// Start a new episode whose randomness (gusts, wind, terrain) is drawn from `seed`.
    fn reset(&mut self, seed: u64) -> Self::Observation;

    /// Apply `action` for one control period.
    fn step(&mut self, action: &Self::Action) -> Step<Self::Observation>;

    /// What the current episode has measured so far.
    fn outcome(&self) -> Self::Outcome;
}

/// A controller: maps what the environment shows to what it is sent.
///
/// Both of kestrel's controllers implement it, and so does any closure
/// `FnMut(&O) -> A`.
pub trait Policy<O, A> {
    /// Forget everything about the last episode; [`run_episode`] calls it before the reset.
    fn reset(&mut self) {}

    /// The action for `observation`.
    fn act(&mut self, observation: &O) -> A;
}

impl<O, A, F: FnMut(&O) -> A> Policy<O, A> for F {
    fn act(&mut self, observation: &O) -> A {
        self(observation)
    }
}

/// Watches an episode as it runs: records trajectories, frames for a replay, plots.
///
/// `()` watches nothing.
pub trait Observer<E: Env + ?Sized> {
    /// After the reset, with the first observation.
    fn on_reset(&mut self, _env: &E, _observation: &E::Observation) {}

    /// After every step, with the action that led to it.
    fn on_step(&mut self, _env: &E, _action: &E::Action, _step: &Step<E::Observation>) {}
}

impl<E: Env + ?Sized> Observer<E> for () {}

/// How an episode went: [`run_episode`]'s result.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode<T> {
    /// Sum of the steps' rewards, in step order.
    pub episode_return: f64,
    /// Control steps taken.
    pub steps: u64,
    /// The episode ended by failure rather than by its time limit.
    pub terminated: bool,
    /// What the env measured.
    pub outcome: T,
}

/// Runs one episode of `policy` on `env` from scenario `seed`, showing `observer` the
/// reset and every step, until a step terminates or truncates the episode.
pub fn run_episode<E, P, W>(
    env: &mut E,
    seed: u64,
    policy: &mut P,
    observer: &mut W,
) -> Episode<E::Outcome>
where
    E: Env + ?Sized,
    P: Policy<E::Observation, E::Action> + ?Sized,
    W: Observer<E> + ?Sized,
{
    policy.reset();
    let mut observation = env.reset(seed);
    observer.on_reset(env, &observation);
    let mut episode_return = 0.0;
    let mut steps = 0;
    loop {
        let action = policy.act(&observation);
        let step = env.step(&action);
        observer.on_step(env, &action, &step);
        episode_return += step.reward;
        steps += 1;
        if step.terminated || step.truncated {
            return Episode {
                episode_return,
                steps,
                terminated: step.terminated,
                outcome: env.outcome(),
            };
        }
        observation = step.observation;
    }
}
