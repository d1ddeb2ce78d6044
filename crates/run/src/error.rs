//! What ends a run early: bad input, or a failure of the run itself.

use std::fmt;

/// Bad input: a config, parameter file, URDF or run directory that cannot be used as asked.
/// The message names the file, the key or element, and what was expected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    message: String,
}

impl InputError {
    /// An input error whose whole message is `message`.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for InputError {}

impl From<kestrel_config::KeyError> for InputError {
    fn from(e: kestrel_config::KeyError) -> Self {
        Self::new(e.to_string())
    }
}

impl From<kestrel_config::ConfigError> for InputError {
    fn from(e: kestrel_config::ConfigError) -> Self {
        Self::new(e.to_string())
    }
}

impl From<kestrel_tasks::TaskError> for InputError {
    fn from(e: kestrel_tasks::TaskError) -> Self {
        Self::new(e.to_string())
    }
}

/// Why a run ended without its results. Every variant's message is complete: a face prints
/// it as it is.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The input cannot be used (nothing was written, or the directory is left as it was).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The run failed for a reason other than its input: a file that cannot be written, a
    /// search that produced a non-finite parameter, an evaluator that could not be made.
    /// The checkpoint of the last completed iteration is kept.
    #[error("{0}")]
    Failed(String),
    /// The evaluator could not run a batch (a worker died); the checkpoint of the last
    /// completed iteration is kept, so the run can be resumed.
    #[error(transparent)]
    Evaluator(#[from] kestrel_optim::EvaluatorError),
}

impl From<kestrel_optim::OptimError> for RunError {
    fn from(e: kestrel_optim::OptimError) -> Self {
        match e {
            kestrel_optim::OptimError::Evaluator(e) => Self::Evaluator(e),
            other => Self::failed(other),
        }
    }
}

impl RunError {
    /// A [`RunError::Failed`] with message `message`.
    pub fn failed(message: impl fmt::Display) -> Self {
        Self::Failed(message.to_string())
    }
}

/// `path` could not be written.
pub(crate) fn cannot_write(path: &std::path::Path, e: impl fmt::Display) -> RunError {
    RunError::failed(format!("{}: cannot write: {e}", path.display()))
}
