//! Where a command's batches run: on this process's rayon pool, or over MPI ranks when the
//! binary is built with the feature `mpi` and an MPI launcher (`mpirun`, `srun`) started it.

/// Where a command's batches run.
#[derive(Debug)]
pub enum Backend {
    /// This process's rayon pool (`--threads`).
    Local,
    /// Every rank of an MPI job, `--threads` threads each; this process is `mpi.rank()`.
    #[cfg(feature = "mpi")]
    Mpi(kestrel_mpi::Mpi),
}

impl Backend {
    /// MPI when this binary has it and a launcher started this process; local otherwise.
    /// A kestrel built with MPI and run without a launcher is a plain one-process kestrel.
    pub fn from_environment() -> anyhow::Result<Self> {
        #[cfg(feature = "mpi")]
        if kestrel_mpi::launched() {
            let mpi =
                kestrel_mpi::Mpi::init().map_err(|e| anyhow::anyhow!("cannot start MPI: {e}"))?;
            return Ok(Backend::Mpi(mpi));
        }
        Ok(Backend::Local)
    }

    /// Whether this process serves another rank's command instead of running its own.
    pub fn is_worker(&self) -> bool {
        match self {
            Backend::Local => false,
            #[cfg(feature = "mpi")]
            Backend::Mpi(mpi) => !mpi.is_root(),
        }
    }
}

/// Makes the evaluator of a command's batches once its task is built: local, or over MPI
/// ranks (which build the same task from its config).
pub trait Evaluators {
    /// The evaluator for `task`'s batches, with `threads` threads per process.
    fn for_task<T: kestrel_tasks::Task>(
        &self,
        task: &T,
        threads: Option<u16>,
    ) -> anyhow::Result<Box<dyn kestrel_optim::Evaluator>>;
}

/// This process's rayon pool.
#[derive(Clone, Copy, Debug)]
pub struct LocalEvaluators;

impl Evaluators for LocalEvaluators {
    fn for_task<T: kestrel_tasks::Task>(
        &self,
        _task: &T,
        threads: Option<u16>,
    ) -> anyhow::Result<Box<dyn kestrel_optim::Evaluator>> {
        let pool = super::thread_pool(threads)?;
        Ok(Box::new(kestrel_optim::LocalEvaluator::from_pool(pool)))
    }
}

pub use kestrel_run::workers;
