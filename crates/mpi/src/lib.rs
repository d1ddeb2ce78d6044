//! kestrel-mpi: kestrel-optim's [`Evaluator`](kestrel_optim::Evaluator) over MPI (rsmpi),
//! so that one search runs over many processes and nodes, started by `mpirun` or `srun`.
//!
//! Rank 0 owns the command: it runs the search and is the only rank that touches the run
//! directory. The other ranks run [`serve`]: for every batch, rank 0 broadcasts the points
//! and jobs ([`wire::Request`]), each rank runs its contiguous block of jobs
//! ([`wire::block`]) on its own rayon pool, and rank 0 gathers the blocks back in job
//! order. Every sum over a batch is then taken on rank 0 in job order, by optim's provided
//! reductions, never by an MPI reduction (whose summation order is the library's), so a
//! run is bit-identical to one process for any ranks x threads.
//!
//! Objectives are not sent: every rank builds the same ones from the same config (the
//! [`Session::setup`] that rank 0 broadcasts) and a batch names its objective by its index
//! in the list both sides agree on (a task's `objectives()`).
//!
//! ```text
//! rank 0                                  ranks 1..P
//! Session::root  -- setup (config) -->    receive_setup, build the task
//!                <-- ok / error ------    report_setup
//! MpiEvaluator   -- request ---------->   serve: run own block
//!   own block    <-- block results ----
//! Session::stop  -- stop ------------->   serve returns
//! ```
//!
//! MPI is initialised funneled ([`Mpi::init`]): rollouts run on rayon threads, only the
//! main thread calls MPI. A panic on any rank aborts the whole job rather than leaving the
//! other ranks waiting.

#![warn(missing_docs)]

mod comm;
mod evaluator;
mod session;
mod stats;
pub mod wire;
mod worker;
mod world;

pub use evaluator::MpiEvaluator;
pub use session::{RankFailure, Session, receive_setup, report_setup, wait_for_stop};
pub use stats::MpiStats;
pub use worker::{Served, serve};
pub use world::{Mpi, MpiError, launched};
