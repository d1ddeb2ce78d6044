//! What every iteration leaves on disk: the checkpoint (the resumable state) and
//! history.csv (a view of it), written atomically, synced at most every [`SYNC_SECONDS`].

use std::path::PathBuf;
use std::time::Instant;

use kestrel_optim::{IterationRecord, SearchState};

use crate::checkpoint::Checkpoint;
use crate::{RunError, cannot_write, dir};

/// The longest a checkpoint goes unsynced to disk: what a power loss can cost, at most.
pub const SYNC_SECONDS: f64 = 10.0;

/// Owns a run's checkpoint and history.csv.
pub(crate) struct Recorder {
    dir: PathBuf,
    checkpoint: Checkpoint,
    last_sync: Instant,
}

impl Recorder {
    /// The recorder of the run in `dir`, from its `checkpoint`.
    pub fn new(dir: PathBuf, checkpoint: Checkpoint) -> Self {
        Self {
            dir,
            checkpoint,
            last_sync: Instant::now(),
        }
    }

    /// The checkpoint as of the last recorded iteration.
    pub fn checkpoint(&self) -> &Checkpoint {
        &self.checkpoint
    }

    /// Records a finished iteration: the checkpoint first (it is the resumable state,
    /// history.csv a view of it). Every iteration survives a killed process; a sync (against
    /// power loss) at most every [`SYNC_SECONDS`] keeps short iterations from waiting on
    /// the disk.
    pub fn record(
        &mut self,
        record: &IterationRecord,
        state: &SearchState,
    ) -> Result<(), RunError> {
        self.checkpoint.state = state.clone();
        self.checkpoint.history.push(record.clone());
        let sync = self.last_sync.elapsed().as_secs_f64() >= SYNC_SECONDS;
        if sync {
            self.last_sync = Instant::now();
        }
        self.checkpoint.write_with(&self.dir, sync)?;
        let path = self.dir.join(dir::HISTORY);
        let csv = dir::history_csv(&self.checkpoint.history);
        dir::write_atomic_unsynced(&path, csv.as_bytes()).map_err(|e| cannot_write(&path, e))
    }

    /// Rewrites the checkpoint, synced: before a user resumes from it.
    pub fn write_synced(&self) -> Result<(), RunError> {
        self.checkpoint.write(&self.dir)
    }
}
