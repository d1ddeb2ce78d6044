//! The crate's error type.

use kestrel_config::KeyError;

/// What can go wrong before or during a search. Every variant names what it is about, so
/// that a CLI can print it as the whole message.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptimError {
    /// A config value is out of range: its dotted key (`search.eps`) and what it must be.
    #[error(transparent)]
    Invalid(#[from] KeyError),
    /// A vector's length does not match the objective's parameter count.
    #[error("{what} has {got} entries but the objective has {dim} parameters")]
    Dimension {
        /// Which vector.
        what: String,
        /// Its length.
        got: usize,
        /// The objective's parameter count.
        dim: usize,
    },
    /// `lr-action` was asked of an objective that cannot explore.
    #[error(
        "search.method `lr-action` needs an objective that implements ExploringObjective \
         (this task's objective does not); use another method"
    )]
    NotExploring,
    /// `analytic` was asked of an objective without an exact gradient.
    #[error(
        "search.method `analytic` needs an objective with an exact gradient (Differentiable); \
         this task's objective has none: use another method"
    )]
    NotDifferentiable,
    /// The evaluator could not run a batch (see [`EvaluatorError`]).
    #[error(transparent)]
    Evaluator(#[from] EvaluatorError),
    /// The rayon thread pool could not be built.
    #[error("could not start {threads} worker threads: {message}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// rayon's message.
        message: String,
    },
}

impl OptimError {
    /// An [`OptimError::Invalid`] for `key`.
    ///
    /// ```
    /// use kestrel_optim::OptimError;
    /// let e = OptimError::invalid("search.eps", "must be > 0");
    /// assert_eq!(e.to_string(), "key `search.eps` must be > 0");
    /// ```
    pub fn invalid(key: impl Into<String>, expected: impl Into<String>) -> Self {
        OptimError::Invalid(KeyError::new(key, expected))
    }
}

/// A batch an [`Evaluator`](crate::Evaluator) could not run: a worker process died, a
/// cluster went away, a reply was malformed. It names the worker, so that the message says
/// where to look.
///
/// ```
/// use kestrel_optim::EvaluatorError;
/// let e = EvaluatorError::new("MPI rank 3", "sent 5 rollouts for a block of 4");
/// assert_eq!(e.to_string(), "MPI rank 3 failed: sent 5 rollouts for a block of 4");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{worker} failed: {message}")]
pub struct EvaluatorError {
    /// The worker that failed (`MPI rank 3`, `Ray actor 1 of 4`).
    pub worker: String,
    /// What went wrong.
    pub message: String,
}

impl EvaluatorError {
    /// `worker` failed with `message`.
    pub fn new(worker: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            worker: worker.into(),
            message: message.into(),
        }
    }
}
