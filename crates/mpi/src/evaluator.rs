//! Rank 0's side of a batch: [`MpiEvaluator`], optim's `Evaluator` over every rank.

use std::ops::Range;
use std::sync::Mutex;
use std::thread::ThreadId;
use std::time::Instant;

use kestrel_optim::{
    Differentiable, Evaluator, EvaluatorError, ExploreJob, ExploredRollout, ExploringObjective,
    Job, LocalEvaluator, Objective, Rollout,
};

use crate::comm;
use crate::stats::{BatchTimes, MpiStats};
use crate::wire::{Reader, Request, block};

/// Runs each batch over every rank: rank 0 broadcasts the points and jobs, every rank runs
/// its contiguous block of jobs on its own rayon pool (rank 0 the first block), and rank 0
/// gathers the blocks and puts them together in job order. The rollouts are those one
/// process would run, in the same order, so every sum over them is bit-identical.
///
/// Made on rank 0 only (see [`crate::Session::evaluator`]); the other ranks run
/// [`crate::serve`] with the same objectives in the same order.
pub struct MpiEvaluator {
    local: LocalEvaluator,
    /// The data addresses of the objectives, in the order every rank agrees on: a batch's
    /// objective is sent as its index here.
    objectives: Vec<usize>,
    ranks: usize,
    /// MPI is initialised funneled: only this thread may call it.
    thread: ThreadId,
    stats: Mutex<MpiStats>,
    last_batch_end: Mutex<Instant>,
}

impl std::fmt::Debug for MpiEvaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "MpiEvaluator {{ ranks: {}, threads: {} }}",
            self.ranks,
            self.local.threads()
        )
    }
}

/// The data address of an objective: what identifies it among a task's objectives.
fn address(objective: &dyn Objective) -> usize {
    (objective as *const dyn Objective).cast::<()>() as usize
}

impl MpiEvaluator {
    pub(crate) fn new(local: LocalEvaluator, objectives: &[&dyn Objective], ranks: usize) -> Self {
        let objectives: Vec<usize> = objectives.iter().map(|o| address(*o)).collect();
        let mut sorted = objectives.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(
            sorted.len(),
            objectives.len(),
            "kestrel-mpi: two objectives share an address, so a batch cannot name its own"
        );
        Self {
            local,
            objectives,
            ranks,
            thread: std::thread::current().id(),
            stats: Mutex::new(MpiStats::new(ranks)),
            last_batch_end: Mutex::new(Instant::now()),
        }
    }

    /// What the batches so far cost, and what they sent.
    pub fn stats(&self) -> MpiStats {
        self.stats.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Forgets the batches so far (a benchmark's warm-up).
    pub fn reset_stats(&self) {
        *self.stats.lock().unwrap_or_else(|e| e.into_inner()) = MpiStats::new(self.ranks);
        *self
            .last_batch_end
            .lock()
            .unwrap_or_else(|e| e.into_inner()) = Instant::now();
    }

    fn index_of(&self, objective: &dyn Objective) -> usize {
        let at = address(objective);
        self.objectives
            .iter()
            .position(|&a| a == at)
            .unwrap_or_else(|| {
                panic!(
                    "kestrel-mpi: a batch of an objective that is not among the {} the ranks \
                     agreed on (pass the task's own objectives, not copies or references \
                     to them)",
                    self.objectives.len()
                )
            })
    }

    /// Sends `request` and runs rank 0's block with `own`; returns the other ranks' replies
    /// (their block's rollout seconds read, the rest left to decode) and the batch's times.
    fn exchange(
        &self,
        request: Request,
        jobs: usize,
        own: impl FnOnce(Range<usize>),
    ) -> (Vec<Vec<u8>>, BatchTimes) {
        assert_eq!(
            std::thread::current().id(),
            self.thread,
            "kestrel-mpi: MPI is initialised funneled; batches must come from the thread that \
             made the evaluator"
        );
        let started = Instant::now();
        let root_only = started.duration_since(*self.last_batch_end.lock().unwrap());
        let mut bytes = request.encode();
        comm::broadcast(&mut bytes);
        let own_started = Instant::now();
        own(block(jobs, 0, self.ranks));
        let mut block_seconds = vec![own_started.elapsed().as_secs_f64()];
        let replies = comm::gather(&[]);
        let mut received = 0;
        let bodies = replies
            .into_iter()
            .skip(1)
            .map(|reply| {
                received += reply.len() as u64;
                let mut r = Reader::new(&reply);
                block_seconds.push(r.f64());
                reply[8..].to_vec()
            })
            .collect();
        let times = BatchTimes {
            root_only_s: root_only.as_secs_f64(),
            started,
            block_seconds,
            bytes_sent: bytes.len() as u64 * (self.ranks as u64 - 1),
            bytes_received: received,
            steps: Vec::new(),
        };
        (bodies, times)
    }

    fn finish(&self, mut times: BatchTimes, steps: Vec<u64>) {
        times.steps = steps;
        let end = Instant::now();
        self.stats
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .record(&times, end.duration_since(times.started).as_secs_f64());
        *self
            .last_batch_end
            .lock()
            .unwrap_or_else(|e| e.into_inner()) = end;
    }
}

impl Evaluator for MpiEvaluator {
    fn threads(&self) -> usize {
        self.local.threads()
    }

    fn ranks(&self) -> usize {
        self.ranks
    }

    fn rollouts(
        &self,
        objective: &dyn Objective,
        points: &[f64],
        jobs: &[Job],
    ) -> Result<Vec<Rollout>, EvaluatorError> {
        let request = Request::Rollouts {
            objective: self.index_of(objective),
            points: points.to_vec(),
            jobs: jobs.to_vec(),
        };
        let mut out = Ok(Vec::with_capacity(jobs.len()));
        let (bodies, times) = self.exchange(request, jobs.len(), |own| {
            out = self.local.rollouts(objective, points, &jobs[own]);
        });
        let mut out = out?;
        for (i, body) in bodies.iter().enumerate() {
            let mut r = Reader::new(body);
            for _ in block(jobs.len(), i + 1, self.ranks) {
                out.push(r.rollout());
            }
            whole_block(&r, i + 1)?;
        }
        self.finish(times, out.iter().map(|r| r.steps).collect());
        Ok(out)
    }

    fn gradients(
        &self,
        objective: &dyn Differentiable,
        params: &[f64],
        seeds: &[u64],
        gradients: &mut Vec<f64>,
    ) -> Result<Vec<Rollout>, EvaluatorError> {
        let request = Request::Gradients {
            objective: self.index_of(objective),
            params: params.to_vec(),
            seeds: seeds.to_vec(),
        };
        // Rank 0's block into the head of `gradients`; the other blocks are appended after
        // it in rank order, which is seed order.
        let mut out = Ok(Vec::with_capacity(seeds.len()));
        let (bodies, times) = self.exchange(request, seeds.len(), |own| {
            out = self
                .local
                .gradients(objective, params, &seeds[own], gradients);
        });
        let mut out = out?;
        for (i, body) in bodies.iter().enumerate() {
            let mut r = Reader::new(body);
            for _ in block(seeds.len(), i + 1, self.ranks) {
                out.push(r.gradient_into(gradients));
            }
            whole_block(&r, i + 1)?;
        }
        if gradients.len() != seeds.len() * objective.dim() {
            return Err(EvaluatorError::new(
                "MPI ranks",
                "sent gradients of another length than the objective's parameters",
            ));
        }
        self.finish(times, out.iter().map(|r| r.steps).collect());
        Ok(out)
    }

    fn explore(
        &self,
        objective: &dyn ExploringObjective,
        params: &[f64],
        jobs: &[ExploreJob],
        sigma: f64,
        out: &mut Vec<ExploredRollout>,
    ) -> Result<(), EvaluatorError> {
        let request = Request::Explore {
            objective: self.index_of(objective),
            params: params.to_vec(),
            jobs: jobs.to_vec(),
            sigma,
        };
        // Rank 0's block into the head of `out`, its buffers reused as one process reuses
        // them; the other blocks are decoded after it.
        let mut own_block = Ok(());
        let (bodies, times) = self.exchange(request, jobs.len(), |own| {
            own_block = self
                .local
                .explore(objective, params, &jobs[own], sigma, out);
        });
        own_block?;
        out.resize_with(jobs.len(), ExploredRollout::default);
        for (i, body) in bodies.iter().enumerate() {
            let mut r = Reader::new(body);
            for j in block(jobs.len(), i + 1, self.ranks) {
                r.explored_into(&mut out[j]);
            }
            whole_block(&r, i + 1)?;
        }
        self.finish(times, out.iter().map(|r| r.steps() as u64).collect());
        Ok(())
    }
}

/// A reply must hold its rank's block and nothing more: anything left over means the ranks
/// disagree about the batch, and its results cannot be trusted.
fn whole_block(reply: &Reader<'_>, rank: usize) -> Result<(), EvaluatorError> {
    if reply.is_empty() {
        Ok(())
    } else {
        Err(EvaluatorError::new(
            format!("MPI rank {rank}"),
            "sent more rollouts than its block of the batch (the ranks disagree about it)",
        ))
    }
}
