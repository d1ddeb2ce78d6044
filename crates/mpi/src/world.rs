//! MPI's start and end in a kestrel process: whether a launcher started it, initialising
//! with funneled threading, and the panic hook that aborts the whole job.

use mpi::Threading;
use mpi::environment::Universe;
use mpi::traits::*;

/// Environment variables MPI launchers set in every process they start (Open MPI's
/// `mpirun`, MPICH's and Intel MPI's Hydra, Slurm's `srun` with PMI or PMIx).
const LAUNCHER_VARIABLES: [&str; 5] = [
    "OMPI_COMM_WORLD_SIZE",
    "PMI_SIZE",
    "PMIX_RANK",
    "MV2_COMM_WORLD_SIZE",
    "PMI_RANK",
];

/// Whether an MPI launcher started this process. A kestrel built with MPI and run without
/// a launcher stays a plain one-process program: no singleton MPI start, which is slow and,
/// under some launchers, fails.
pub fn launched() -> bool {
    LAUNCHER_VARIABLES
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

/// What can stop MPI from starting.
#[derive(Debug, thiserror::Error)]
pub enum MpiError {
    /// `MPI_Init_thread` had already run in this process.
    #[error("MPI is already initialised in this process")]
    AlreadyInitialised,
    /// The library cannot give the threading kestrel needs.
    #[error(
        "the MPI library offers {0:?} threading; kestrel needs Funneled (rollouts run on \
         threads, MPI is called from the main thread only)"
    )]
    Threading(Threading),
}

/// An initialised MPI: finalised when dropped. Only the thread that made it may call MPI.
pub struct Mpi {
    _universe: Universe,
    rank: usize,
    ranks: usize,
}

impl std::fmt::Debug for Mpi {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Mpi {{ rank: {}, ranks: {} }}", self.rank, self.ranks)
    }
}

impl Mpi {
    /// Initialises MPI with funneled threading (rayon threads run the rollouts, only this
    /// thread calls MPI) and installs the panic hook that aborts the job.
    pub fn init() -> Result<Self, MpiError> {
        let (universe, threading) = mpi::initialize_with_threading(Threading::Funneled)
            .ok_or(MpiError::AlreadyInitialised)?;
        if matches!(threading, Threading::Single) {
            return Err(MpiError::Threading(threading));
        }
        let world = universe.world();
        let mpi = Self {
            rank: world.rank() as usize,
            ranks: world.size() as usize,
            _universe: universe,
        };
        abort_on_panic();
        Ok(mpi)
    }

    /// This process's rank.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The number of ranks.
    pub fn ranks(&self) -> usize {
        self.ranks
    }

    /// Whether this is rank 0, which owns the search.
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    /// This rank and its host, for messages: `rank 1 (node17)`.
    pub fn describe(&self) -> String {
        describe_rank(self.rank)
    }
}

/// `rank R (HOST)`.
pub(crate) fn describe_rank(rank: usize) -> String {
    match mpi::environment::processor_name() {
        Ok(host) => format!("rank {rank} ({host})"),
        Err(_) => format!("rank {rank}"),
    }
}

/// A panic on one rank would leave the others waiting in a collective forever: after the
/// usual message, abort every rank of the job (exit code 70, EX_SOFTWARE).
fn abort_on_panic() {
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        report(info);
        eprintln!("kestrel: a panic on one MPI rank: aborting every rank of the job");
        mpi::topology::SimpleCommunicator::world().abort(70);
    }));
}
