//! kestrel-optim: policy search over any objective.
//!
//! A task implements [`Objective`] (parameters and a scenario seed in, an episode return
//! out); this crate searches it. It depends on no simulator: kestrel's hover and gait tasks
//! are two users, a user's own crate can be another.
//!
//! - [`Evaluator`] runs batches of rollouts and returns them in job order, so results are
//!   bit-identical for any thread count; [`LocalEvaluator`] runs them on a rayon pool, and a
//!   distributed evaluator (MPI, Ray) implements the same trait.
//! - [`Seeding`] and [`SeedStreams`] decide which scenarios each rollout sees; held-out
//!   evaluation seeds are guaranteed disjoint from search seeds.
//! - [`Estimator`] implements the lecture's gradient estimators ([`Method`]): forward,
//!   central and least-squares finite differences, action- and parameter-space likelihood
//!   ratio, Kohl & Stone's search, and the exact gradient of a [`Differentiable`] objective.
//! - [`Search`] runs the loop from a [`SearchConfig`], with a serialisable [`SearchState`]
//!   for checkpoints, and [`step::StepRule`]s: fixed, normalised, Adam; [`backtrack`]
//!   scales the first step to the objective and undoes steps that make it worse, and a run
//!   ends with the best iterate it evaluated ([`Keep`], [`Search::chosen`]).
//! - [`study`] measures each estimator's error against the number of rollouts.
//! - [`testing`] has objectives with gradients known in closed form.
//!
//! # Writing an objective
//! - Make `rollout` a pure function of `(params, scenario_seed)`: draw every random number
//!   from a generator seeded by the scenario seed (for example [`ScenarioRng`]), keep no
//!   state between calls, and do not read the clock. Determinism across thread counts and
//!   exact checkpoint/resume both rest on this.
//! - Score every rollout, failures included: a crash or fall ends the episode with the
//!   task's penalty ([`RolloutStatus::Terminated`]); a simulation that produced NaN returns
//!   the failure penalty, finite, with [`RolloutStatus::Diverged`]. The search counts both.
//! - Supply a [`ParamSpace`] whose scales are the parameters' natural sizes: `eps`,
//!   `sigma` (of `lr-parameter`) and step sizes are in those units.
//! - For `lr-action`, implement [`ExploringObjective`] and return `Some(self)` from
//!   [`Objective::as_exploring`]; for `analytic`, implement [`Differentiable`] and return
//!   `Some(self)` from [`Objective::as_differentiable`].
//!
//! ```
//! use kestrel_optim::prelude::*;
//!
//! /// Find the x maximising -(x - 3)^2 + noise.
//! struct Noisy;
//! impl Objective for Noisy {
//!     fn dim(&self) -> usize { 1 }
//!     fn rollout(&self, p: &[f64], seed: u64) -> Rollout {
//!         let noise = ScenarioRng::new(seed).normal();
//!         Rollout::completed(-(p[0] - 3.0).powi(2) + 0.1 * noise, 1)
//!     }
//! }
//! let config: SearchConfig = toml::from_str(r#"
//!     method = "central"
//!     seeding = "common"
//!     iterations = 60
//!     step_size = 0.1
//! "#).unwrap();
//! let mut search = Search::new(config, ParamSpace::unit(1), vec![0.0]).unwrap();
//! let eval = LocalEvaluator::new(2).unwrap();
//! search.run(&eval, &Noisy, |_, _| Control::Continue).unwrap();
//! assert!((search.state().theta[0] - 3.0).abs() < 0.2);
//!
//! // Score the result on scenarios the search never saw.
//! let held_out = search.seeds().held_out_seeds(20);
//! let score = eval.evaluate(&Noisy, &search.state().theta, &held_out).unwrap();
//! assert!(score.mean_return > -0.1);
//! ```

#![warn(missing_docs)]

pub mod backtrack;
mod best;
mod config;
mod error;
mod estimators;
mod evaluate;
pub mod linalg;
mod objective;
mod search;
pub mod seeding;
mod space;
pub mod step;
pub mod study;
pub mod testing;

pub use best::{Basis, BestIterate, Chosen, Keep};
pub use config::SearchConfig;
pub use error::{EvaluatorError, OptimError};
pub use estimators::{Estimate, Estimator, EstimatorSettings, Method};
pub use evaluate::{Evaluation, Evaluator, ExploreJob, Job, LocalEvaluator, RolloutCounts};
pub use objective::{
    Differentiable, ExploredRollout, ExploringObjective, Metrics, Objective, Rollout, RolloutStatus,
};
pub use search::{Control, Finish, IterationRecord, Search, SearchState};
pub use seeding::{ScenarioPlan, ScenarioRng, SeedStreams, Seeding, is_held_out_seed};
pub use space::ParamSpace;
pub use step::{AdamParams, AdamState, StepRule};

/// The names a task or CLI needs: `use kestrel_optim::prelude::*;`.
pub mod prelude {
    pub use crate::{
        Control, Differentiable, Estimator, EstimatorSettings, Evaluator, ExploredRollout,
        ExploringObjective, IterationRecord, LocalEvaluator, Method, Objective, OptimError,
        ParamSpace, Rollout, RolloutStatus, ScenarioRng, Search, SearchConfig, SearchState,
        SeedStreams, Seeding, StepRule,
    };
}

// The README's examples run as doctests, so that what crates.io shows compiles.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
