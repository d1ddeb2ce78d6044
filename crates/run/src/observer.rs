//! What a caller sees of a run while it runs, and how it asks the run to stop.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use kestrel_optim::{Evaluator, IterationRecord, RolloutCounts, SearchConfig, SearchState};
use kestrel_tasks::Task;

use crate::RunError;

/// A request to stop, raised by the caller (a signal handler, a GUI button, Python's
/// Ctrl-C check) and honoured by the run between iterations: it finishes the iteration in
/// flight, writes its checkpoint and returns [`Outcome::Stopped`](crate::Outcome::Stopped).
/// Clones share one flag.
#[derive(Clone, Debug, Default)]
pub struct StopToken(Arc<AtomicBool>);

impl StopToken {
    /// A token not raised.
    pub fn new() -> Self {
        Self::default()
    }

    /// A token over `flag`: raised whenever `flag` is set (a flag a signal handler sets).
    pub fn from_flag(flag: Arc<AtomicBool>) -> Self {
        Self(flag)
    }

    /// Asks the run to stop.
    pub fn raise(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether a stop was asked for.
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// A run about to search: its directory, its search settings and where it resumes.
pub struct Started<'a> {
    /// The run directory.
    pub dir: &'a Path,
    /// The search's settings.
    pub search: &'a SearchConfig,
    /// The iteration the run resumes at (none for a new run).
    pub resumed_at: Option<u64>,
    /// The iteration the search starts at (0 for a new run).
    pub first_iteration: u64,
    /// What the batches run on.
    pub evaluator: &'a dyn Evaluator,
}

impl Started<'_> {
    /// The line announcing a run of task `name`.
    pub fn banner(&self, name: &str) -> String {
        let workers = workers(self.evaluator);
        let config = self.search;
        let resumed = match self.resumed_at {
            Some(i) => format!(", resumed at iteration {i}"),
            None => String::new(),
        };
        format!(
            "kestrel {name}: {} search, {} seeding, {} iterations{resumed}, {workers} -> {}",
            config.method.name(),
            config.seeding.name(),
            config.iterations,
            self.dir.display()
        )
    }
}

/// A run whose results are evaluated.
pub struct Finished<'a, T: Task> {
    /// The run directory.
    pub dir: &'a Path,
    /// One record per iteration of the whole run (resumed sessions included).
    pub history: &'a [IterationRecord],
    /// The held-out evaluation of the initial and the final parameters.
    pub evaluation: &'a T::Evaluation,
    /// The first held-out episode of the final parameters (none if it could not be run).
    pub watched: Option<&'a T::Watched>,
    /// The search's rollout tallies.
    pub counts: RolloutCounts,
}

/// Told what a run does, as it does it. Every method has a default that does nothing.
pub trait Observer<T: Task> {
    /// The run is ready to search: the task is built and the directory holds its config
    /// and first checkpoint.
    fn started(&mut self, _run: &Started<'_>) {}

    /// An iteration finished and its checkpoint is written.
    fn iteration(&mut self, _record: &IterationRecord, _state: &SearchState) {}

    /// The search is over (done, stopped or failed); the evaluation comes next.
    fn search_ended(&mut self) {}

    /// Something the run skipped without failing (the watched episode could not be run).
    fn warning(&mut self, _message: &str) {}

    /// Files of the caller's own to add to the run directory, written before summary.json
    /// (the CLI's plots): `(name, content)` pairs.
    fn files(&mut self, _run: &Finished<'_, T>) -> Result<Vec<(String, Vec<u8>)>, RunError> {
        Ok(Vec::new())
    }

    /// The run directory is complete (summary.json written).
    fn finished(&mut self, _run: &Finished<'_, T>) {}
}

/// An observer that sees nothing.
impl<T: Task> Observer<T> for () {}

/// What `evaluator`'s batches run on, for a banner: `2 threads`, `3 ranks x 2 threads`.
pub fn workers(evaluator: &dyn Evaluator) -> String {
    match evaluator.ranks() {
        1 => format!("{} threads", evaluator.threads()),
        ranks => format!("{ranks} ranks x {} threads", evaluator.threads()),
    }
}

/// Rollouts scored with the failure penalty: ended early by the task or diverged.
pub fn failed(counts: &RolloutCounts) -> u64 {
    counts.terminated + counts.diverged
}

/// The plain log line of a finished iteration: iteration, objective and the best so far,
/// the gradient's norm, rollouts and their rate, time and time left (`elapsed` seconds
/// into this session, which started at iteration `first` of `total`).
pub fn progress_line(
    record: &IterationRecord,
    best: f64,
    total: u64,
    first: u64,
    elapsed: f64,
) -> String {
    let failed = record.terminated + record.diverged;
    let failed = if failed > 0 {
        format!("  failed {failed}")
    } else {
        String::new()
    };
    let done = record.iteration + 1;
    let this_session = (done - first).max(1) as f64;
    let rate = record.rollouts as f64 / record.seconds.max(1e-9);
    let left = elapsed / this_session * (total - done) as f64;
    format!(
        "iteration {done:>4}/{total}  objective {:>12.4}  best {:>12.4}  |grad| {:>9.3e}  \
         rollouts {:>7} ({rate:.0}/s)  {:>6.1} s  ~{left:.0} s left{failed}",
        record.objective, best, record.gradient_norm, record.rollouts, record.seconds
    )
}
