//! The Rust side of the equality tests and the benchmark: an episode run by kestrel's own
//! episode loop on a fresh environment, and the Rust stepping rate.

use std::time::Instant;

use kestrel_sim::{Observer, Policy, Step, run_episode};

use super::Sim;

/// Plays given actions, in turn, cycling.
struct Replay<E: Sim> {
    actions: Vec<E::Action>,
    t: usize,
}

impl<E: Sim> Policy<E::Observation, E::Action> for Replay<E> {
    fn act(&mut self, _: &E::Observation) -> E::Action {
        let row = self.t % self.actions.len();
        self.t += 1;
        self.actions[row].clone()
    }
}

/// An episode as recorded: the observation after the reset and after every step, each
/// step's reward and flags.
pub struct Recorded<E: Sim> {
    pub observations: Vec<E::Obs>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
}

impl<E: Sim> Observer<E> for Recorded<E> {
    fn on_reset(&mut self, env: &E, observation: &E::Observation) {
        self.observations.extend(env.observation(observation));
    }

    fn on_step(&mut self, env: &E, _: &E::Action, step: &Step<E::Observation>) {
        self.observations.extend(env.observation(&step.observation));
        self.rewards.push(step.reward);
        self.terminated.push(step.terminated);
        self.truncated.push(step.truncated);
    }
}

/// A whole episode of `env` from `seed` through `kestrel_sim::run_episode`, playing
/// `actions` (row-major, [`Sim::action_len`] per row, checked by the caller, at least one
/// row) in turn.
pub fn episode<E: Sim>(env: &mut E, seed: u64, actions: &[E::Act]) -> Recorded<E> {
    let mut recorded = Recorded {
        observations: Vec::new(),
        rewards: Vec::new(),
        terminated: Vec::new(),
        truncated: Vec::new(),
    };
    let actions = actions
        .chunks_exact(env.action_len())
        .map(|row| env.action(row))
        .collect();
    let mut policy = Replay::<E> { actions, t: 0 };
    run_episode(env, seed, &mut policy, &mut recorded);
    recorded
}

/// Seconds `env` takes for `steps` control steps of `action`, reset with seeds 0, 1, 2, ...
/// whenever an episode ends: what the Python benchmark times through Gymnasium.
pub fn seconds_for<E: Sim>(env: &mut E, steps: usize, action: &[E::Act]) -> f64 {
    let action = env.action(action);
    let mut seed = 0;
    env.reset(seed);
    let start = Instant::now();
    for _ in 0..steps {
        let step = env.step(&action);
        if step.terminated || step.truncated {
            seed += 1;
            env.reset(seed);
        }
    }
    start.elapsed().as_secs_f64()
}
