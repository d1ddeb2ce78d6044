//! A vector of environments stepped together in Rust, on this process's rayon pool, with
//! Gymnasium's next-step autoreset: the step after an episode ends resets that environment
//! (its action ignored) and reports the first observation with reward 0.

use rayon::prelude::*;

use super::Sim;
use super::stepper::stepped;

/// One environment of the vector and where its episodes stand.
struct Slot<E: Sim> {
    env: E,
    /// The scenario seed of the current episode.
    seed: u64,
    /// The last step ended the episode: the next step resets.
    ended: bool,
}

/// The seed of the episode after one on `seed`: splitmix64, so that every environment's
/// sequence of episodes follows from its first seed alone.
pub fn next_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A whole batch's step: observations `[N, n]` row-major (`n` an environment's
/// [`Sim::observation_len`]), rewards and flags `[N]`.
pub struct Batch<E: Sim> {
    pub observations: Vec<E::Obs>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
}

/// The environments of a vector env.
pub struct VecStepper<E: Sim> {
    slots: Vec<Slot<E>>,
}

impl<E: Sim> VecStepper<E> {
    pub fn new(envs: Vec<E>) -> Self {
        let slots = envs
            .into_iter()
            .map(|env| Slot {
                env,
                seed: 0,
                ended: false,
            })
            .collect();
        Self { slots }
    }

    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn first(&self) -> &E {
        &self.slots[0].env
    }

    /// The environments, in order, for a parallel pass that only reads them.
    pub fn envs(&self) -> impl IndexedParallelIterator<Item = &E>
    where
        E: Sync,
    {
        self.slots.par_iter().map(|slot| &slot.env)
    }

    /// Resets environment i with `seeds[i]`; observations `[N, n]`.
    pub fn reset(&mut self, seeds: &[u64]) -> Vec<E::Obs> {
        let rows: Vec<Vec<E::Obs>> = self
            .slots
            .par_iter_mut()
            .zip(seeds)
            .map(|(slot, &seed)| {
                slot.seed = seed;
                slot.ended = false;
                let observation = slot.env.reset(seed);
                slot.env.observation(&observation)
            })
            .collect();
        rows.concat()
    }

    /// Steps environment i with row i of `actions` (`[N, m]` row-major, `m` an environment's
    /// [`Sim::action_len`], checked by the caller), or resets it if its last step ended its
    /// episode.
    pub fn step(&mut self, actions: &[E::Act]) -> Batch<E> {
        let width = self.first().action_len();
        let rows: Vec<_> = self
            .slots
            .par_iter_mut()
            .zip(actions.par_chunks(width))
            .map(|(slot, action)| {
                if slot.ended {
                    slot.seed = next_seed(slot.seed);
                    slot.ended = false;
                    let observation = slot.env.reset(slot.seed);
                    return (slot.env.observation(&observation), 0.0, false, false);
                }
                let action = slot.env.action(action);
                let step = slot.env.step(&action);
                let s = stepped(&slot.env, &step);
                slot.ended = s.terminated || s.truncated;
                (s.observation, s.reward, s.terminated, s.truncated)
            })
            .collect();
        let mut batch = Batch {
            observations: Vec::with_capacity(rows.len() * self.first().observation_len()),
            rewards: Vec::with_capacity(rows.len()),
            terminated: Vec::with_capacity(rows.len()),
            truncated: Vec::with_capacity(rows.len()),
        };
        for (observation, reward, terminated, truncated) in rows {
            batch.observations.extend(observation);
            batch.rewards.push(reward);
            batch.terminated.push(terminated);
            batch.truncated.push(truncated);
        }
        batch
    }
}
