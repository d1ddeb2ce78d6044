//! What a caller asks for: a new run or the resumption of an unfinished one.

use std::path::PathBuf;

use kestrel_config::Override;

/// A run to make: the typed form of `kestrel hover|gait --config FILE [--set ...] [--out DIR]
/// [--force]` or `--resume DIR`.
#[derive(Clone, Debug, PartialEq)]
pub enum RunSpec {
    /// A new run of the config in `config` with `overrides` applied, into `out` (default:
    /// `runs/TASK-YYYYMMDDTHHMMSSZ`). A directory holding a run is refused unless `force`,
    /// which removes that run's files and nothing else.
    New {
        /// The task config (TOML).
        config: PathBuf,
        /// Dotted-key overrides, applied in order.
        overrides: Vec<Override>,
        /// The run directory.
        out: Option<PathBuf>,
        /// Overwrite a completed or unfinished run in `out`.
        force: bool,
    },
    /// The unfinished run in `dir`, from its checkpoint; it ends exactly as the
    /// uninterrupted run would have. A `config` given again (with its `overrides`) must
    /// resolve to the run's own; overrides alone are refused.
    Resume {
        /// The run directory.
        dir: PathBuf,
        /// The config the run was started with, to check against.
        config: Option<PathBuf>,
        /// Overrides of `config`.
        overrides: Vec<Override>,
    },
}
