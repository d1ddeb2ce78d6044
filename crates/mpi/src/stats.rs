//! What the distributed batches cost: the figures `kestrel bench` reports under mpirun and
//! the README's scaling model is built from.

use std::time::Instant;

use serde::Serialize;

/// One batch's measurements, taken by rank 0.
pub(crate) struct BatchTimes {
    /// Rank 0 alone since the previous batch ended (the search's own work; the workers
    /// wait).
    pub root_only_s: f64,
    pub started: Instant,
    /// Each rank's seconds of rollouts on its block, by rank.
    pub block_seconds: Vec<f64>,
    pub bytes_sent: u64,
    pub bytes_received: u64,
    /// Control steps of each rollout, in job order: how long each took, near enough.
    pub steps: Vec<u64>,
}

/// Totals over the batches an [`MpiEvaluator`](crate::MpiEvaluator) ran.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MpiStats {
    /// Batches run.
    pub batches: u64,
    /// Bytes of requests rank 0 sent: each batch's request times the other ranks.
    pub bytes_sent: u64,
    /// Bytes of results rank 0 received from the other ranks.
    pub bytes_received: u64,
    /// Seconds rank 0 worked alone between batches while the other ranks waited.
    pub root_only_s: f64,
    /// Wall seconds of the batches, request to the last result decoded.
    pub batch_s: f64,
    /// Seconds of each batch's slowest block, summed: what the batches would take with
    /// free messages.
    pub slowest_block_s: f64,
    /// Each rank's seconds of rollouts, by rank.
    pub rank_block_s: Vec<f64>,
    /// Each batch's rollouts' control steps, in job order: the distribution of rollout
    /// lengths a scaling model divides into blocks.
    pub batch_steps: Vec<Vec<u64>>,
}

impl MpiStats {
    pub(crate) fn new(ranks: usize) -> Self {
        Self {
            rank_block_s: vec![0.0; ranks],
            ..Self::default()
        }
    }

    pub(crate) fn record(&mut self, batch: &BatchTimes, wall_s: f64) {
        self.batches += 1;
        self.bytes_sent += batch.bytes_sent;
        self.bytes_received += batch.bytes_received;
        self.root_only_s += batch.root_only_s;
        self.batch_s += wall_s;
        self.slowest_block_s += batch.block_seconds.iter().copied().fold(0.0, f64::max);
        for (total, s) in self.rank_block_s.iter_mut().zip(&batch.block_seconds) {
            *total += s;
        }
        self.batch_steps.push(batch.steps.clone());
    }

    /// Seconds of rollouts per control step, over every rank's blocks.
    pub fn seconds_per_step(&self) -> f64 {
        let steps: u64 = self.batch_steps.iter().flatten().sum();
        self.rank_block_s.iter().sum::<f64>() / steps.max(1) as f64
    }

    /// Seconds of the batches not spent on the slowest block's rollouts: broadcasting,
    /// gathering and decoding.
    pub fn mpi_s(&self) -> f64 {
        (self.batch_s - self.slowest_block_s).max(0.0)
    }
}
