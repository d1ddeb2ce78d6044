//! Where every random number comes from: scenario seeding policies, seed streams derived from
//! a master seed, and a small generator for objectives.
//!
//! Every seed is a pure function of `(master seed, purpose, iteration, index)`. Nothing is
//! drawn from a running generator carried between iterations, so a search resumed from a
//! checkpoint draws exactly the seeds an uninterrupted run would have drawn.

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// How scenarios (the task's randomness: wind, gusts, terrain) are chosen for rollouts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Seeding {
    /// Every rollout gets a fresh scenario.
    Independent,
    /// One set of `episodes` scenarios per iteration, shared by every perturbation of that
    /// iteration: differences between perturbations are not drowned by scenario noise.
    #[default]
    Common,
    /// One set of `episodes` scenarios for the whole run (PEGASUS, Ng & Jordan 2000): the
    /// search optimises a deterministic sample-average objective.
    Fixed,
}

impl Seeding {
    /// All seedings, in the order of their documentation.
    pub const ALL: [Seeding; 3] = [Seeding::Independent, Seeding::Common, Seeding::Fixed];

    /// The config name (`independent`, `common`, `fixed`).
    pub fn name(self) -> &'static str {
        match self {
            Seeding::Independent => "independent",
            Seeding::Common => "common",
            Seeding::Fixed => "fixed",
        }
    }
}

impl std::fmt::Display for Seeding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A purpose random numbers are drawn for; each has its own ChaCha stream, so that drawing
/// more of one (say, more perturbations) never shifts another (the scenarios).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stream {
    /// Scenario seeds for `independent` and `common` seeding, one block per iteration.
    Scenario,
    /// The run's single scenario set for `fixed` seeding.
    FixedScenario,
    /// Held-out evaluation scenarios: never used by a search.
    HeldOut,
    /// Exploration noise seeds for `lr-action`, one block per iteration.
    Exploration,
    /// Perturbation directions (regression, lr-parameter, kohl-stone), one block per iteration.
    Perturbation,
    /// Master seeds of independent repetitions (the gradient study).
    Repetition,
    /// The selection set on which a search under `common` or `independent` seeding compares
    /// its iterates: never used by the search's estimates.
    Selection,
}

impl Stream {
    fn id(self) -> u64 {
        match self {
            Stream::Scenario => 1,
            Stream::FixedScenario => 2,
            Stream::HeldOut => 3,
            Stream::Exploration => 4,
            Stream::Perturbation => 5,
            Stream::Repetition => 6,
            Stream::Selection => 7,
        }
    }
}

/// The top bit of a scenario seed says who may use it: clear for search scenarios, set for
/// held-out evaluation. This makes disjointness a guarantee rather than a probability.
const HELD_OUT_BIT: u64 = 1 << 63;

/// Seed streams derived from one master seed.
///
/// ```
/// use kestrel_optim::{SeedStreams, Seeding};
/// let seeds = SeedStreams::new(42);
/// let plan = seeds.scenario_plan(Seeding::Common, 3, 5, 4);
/// assert_eq!(plan.seeds_for(0), plan.seeds_for(4)); // shared by all points
/// let held_out = seeds.held_out_seeds(20);
/// assert!(held_out.iter().all(|s| !plan.seeds_for(0).contains(s)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct SeedStreams {
    master: u64,
}

impl SeedStreams {
    /// Streams of master seed `master`.
    pub fn new(master: u64) -> Self {
        Self { master }
    }

    /// The master seed.
    pub fn master(&self) -> u64 {
        self.master
    }

    /// A generator for `stream`, positioned at the start of `block` (usually the iteration).
    ///
    /// Blocks are 2^31 draws of u64 apart, far more than any iteration needs.
    pub fn rng(&self, stream: Stream, block: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.master);
        rng.set_stream(stream.id());
        rng.set_word_pos(u128::from(block) << 32);
        rng
    }

    /// `n` u64 values from the start of `block` of `stream`.
    pub fn draw(&self, stream: Stream, block: u64, n: usize) -> Vec<u64> {
        let mut rng = self.rng(stream, block);
        (0..n).map(|_| rng.next_u64()).collect()
    }

    /// The scenarios of iteration `iteration` for `points` evaluated points with `episodes`
    /// scenarios each.
    pub fn scenario_plan(
        &self,
        seeding: Seeding,
        iteration: u64,
        points: usize,
        episodes: usize,
    ) -> ScenarioPlan {
        let seeds = match seeding {
            Seeding::Independent => self.draw(Stream::Scenario, iteration, points * episodes),
            Seeding::Common => self.draw(Stream::Scenario, iteration, episodes),
            Seeding::Fixed => self.draw(Stream::FixedScenario, 0, episodes),
        };
        ScenarioPlan {
            seeding,
            episodes,
            seeds: seeds.into_iter().map(|s| s & !HELD_OUT_BIT).collect(),
        }
    }

    /// `n` held-out evaluation scenario seeds: guaranteed disjoint from every scenario seed a
    /// search with this (or any) master seed uses, because search seeds have the top bit
    /// clear and these have it set.
    pub fn held_out_seeds(&self, n: usize) -> Vec<u64> {
        self.draw(Stream::HeldOut, 0, n)
            .into_iter()
            .map(|s| s | HELD_OUT_BIT)
            .collect()
    }

    /// `n` selection scenario seeds: the set on which a search that keeps its best iterate
    /// compares iterates under `common` and `independent` seeding. They have the top bit set,
    /// so they are never seeds the search estimated on (a guarantee); they come from a
    /// stream of their own, so they differ from [`held_out_seeds`](Self::held_out_seeds)
    /// except by a chance of about `n * m / 2^63` for `m` held-out seeds.
    pub fn selection_seeds(&self, n: usize) -> Vec<u64> {
        self.draw(Stream::Selection, 0, n)
            .into_iter()
            .map(|s| s | HELD_OUT_BIT)
            .collect()
    }

    /// `n` exploration-noise seeds for iteration `iteration`.
    ///
    /// Exploration noise is fresh every iteration whatever the scenario seeding: the seeding
    /// governs the task's randomness, the exploration is the estimator's.
    pub fn exploration_seeds(&self, iteration: u64, n: usize) -> Vec<u64> {
        self.draw(Stream::Exploration, iteration, n)
    }

    /// Streams for independent repetition `index` (fresh seeds for everything).
    pub fn repetition(&self, index: u64) -> SeedStreams {
        SeedStreams::new(self.draw(Stream::Repetition, index, 1)[0])
    }
}

/// Whether `seed` is a held-out evaluation seed (see [`SeedStreams::held_out_seeds`]).
pub fn is_held_out_seed(seed: u64) -> bool {
    seed & HELD_OUT_BIT != 0
}

/// The scenario seeds of one iteration: `episodes` seeds for each evaluated point.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioPlan {
    seeding: Seeding,
    episodes: usize,
    seeds: Vec<u64>,
}

impl ScenarioPlan {
    /// The seeding this plan follows.
    pub fn seeding(&self) -> Seeding {
        self.seeding
    }

    /// Scenarios per point.
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// The scenario seeds of point `point`: its own under `independent`, the shared set
    /// otherwise.
    ///
    /// # Panics
    /// Under `independent`, if `point` is not below the plan's point count.
    pub fn seeds_for(&self, point: usize) -> &[u64] {
        match self.seeding {
            Seeding::Independent => &self.seeds[point * self.episodes..(point + 1) * self.episodes],
            Seeding::Common | Seeding::Fixed => &self.seeds,
        }
    }
}

/// A small deterministic generator for writing objectives (scenario noise, exploration
/// noise) without depending on a particular `rand` version.
///
/// ```
/// use kestrel_optim::ScenarioRng;
/// let mut a = ScenarioRng::new(3);
/// let mut b = ScenarioRng::new(3);
/// assert_eq!(a.normal(), b.normal());
/// let u = a.uniform();
/// assert!((0.0..1.0).contains(&u));
/// ```
#[derive(Clone, Debug)]
pub struct ScenarioRng(ChaCha8Rng);

impl ScenarioRng {
    /// A generator seeded by `seed`.
    pub fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform on `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.0.random::<f64>()
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        self.0.sample(StandardNormal)
    }

    /// Uniform on `0..n`.
    ///
    /// # Panics
    /// If `n == 0`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.0.random_range(0..n)
    }

    /// A raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
}
