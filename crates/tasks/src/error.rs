//! Why a task could not be built or run.

use kestrel_config::KeyError;

/// Why a task could not be built from its config, or could not run what was asked.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// A config value is out of range.
    #[error(transparent)]
    Config(#[from] KeyError),
    /// The robot description named by config key `key` cannot be used; the source names the
    /// file and the element.
    #[error("{source} (key `{key}`)")]
    Robot {
        /// The config key naming the file (`robot.urdf`).
        key: &'static str,
        /// What is wrong with it.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The parameters are not a controller of the task (a gait whose feet the legs cannot
    /// reach, a non-finite value).
    #[error("the parameters are not a valid {task}: {message}")]
    InvalidParams {
        /// What they should have been (`gait`).
        task: &'static str,
        /// Why not.
        message: String,
    },
}
