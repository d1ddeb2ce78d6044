//! The scaling model of the book's "On a cluster" (docs/src/cluster.md): one search iteration's predicted time
//! on P single-threaded ranks, from what a distributed benchmark iteration measured.
//!
//! An iteration is rank 0's own work (root-only, while the other ranks wait) plus its
//! batches. A batch is split into P contiguous blocks, as `kestrel-mpi` splits it, and
//! takes as long as its slowest block (each rollout costing its measured control steps
//! times the measured seconds per step: a fallen gait rollout is short, so blocks are
//! uneven) plus the batch's message cost. The message cost is the one measured on this
//! machine's ranks, grown with log2 P, as a broadcast and gather tree grows: a network's
//! latency instead of shared memory would raise it, which the book's cluster chapter discusses.

use kestrel_mpi::wire::block;
use serde_json::{Value, json};

/// What one distributed iteration measured.
pub struct Measured<'a> {
    /// Rank 0 alone per iteration, s.
    pub root_only_s: f64,
    /// Message cost per batch at `ranks` ranks, s.
    pub mpi_s_per_batch: f64,
    /// The ranks that measured it.
    pub ranks: usize,
    /// Seconds of rollouts per control step.
    pub seconds_per_step: f64,
    /// Each batch's rollouts' control steps, in job order.
    pub batches: &'a [Vec<u64>],
}

/// The core counts the book's cluster chapter predicts for.
pub const CORES: [usize; 3] = [16, 64, 512];

impl Measured<'_> {
    /// Predicted seconds of one iteration on `p` ranks.
    pub fn iteration_s(&self, p: usize) -> f64 {
        let messages = if p == 1 {
            0.0
        } else {
            self.mpi_s_per_batch * (p as f64).log2() / (self.ranks.max(2) as f64).log2()
        };
        let batches: f64 = self
            .batches
            .iter()
            .map(|steps| slowest_block(steps, p) as f64 * self.seconds_per_step + messages)
            .sum();
        self.root_only_s + batches
    }

    /// Predicted parallel efficiency on `p` ranks: one rank's time over p times p's.
    pub fn efficiency(&self, p: usize) -> f64 {
        self.iteration_s(1) / (p as f64 * self.iteration_s(p))
    }

    /// `{"16": e, "64": e, "512": e}`, to three places.
    pub fn predictions(&self) -> Value {
        let mut out = serde_json::Map::new();
        for p in CORES {
            let e = (self.efficiency(p) * 1000.0).round() / 1000.0;
            out.insert(p.to_string(), json!(e));
        }
        Value::Object(out)
    }
}

/// Control steps of the slowest of `p` contiguous blocks of `steps`.
fn slowest_block(steps: &[u64], p: usize) -> u64 {
    (0..p)
        .map(|r| steps[block(steps.len(), r, p)].iter().sum::<u64>())
        .max()
        .unwrap_or(0)
}

/// A measured batch's rollout lengths repeated, in job order, to `jobs` rollouts: a
/// scaled-up batch (more policies, more scenarios) with the measured distribution.
pub fn tiled(batch: &[u64], jobs: usize) -> Vec<u64> {
    batch.iter().copied().cycle().take(jobs).collect()
}

/// The distribution of rollout lengths, in control steps.
pub fn distribution(batches: &[Vec<u64>]) -> Value {
    let mut all: Vec<u64> = batches.iter().flatten().copied().collect();
    all.sort_unstable();
    let at = |q: f64| {
        all.get(((all.len() as f64 - 1.0) * q).round() as usize)
            .copied()
    };
    let mean = all.iter().sum::<u64>() as f64 / all.len().max(1) as f64;
    json!({
        "rollouts": all.len(),
        "min": at(0.0),
        "p10": at(0.1),
        "median": at(0.5),
        "p90": at(0.9),
        "max": at(1.0),
        "mean": (mean * 10.0).round() / 10.0,
    })
}
