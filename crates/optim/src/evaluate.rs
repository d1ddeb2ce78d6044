//! Batched parallel rollouts, bit-identical for any thread count.
//!
//! Each rollout is a pure function of its job, rayon computes them in any order, and the
//! results come back in job order; every sum over them is then taken sequentially in that
//! order. Floating-point addition is not associative, so this ordering is what makes a run
//! on 1 thread and on 16 threads agree to the last bit.

use crate::{ExploredRollout, ExploringObjective, Objective, OptimError, Rollout, RolloutStatus};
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// Row of the batch's point matrix.
    pub point: usize,
    /// Scenario seed.
    pub seed: u64,
}

/// One exploring rollout to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExploreJob {
    /// Scenario seed.
    pub scenario_seed: u64,
    /// Exploration-noise seed.
    pub exploration_seed: u64,
}

/// Mean return of one parameter vector over a set of scenarios.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Mean episode return.
    pub mean_return: f64,
    /// Each scenario's return, in seed order.
    pub returns: Vec<f64>,
    /// Tallies.
    pub counts: RolloutCounts,
}

/// Runs batches of rollouts on a rayon thread pool of its own.
///
/// ```
/// use kestrel_optim::{Evaluator, Objective, Rollout};
/// struct Sum;
/// impl Objective for Sum {
///     fn dim(&self) -> usize { 2 }
///     fn rollout(&self, p: &[f64], seed: u64) -> Rollout {
///         Rollout::completed(p[0] + p[1] + seed as f64, 1)
///     }
/// }
/// let eval = Evaluator::new(2).unwrap();
/// let e = eval.evaluate(&Sum, &[1.0, 2.0], &[0, 10]);
/// assert_eq!(e.returns, vec![3.0, 13.0]);
/// assert_eq!(e.mean_return, 8.0);
/// ```
#[derive(Clone, Debug)]
pub struct Evaluator {
    pool: Arc<rayon::ThreadPool>,
}

impl Evaluator {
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

    /// An evaluator on an existing pool.
    pub fn from_pool(pool: Arc<rayon::ThreadPool>) -> Self {
        Self { pool }
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Run `jobs`; `points` is row-major, `objective.dim()` values per point. Results are in
    /// job order.
    pub fn rollouts<O: Objective + ?Sized>(
        &self,
        objective: &O,
        points: &[f64],
        jobs: &[Job],
    ) -> Vec<Rollout> {
        let dim = objective.dim();
        self.pool.install(|| {
            jobs.par_iter()
                .map(|job| {
                    let p = &points[job.point * dim..(job.point + 1) * dim];
                    objective.rollout(p, job.seed)
                })
                .collect()
        })
    }

    /// Mean return of each of `n_points` points over its own scenario seeds
    /// (`seeds_for(point)`), with tallies.
    pub fn point_means<'s, O, F>(
        &self,
        objective: &O,
        points: &[f64],
        n_points: usize,
        seeds_for: F,
    ) -> (Vec<f64>, RolloutCounts)
    where
        O: Objective + ?Sized,
        F: Fn(usize) -> &'s [u64],
    {
        let mut jobs = Vec::new();
        for point in 0..n_points {
            jobs.extend(seeds_for(point).iter().map(|&seed| Job { point, seed }));
        }
        let results = self.rollouts(objective, points, &jobs);
        let mut sums = vec![0.0; n_points];
        let mut counts_per_point = vec![0usize; n_points];
        let mut counts = RolloutCounts::default();
        for (job, r) in jobs.iter().zip(&results) {
            sums[job.point] += r.episode_return;
            counts_per_point[job.point] += 1;
            counts.record(r.status, r.steps);
        }
        let means = sums
            .iter()
            .zip(&counts_per_point)
            .map(|(s, &c)| if c == 0 { 0.0 } else { s / c as f64 })
            .collect();
        (means, counts)
    }

    /// Score `params` on `seeds` (held-out evaluation, or the current iterate).
    pub fn evaluate<O: Objective + ?Sized>(
        &self,
        objective: &O,
        params: &[f64],
        seeds: &[u64],
    ) -> Evaluation {
        let jobs: Vec<Job> = seeds.iter().map(|&seed| Job { point: 0, seed }).collect();
        let results = self.rollouts(objective, params, &jobs);
        let mut counts = RolloutCounts::default();
        let mut sum = 0.0;
        for r in &results {
            sum += r.episode_return;
            counts.record(r.status, r.steps);
        }
        Evaluation {
            mean_return: if results.is_empty() {
                0.0
            } else {
                sum / results.len() as f64
            },
            returns: results.iter().map(|r| r.episode_return).collect(),
            counts,
        }
    }

    /// Run exploring rollouts of `params` into `out` (resized to `jobs.len()`; its buffers
    /// are reused, so keep `out` between calls).
    pub fn explore<E: ExploringObjective + ?Sized>(
        &self,
        objective: &E,
        params: &[f64],
        jobs: &[ExploreJob],
        sigma: f64,
        out: &mut Vec<ExploredRollout>,
    ) -> RolloutCounts {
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
        let mut counts = RolloutCounts::default();
        for o in out.iter() {
            counts.record(o.status, o.steps() as u64);
        }
        counts
    }
}
