//! The start of a run: a new one from `--config` and `--set`, or an unfinished one from its
//! checkpoint (`--resume DIR`). Bad input is refused here, before anything is written.

use std::path::{Path, PathBuf};

use kestrel_config::file::load;
use kestrel_config::{ConfigFile, ConfigSource};
use kestrel_optim::{Method, Search};
use kestrel_tasks::Task;

use super::recorder::Recorder;
use super::{CliTask, check_iterations};
use crate::checkpoint::{Checkpoint, InputFile, config_table, first_difference};
use crate::cli::SearchArgs;
use crate::commands::{build_task, check_input_files};
use crate::error::InputError;
use crate::run_dir::{self, DirState};

/// A run ready to search: fresh or resumed.
pub(super) struct Prepared<T: Task> {
    /// The task, built once.
    pub task: T,
    /// The run directory.
    pub dir: PathBuf,
    /// The search, at the checkpoint's iteration.
    pub search: Search,
    /// What each iteration writes.
    pub recorder: Recorder,
}

impl<T: Task> Prepared<T> {
    /// The line announcing the run.
    pub fn banner(&self, name: &str, workers: &str) -> String {
        let config = self.task.search_config();
        let resumed = match self.recorder.checkpoint().resumed_at.last() {
            Some(i) => format!(", resumed at iteration {i}"),
            None => String::new(),
        };
        format!(
            "kestrel {name}: {} search, {} seeding, {} iterations{resumed}, {workers} -> {}",
            config.method.name(),
            config.seeding.name(),
            config.iterations,
            self.dir.display()
        )
    }
}

/// `--print-config`: the fully resolved config, and nothing run.
pub(super) fn print_config<T: Task>(args: &SearchArgs) -> anyhow::Result<()> {
    let path = args
        .config
        .as_deref()
        .ok_or_else(|| InputError::new("--print-config needs --config FILE"))?;
    let (config, _) = load::<T::Config>(path, &args.overrides)?;
    print!("{}", toml::to_string(&config)?);
    Ok(())
}

/// A new run from `--config` and `--set`.
pub(super) fn start<T: CliTask>(args: &SearchArgs) -> anyhow::Result<Prepared<T>> {
    let path = args.config.as_deref().ok_or_else(|| {
        InputError::new(format!(
            "kestrel {} needs --config FILE (or --resume DIR)",
            T::NAME
        ))
    })?;
    let (config, source) = load::<T::Config>(path, &args.overrides)?;
    let inputs = fingerprint_inputs(&config, &source)?;
    let task: T = build_task(config.clone(), &source)?;
    check_iterations(task.search_config().iterations, &source)?;
    check_method(&task, &source)?;
    let search = Search::new(
        task.search_config().clone(),
        task.space().clone(),
        task.initial().to_vec(),
    )
    .map_err(|e| InputError::new(format!("{}: {e}", source.path().display())))?;

    // The directory last: bad input never leaves one behind.
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| run_dir::default_dir(T::NAME));
    run_dir::prepare(&dir, args.force)?;
    let checkpoint = Checkpoint::new(T::NAME, &config, inputs, search.state().clone())?;
    let path = dir.join(run_dir::CONFIG);
    run_dir::write_atomic(&path, toml::to_string(&config)?.as_bytes())
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?;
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

/// An unfinished run from its checkpoint (`--resume DIR`).
pub(super) fn resume<T: CliTask>(dir: &Path, args: &SearchArgs) -> anyhow::Result<Prepared<T>> {
    check_unfinished(dir)?;
    let mut checkpoint = Checkpoint::read(dir, T::NAME)?;
    let file = dir.join(run_dir::CHECKPOINT);
    let damaged = |what: String| {
        InputError::new(format!(
            "{}: {what} (the checkpoint is damaged)",
            file.display()
        ))
    };
    let config: T::Config = serde_path_to_error::deserialize(toml::Value::Table(
        checkpoint.config.clone(),
    ))
    .map_err(|e| {
        let key = e.path().to_string();
        damaged(format!("key `config.{key}`: {}", e.into_inner()))
    })?;
    config
        .validate()
        .map_err(|e| damaged(format!("key `config.{}` {}", e.key, e.expected)))?;
    check_same_config::<T>(&checkpoint, dir, args)?;
    checkpoint.check_inputs(dir)?;

    let task = T::new(config).map_err(|e| InputError::new(format!("{}: {e}", file.display())))?;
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
    match run_dir::state(dir) {
        DirState::Completed => Err(InputError::new(format!(
            "{shown}: the run is complete ({} exists): nothing to resume",
            run_dir::SUMMARY
        ))),
        DirState::Empty => Err(InputError::new(format!(
            "{shown}: no {}: not the directory of an unfinished kestrel run",
            run_dir::CHECKPOINT
        ))),
        DirState::Unfinished => Ok(()),
    }
}

/// The checkpoint's config is the run's config: one given again must be the same, and
/// `--set` alone is refused.
fn check_same_config<T: Task>(
    checkpoint: &Checkpoint,
    dir: &Path,
    args: &SearchArgs,
) -> anyhow::Result<()> {
    if let Some(path) = &args.config {
        let (given, _) = load::<T::Config>(path, &args.overrides)?;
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
    } else if let Some(o) = args.overrides.first() {
        return Err(InputError::new(format!(
            "--set {}: a resumed run keeps the config it started with ({}); start a new run \
             to change it",
            o.key,
            dir.join(run_dir::CONFIG).display()
        ))
        .into());
    }
    Ok(())
}
