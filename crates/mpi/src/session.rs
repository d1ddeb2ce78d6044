//! One command's life on every rank: setup (what the workers build their objectives from,
//! and whether they could), the batches, and the stop that releases the workers.

use std::cell::Cell;

use kestrel_optim::{LocalEvaluator, Objective};

use crate::comm;
use crate::evaluator::MpiEvaluator;
use crate::wire::{Reader, Request, Writer};
use crate::world::{Mpi, describe_rank};

/// A worker that could not build what rank 0 asked for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RankFailure {
    /// The rank and its host: `rank 1 (node17)`.
    pub rank: String,
    /// Its error.
    pub message: String,
}

/// Rank 0's side of one command. Dropping it stops the workers, so that every way out of a
/// command (success, bad input, an error before the first batch) releases them.
pub struct Session<'m> {
    mpi: &'m Mpi,
    stopped: Cell<bool>,
}

impl std::fmt::Debug for Session<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Session {{ ranks: {} }}", self.mpi.ranks())
    }
}

impl<'m> Session<'m> {
    /// Rank 0: starts a command.
    ///
    /// # Panics
    /// On any other rank.
    pub fn root(mpi: &'m Mpi) -> Self {
        assert!(mpi.is_root(), "kestrel-mpi: a session is rank 0's");
        Self {
            mpi,
            stopped: Cell::new(false),
        }
    }

    /// The ranks.
    pub fn ranks(&self) -> usize {
        self.mpi.ranks()
    }

    /// Sends `setup` (a task's config) to every worker and gathers whether each could
    /// build its objectives from it.
    pub fn setup(&self, setup: &[u8]) -> Result<(), Vec<RankFailure>> {
        comm::broadcast(&mut Request::Setup(setup.to_vec()).encode());
        let failures: Vec<RankFailure> = comm::gather(&[])
            .iter()
            .skip(1)
            .filter_map(|reply| {
                let mut r = Reader::new(reply);
                (r.u64() == 1).then(|| RankFailure {
                    rank: String::from_utf8_lossy(r.bytes()).into_owned(),
                    message: String::from_utf8_lossy(r.bytes()).into_owned(),
                })
            })
            .collect();
        if failures.is_empty() {
            Ok(())
        } else {
            Err(failures)
        }
    }

    /// The evaluator over every rank, for batches of `objectives` (in the order the workers
    /// serve them), rank 0's block on `local`.
    pub fn evaluator(&self, local: LocalEvaluator, objectives: &[&dyn Objective]) -> MpiEvaluator {
        MpiEvaluator::new(local, objectives, self.mpi.ranks())
    }

    /// Ends the command on every worker (also done on drop).
    pub fn stop(&self) {
        if !self.stopped.replace(true) {
            comm::broadcast(&mut Request::Stop.encode());
        }
    }
}

impl Drop for Session<'_> {
    fn drop(&mut self) {
        self.stop();
    }
}

/// A worker's start of a command: the setup rank 0 sends, or `None` when rank 0 ended the
/// command before any (bad input, `--print-config`).
pub fn receive_setup(mpi: &Mpi) -> Option<Vec<u8>> {
    assert!(!mpi.is_root(), "kestrel-mpi: rank 0 sends the setup");
    match Request::decode(&comm::receive_broadcast()) {
        Request::Setup(bytes) => Some(bytes),
        Request::Stop => None,
        other => panic!("kestrel-mpi: a batch before the setup: {other:?}"),
    }
}

/// A worker: tells rank 0 whether it could build its objectives (`Err`: why not).
pub fn report_setup(mpi: &Mpi, outcome: Result<(), String>) {
    let mut w = Writer::default();
    match outcome {
        Ok(()) => w.u64(0),
        Err(message) => {
            w.u64(1);
            w.bytes(describe_rank(mpi.rank()).as_bytes());
            w.bytes(message.as_bytes());
        }
    }
    comm::send_to_root(&w.0);
}

/// A worker that could not set up: waits for rank 0 to stop the command.
pub fn wait_for_stop(mpi: &Mpi) {
    assert!(!mpi.is_root(), "kestrel-mpi: rank 0 stops the command");
    match Request::decode(&comm::receive_broadcast()) {
        Request::Stop => {}
        other => panic!("kestrel-mpi: a batch for a rank that could not set up: {other:?}"),
    }
}
