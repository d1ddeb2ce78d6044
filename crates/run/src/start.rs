//! The start of a run: a new one from its config and overrides, or an unfinished one from
//! its checkpoint. Bad input is refused here, before anything is written.

use std::path::{Path, PathBuf};

use kestrel_config::file::load;
use kestrel_config::{ConfigFile, ConfigSource, Override, Valid};
use kestrel_optim::{Method, Search};
use kestrel_tasks::{Task, TaskError};

use crate::checkpoint::{Checkpoint, InputFile, config_table, first_difference};
use crate::dir::{self, DirState};
use crate::recorder::Recorder;
use crate::{InputError, RunError, cannot_write};

/// A run ready to search: fresh or resumed.
pub(crate) struct Prepared<T: Task> {
    /// The task, built once.
    pub task: T,
    /// The run directory.
    pub dir: PathBuf,
    /// The search, at the checkpoint's iteration.
    pub search: Search,
    /// What each iteration writes.
    pub recorder: Recorder,
}

/// A new run of the config at `path` with `overrides`, into `out`.
pub(crate) fn start<T: Task>(
    path: &Path,
    overrides: &[Override],
    out: Option<&Path>,
    force: bool,
) -> Result<Prepared<T>, RunError> {
    let (config, source) = load::<T::Config>(path, overrides).map_err(InputError::from)?;
    let inputs = fingerprint_inputs(&*config, &source)?;
    let task: T = build_task(config.clone(), &source)?;
    check_method(&task, &source)?;
    let search = Search::new(
        task.search_config().clone(),
        task.space().clone(),
        task.initial().to_vec(),
    )
    .map_err(|e| InputError::new(format!("{}: {e}", source.path().display())))?;

    // The directory last: bad input never leaves one behind.
    let dir = out.map_or_else(|| dir::default_dir(T::NAME), Path::to_path_buf);
    dir::prepare(&dir, force)?;
    let checkpoint = Checkpoint::new(T::NAME, &config, inputs, search.state().clone())?;
    let path = dir.join(dir::CONFIG);
    let text = toml::to_string(&config).map_err(RunError::failed)?;
    dir::write_atomic(&path, text.as_bytes()).map_err(|e| cannot_write(&path, e))?;
    let recorder = Recorder::new(dir.clone(), checkpoint);
    // The directory is resumable from the start.
    recorder.write_synced()?;
    Ok(Prepared {
        task,
        dir,
        search,
        recorder,
    })
}

/// Checks that every file `config` names exists; the error points at the key naming it.
pub fn check_input_files<C: ConfigFile>(
    config: &C,
    source: &ConfigSource,
) -> Result<(), InputError> {
    for (key, file) in config.input_files() {
        if !file.is_file() {
            return Err(source
                .error(
                    &key,
                    format!(
                        "names {}, which is not a file (a relative path in a config file is \
                         relative to that file; given with --set, to the current directory)",
                        file.display()
                    ),
                )
                .into());
        }
    }
    Ok(())
}

/// The task for `config`, its config errors located in the config's `source`.
pub fn build_task<T: Task>(
    config: Valid<T::Config>,
    source: &ConfigSource,
) -> Result<T, InputError> {
    T::new(config).map_err(|e| task_error(e, source))
}

/// A task's refusal as the user sees it: a config error located in `source`.
pub fn task_error(e: TaskError, source: &ConfigSource) -> InputError {
    match e {
        TaskError::Config(e) => source.locate(e).into(),
        other => InputError::new(other.to_string()),
    }
}

/// Checks that every file the config names exists, and fingerprints it for the checkpoint.
fn fingerprint_inputs<C: ConfigFile>(
    config: &C,
    source: &ConfigSource,
) -> Result<Vec<InputFile>, InputError> {
    check_input_files(config, source)?;
    let mut inputs = Vec::new();
    for (key, file) in config.input_files() {
        let input = InputFile::read(&key, &file).map_err(|e| {
            source.error(
                &key,
                format!("names {}, which cannot be read: {e}", file.display()),
            )
        })?;
        inputs.push(input);
    }
    Ok(inputs)
}

/// `lr-action` needs an objective that explores with a Gaussian policy, `analytic` one with
/// an exact gradient.
fn check_method<T: Task>(task: &T, source: &ConfigSource) -> Result<(), InputError> {
    let method = task.search_config().method;
    let exploring = task.objective().as_exploring().is_some();
    if method == Method::LrAction && !exploring {
        return Err(source
            .error(
                "search.method",
                format!(
                    "is \"lr-action\", which needs a task that explores with a Gaussian \
                     policy; {} does not yet: choose forward, central, regression, \
                     lr-parameter or kohl-stone",
                    T::NAME
                ),
            )
            .into());
    }
    let differentiable = task.objective().as_differentiable().is_some();
    if method == Method::Analytic && !differentiable {
        return Err(source
            .error(
                "search.method",
                format!(
                    "is \"analytic\", which needs the return's exact gradient; {} has none: \
                     {}; choose forward, central, regression, lr-parameter or kohl-stone",
                    T::NAME,
                    not_differentiable_because(T::NAME)
                ),
            )
            .into());
    }
    Ok(())
}

/// Why a task's return has no exact gradient.
fn not_differentiable_because(task: &str) -> &'static str {
    match task {
        "gait" => {
            "its feet's contacts with the ground make the return non-differentiable in rapier \
             (the contact forces switch on and off)"
        }
        _ => {
            "the analytic gradient differentiates rapier's direct integration of the airborne \
             body, so it needs env.integrator = \"direct\""
        }
    }
}

/// The unfinished run in `dir` from its checkpoint; `config` and `overrides`, if given,
/// must resolve to the run's own config.
pub(crate) fn resume<T: Task>(
    dir: &Path,
    config: Option<&Path>,
    overrides: &[Override],
) -> Result<Prepared<T>, RunError> {
    check_unfinished(dir)?;
    let mut checkpoint = Checkpoint::read(dir, T::NAME)?;
    let file = dir.join(dir::CHECKPOINT);
    let damaged = |what: String| {
        InputError::new(format!(
            "{}: {what} (the checkpoint is damaged)",
            file.display()
        ))
    };
    let run_config: T::Config = serde_path_to_error::deserialize(toml::Value::Table(
        checkpoint.config.clone(),
    ))
    .map_err(|e| {
        let key = e.path().to_string();
        damaged(format!("key `config.{key}`: {}", e.into_inner()))
    })?;
    let run_config = Valid::new(run_config).map_err(|e| {
        let e = e.within("config");
        damaged(format!("key `{}` {}", e.key, e.expected))
    })?;
    check_same_config::<T>(&checkpoint, dir, config, overrides)?;
    checkpoint.check_inputs(dir)?;

    let task =
        T::new(run_config).map_err(|e| InputError::new(format!("{}: {e}", file.display())))?;
    let search = Search::resume(
        task.search_config().clone(),
        task.space().clone(),
        checkpoint.state.clone(),
    )
    .map_err(|e| damaged(e.to_string()))?
    .with_seconds_offset(checkpoint.seconds());
    checkpoint.resumed_at.push(checkpoint.state.iteration);
    let recorder = Recorder::new(dir.to_owned(), checkpoint);
    recorder.write_synced()?;
    Ok(Prepared {
        task,
        dir: dir.to_owned(),
        search,
        recorder,
    })
}

/// Refuses a directory that holds no unfinished run.
fn check_unfinished(dir: &Path) -> Result<(), InputError> {
    let shown = dir.display();
    match dir::state(dir) {
        DirState::Completed => Err(InputError::new(format!(
            "{shown}: the run is complete ({} exists): nothing to resume",
            dir::SUMMARY
        ))),
        DirState::Empty => Err(InputError::new(format!(
            "{shown}: no {}: not the directory of an unfinished kestrel run",
            dir::CHECKPOINT
        ))),
        DirState::Unfinished => Ok(()),
    }
}

/// The checkpoint's config is the run's config: one given again must be the same, and
/// overrides alone are refused.
fn check_same_config<T: Task>(
    checkpoint: &Checkpoint,
    dir: &Path,
    config: Option<&Path>,
    overrides: &[Override],
) -> Result<(), RunError> {
    if let Some(path) = config {
        let (given, _) = load::<T::Config>(path, overrides).map_err(InputError::from)?;
        let given = config_table(&given)?;
        if let Some((key, was, now)) = first_difference(&checkpoint.config, &given) {
            let show = |v: Option<toml::Value>| v.map_or("absent".to_owned(), |v| v.to_string());
            return Err(InputError::new(format!(
                "{}: key `{key}` is {} but the run in {} was started with {}; a resumed \
                 run keeps the config it started with (resume without --config, or start a \
                 new run with --out)",
                path.display(),
                show(now),
                dir.display(),
                show(was)
            ))
            .into());
        }
    } else if let Some(o) = overrides.first() {
        return Err(InputError::new(format!(
            "--set {}: a resumed run keeps the config it started with ({}); start a new run \
             to change it",
            o.key,
            dir.join(dir::CONFIG).display()
        ))
        .into());
    }
    Ok(())
}
