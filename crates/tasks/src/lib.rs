//! kestrel-tasks: kestrel's tasks as a library.
//!
//! A task is what a policy search is run on: built once from its config (the robot's URDF
//! loaded once), it gives the search its [`Objective`](kestrel_optim::Objective), parameter
//! space, initial point and parameter names; it scores parameters on held-out scenarios; and
//! it records one watched episode (trajectory rows, plot samples, the replay scene). Every
//! batch of rollouts goes through an [`Evaluator`](kestrel_optim::Evaluator), local or
//! distributed, and every episode through [`kestrel_sim::run_episode`].
//!
//! - [`HoverTask`]: the lecture's 12-parameter controller flying the rapier helicopter.
//! - [`GaitTask`]: Kohl & Stone's 12-parameter trot on a URDF quadruped.
//!
//! A task's objective may have capabilities beyond [`Objective`](kestrel_optim::Objective),
//! discovered at run time on the `&dyn Objective` that [`Task::objective`] returns:
//! `as_exploring()` gives an [`ExploringObjective`](kestrel_optim::ExploringObjective)
//! (per-step scores, for `lr-action`; the hover), `as_differentiable()` a
//! [`Differentiable`](kestrel_optim::Differentiable) one (each scenario's exact return
//! gradient, for `analytic` and your own gradient-based optimiser; the hover on the direct
//! integrator, not the gait). See [`HoverTask`] for an example.
//!
//! The command line drives both through the one [`Task`] trait; so can your code:
//!
//! ```
//! use kestrel_config::Validate;
//! use kestrel_optim::{LocalEvaluator, Search};
//! use kestrel_tasks::{HoverConfig, HoverTask, Task};
//!
//! let config: HoverConfig = toml::from_str(r#"
//!     task = "hover"
//!     [env]
//!     episode_steps = 100
//!     [search]
//!     iterations = 2
//!     episodes = 2
//! "#).unwrap();
//! // Checked once, here, with every mistake's key; the task takes only a checked config.
//! let task = HoverTask::new(config.validated().unwrap()).unwrap();
//! let evaluator = LocalEvaluator::new(2).unwrap();
//! let mut search = Search::new(
//!     task.search_config().clone(),
//!     task.space().clone(),
//!     task.initial().to_vec(),
//! ).unwrap();
//! search.run(&evaluator, task.objective(), |_, _| kestrel_optim::Control::Continue).unwrap();
//! let seeds = task.held_out_seeds(4);
//! let score = task.score(&evaluator, &search.state().theta, &seeds).unwrap();
//! assert_eq!(score.crashes, 0);
//! ```

#![warn(missing_docs)]

mod error;
pub mod gait;
pub mod hover;
mod params;
pub mod scene;
mod task;

pub use error::TaskError;
pub use gait::{GaitConfig, GaitTask};
pub use hover::{HoverConfig, HoverTask};
pub use params::{EvalSection, NamedParams, check_initial};
pub use task::{EpisodeLength, Evaluation, ScoreReport, Task, Watched};

// The README's examples run as doctests, so that what crates.io shows compiles.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
