//! Batched rollouts, bit-identical for any thread, rank or worker count.
//!
//! Every batch a search, a held-out score or a study runs goes through an [`Evaluator`]: it
//! is given the rollouts to run as (point, scenario) [`Job`]s and returns their results in
//! job order. Each rollout is a pure function of its job, so an evaluator may run them in
//! any order, on any number of threads or machines; every sum over them is then taken
//! sequentially in job order. Floating-point addition is not associative, so this ordering
//! is what makes a run on 1 thread, on 16 threads and on 64 MPI ranks agree to the last bit.
//!
//! [`LocalEvaluator`] runs batches on a rayon pool of its own. A distributed evaluator (MPI,
//! Ray) implements the same trait; it needs the same objectives on every process, which is
//! why objectives are pure functions of a config that every process can build.

use crate::{
    Differentiable, EvaluatorError, ExploredRollout, ExploringObjective, Objective, OptimError,
    Rollout, RolloutStatus,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Rollout tallies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RolloutCounts {
    /// Rollouts run.
    pub rollouts: u64,
    /// Of which ended early by the task ([`RolloutStatus::Terminated`]).
    pub terminated: u64,
    /// Of which diverged ([`RolloutStatus::Diverged`]).
    pub diverged: u64,
    /// Control steps simulated.
    pub steps: u64,
}

impl RolloutCounts {
    /// Count one rollout.
    pub fn record(&mut self, status: RolloutStatus, steps: u64) {
        self.rollouts += 1;
        self.steps += steps;
        match status {
            RolloutStatus::Completed => {}
            RolloutStatus::Terminated => self.terminated += 1,
            RolloutStatus::Diverged => self.diverged += 1,
        }
    }

    /// The tallies of `rollouts`.
    pub fn of(rollouts: &[Rollout]) -> Self {
        let mut counts = Self::default();
        for r in rollouts {
            counts.record(r.status, r.steps);
        }
        counts
    }
}

impl std::ops::AddAssign for RolloutCounts {
    fn add_assign(&mut self, other: Self) {
        self.rollouts += other.rollouts;
        self.terminated += other.terminated;
        self.diverged += other.diverged;
        self.steps += other.steps;
    }
}

/// One rollout to run: which point of a batch, on which scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Job {
    /// Row of the batch's point matrix.
    pub point: usize,
    /// Scenario seed.
    pub seed: u64,
}

/// One exploring rollout to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExploreJob {
    /// Scenario seed.
    pub scenario_seed: u64,
    /// Exploration-noise seed.
    pub exploration_seed: u64,
}

/// One parameter vector scored over a set of scenarios.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Mean episode return.
    pub mean_return: f64,
    /// Each scenario's rollout, in seed order.
    pub rollouts: Vec<Rollout>,
    /// Tallies.
    pub counts: RolloutCounts,
}

impl Evaluation {
    /// Each scenario's return, in seed order.
    pub fn returns(&self) -> Vec<f64> {
        self.rollouts.iter().map(|r| r.episode_return).collect()
    }
}

/// Runs batches of rollouts and returns them in job order.
///
/// Implement [`rollouts`](Self::rollouts) and [`explore`](Self::explore); the reductions
/// ([`evaluate`](Self::evaluate), [`point_means`](Self::point_means)) are provided and sum
/// in job order, whatever the implementation.
///
/// A batch that cannot be run (a worker process died, a cluster went away) is an
/// [`EvaluatorError`], never made-up results: the search returns it, and the run keeps the
/// checkpoint of its last completed iteration.
pub trait Evaluator: Sync {
    /// Worker threads this process runs rollouts on.
    fn threads(&self) -> usize;

    /// Processes the batches are spread over (MPI ranks, Ray workers), each with
    /// [`threads`](Self::threads) threads: 1 for an evaluator of one process.
    fn ranks(&self) -> usize {
        1
    }

    /// Run `jobs` of `objective`; `points` is row-major, `objective.dim()` values per point.
    /// Results are in job order.
    fn rollouts(
        &self,
        objective: &dyn Objective,
        points: &[f64],
        jobs: &[Job],
    ) -> Result<Vec<Rollout>, EvaluatorError>;

    /// Run exploring rollouts of `params` into `out`, one per job in job order (`out` is
    /// resized to `jobs.len()`; its buffers are reused, so keep it between calls).
    fn explore(
        &self,
        objective: &dyn ExploringObjective,
        params: &[f64],
        jobs: &[ExploreJob],
        sigma: f64,
        out: &mut Vec<ExploredRollout>,
    ) -> Result<(), EvaluatorError>;

    /// One exact gradient of `params` per seed, in seed order: each scenario's rollout and
    /// return gradient (`objective.dim()` values per seed, row-major, in `gradients`).
    ///
    /// The default runs them one after another on the calling thread; an evaluator with
    /// workers overrides it.
    fn gradients(
        &self,
        objective: &dyn Differentiable,
        params: &[f64],
        seeds: &[u64],
        gradients: &mut Vec<f64>,
    ) -> Result<Vec<Rollout>, EvaluatorError> {
        let dim = objective.dim();
        gradients.clear();
        gradients.resize(seeds.len() * dim, 0.0);
        Ok(seeds
            .iter()
            .zip(gradients.chunks_mut(dim))
            .map(|(&seed, out)| objective.gradient(params, seed, out))
            .collect())
    }

    /// Score `params` on `seeds` (held-out evaluation, or the current iterate).
    fn evaluate(
        &self,
        objective: &dyn Objective,
        params: &[f64],
        seeds: &[u64],
    ) -> Result<Evaluation, EvaluatorError> {
        let jobs: Vec<Job> = seeds.iter().map(|&seed| Job { point: 0, seed }).collect();
        let rollouts = self.rollouts(objective, params, &jobs)?;
        let mut sum = 0.0;
        for r in &rollouts {
            sum += r.episode_return;
        }
        Ok(Evaluation {
            mean_return: if rollouts.is_empty() {
                0.0
            } else {
                sum / rollouts.len() as f64
            },
            counts: RolloutCounts::of(&rollouts),
            rollouts,
        })
    }

    /// Mean return of each of `n_points` points over its own scenario seeds
    /// (`seeds_for(point)`), with tallies.
    fn point_means<'s>(
        &self,
        objective: &dyn Objective,
        points: &[f64],
        n_points: usize,
        seeds_for: &dyn Fn(usize) -> &'s [u64],
    ) -> Result<(Vec<f64>, RolloutCounts), EvaluatorError> {
        let mut jobs = Vec::new();
        for point in 0..n_points {
            jobs.extend(seeds_for(point).iter().map(|&seed| Job { point, seed }));
        }
        let results = self.rollouts(objective, points, &jobs)?;
        let mut sums = vec![0.0; n_points];
        let mut per_point = vec![0usize; n_points];
        for (job, r) in jobs.iter().zip(&results) {
            sums[job.point] += r.episode_return;
            per_point[job.point] += 1;
        }
        let means = sums
            .iter()
            .zip(&per_point)
            .map(|(s, &c)| if c == 0 { 0.0 } else { s / c as f64 })
            .collect();
        Ok((means, RolloutCounts::of(&results)))
    }
}

/// Runs batches of rollouts on a rayon thread pool of its own: the evaluator of one process.
///
/// ```
/// use kestrel_optim::{Evaluator, LocalEvaluator, Objective, Rollout};
/// struct Sum;
/// impl Objective for Sum {
///     fn dim(&self) -> usize { 2 }
///     fn rollout(&self, p: &[f64], seed: u64) -> Rollout {
///         Rollout::completed(p[0] + p[1] + seed as f64, 1)
///     }
/// }
/// let eval = LocalEvaluator::new(2).unwrap();
/// let e = eval.evaluate(&Sum, &[1.0, 2.0], &[0, 10]).unwrap();
/// assert_eq!(e.returns(), vec![3.0, 13.0]);
/// assert_eq!(e.mean_return, 8.0);
/// ```
#[derive(Clone, Debug)]
pub struct LocalEvaluator {
    pool: Arc<rayon::ThreadPool>,
}

impl LocalEvaluator {
    /// An evaluator with `threads` worker threads (the CLI's `--threads`; at least 1).
    pub fn new(threads: usize) -> Result<Self, OptimError> {
        if threads == 0 {
            return Err(OptimError::invalid("threads", "must be at least 1"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("kestrel-rollout-{i}"))
            .build()
            .map_err(|e| OptimError::ThreadPool {
                threads,
                message: e.to_string(),
            })?;
        Ok(Self {
            pool: Arc::new(pool),
        })
    }

    /// An evaluator with one worker thread per core.
    pub fn all_cores() -> Result<Self, OptimError> {
        Self::new(std::thread::available_parallelism().map_or(1, |n| n.get()))
    }

    /// An evaluator on an existing pool.
    pub fn from_pool(pool: Arc<rayon::ThreadPool>) -> Self {
        Self { pool }
    }

    /// The pool, for work of the caller's own that should share its threads.
    pub fn pool(&self) -> &rayon::ThreadPool {
        &self.pool
    }
}

impl Evaluator for LocalEvaluator {
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    fn rollouts(
        &self,
        objective: &dyn Objective,
        points: &[f64],
        jobs: &[Job],
    ) -> Result<Vec<Rollout>, EvaluatorError> {
        let dim = objective.dim();
        Ok(self.pool.install(|| {
            jobs.par_iter()
                .map(|job| {
                    let p = &points[job.point * dim..(job.point + 1) * dim];
                    objective.rollout(p, job.seed)
                })
                .collect()
        }))
    }

    fn gradients(
        &self,
        objective: &dyn Differentiable,
        params: &[f64],
        seeds: &[u64],
        gradients: &mut Vec<f64>,
    ) -> Result<Vec<Rollout>, EvaluatorError> {
        let dim = objective.dim();
        gradients.clear();
        gradients.resize(seeds.len() * dim, 0.0);
        Ok(self.pool.install(|| {
            gradients
                .par_chunks_mut(dim)
                .zip(seeds.par_iter())
                .map(|(out, &seed)| objective.gradient(params, seed, out))
                .collect()
        }))
    }

    fn explore(
        &self,
        objective: &dyn ExploringObjective,
        params: &[f64],
        jobs: &[ExploreJob],
        sigma: f64,
        out: &mut Vec<ExploredRollout>,
    ) -> Result<(), EvaluatorError> {
        out.resize_with(jobs.len(), ExploredRollout::default);
        let dim = objective.dim();
        self.pool.install(|| {
            out.par_iter_mut()
                .zip(jobs.par_iter())
                .for_each(|(o, job)| {
                    o.clear(dim);
                    objective.explore(params, job.scenario_seed, job.exploration_seed, sigma, o);
                })
        });
        Ok(())
    }
}
