//! `kestrel_rl.search`: a kestrel-run run (what `kestrel hover` and `kestrel gait` run)
//! from Python, writing the same run directory, on the local pool or a Python evaluator.
//!
//! Ctrl-C is Python's: between iterations the run asks Python for pending signals
//! (`PyErr_CheckSignals`), and a handler that raised (`KeyboardInterrupt`) raises the
//! run's stop token, so the run writes its checkpoint and stops. No signal handler of
//! kestrel's is installed.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use kestrel_config::ConfigKind;
use kestrel_config::file::peek_kind;
use kestrel_optim::{Evaluator, IterationRecord, SearchState};
use kestrel_run::{Observer, Outcome, RunError, RunSpec, Started, StopToken, progress_line};
use kestrel_tasks::{GaitTask, HoverTask, Task};

use crate::errors::{runtime_error, value_error};
use crate::remote::{Failure, RemoteEvaluator};
use crate::{convert, pools};

/// Runs the search of the config at `config` (or resumes the run in `resume`) into run
/// directory `out`, as `kestrel hover|gait --config CONFIG --out OUT [--set ...]` does.
/// Returns the task's name; the caller reads `out/summary.json`.
#[pyfunction]
#[pyo3(signature = (config, out, overrides=None, threads=None, evaluator=None, force=false, quiet=true, resume=None))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments
pub fn search(
    py: Python<'_>,
    config: Option<PathBuf>,
    out: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyDict>>,
    threads: Option<u16>,
    evaluator: Option<Py<PyAny>>,
    force: bool,
    quiet: bool,
    resume: Option<PathBuf>,
) -> PyResult<&'static str> {
    if threads == Some(0) {
        return Err(value_error("threads must be at least 1 (got 0)"));
    }
    let overrides = convert::overrides(overrides)?;
    let (kind, spec) = match (resume, config) {
        (Some(dir), config) => {
            let run_config = dir.join("config.toml");
            if !run_config.is_file() {
                return Err(value_error(format!(
                    "{}: no config.toml: not the directory of an unfinished kestrel run",
                    dir.display()
                )));
            }
            let kind = peek_kind(&run_config).map_err(value_error)?;
            let spec = RunSpec::Resume {
                dir,
                config,
                overrides,
            };
            (kind, spec)
        }
        (None, Some(config)) => {
            let kind = peek_kind(&config).map_err(value_error)?;
            let spec = RunSpec::New {
                config,
                overrides,
                out,
                force,
            };
            (kind, spec)
        }
        (None, None) => return Err(value_error("search needs a config (or resume=RUN_DIR)")),
    };
    let settings = Settings {
        threads,
        evaluator,
        quiet,
    };
    let result = match kind {
        ConfigKind::Hover => run::<HoverTask>(py, &spec, &settings),
        ConfigKind::Gait => run::<GaitTask>(py, &spec, &settings),
        other => Err(value_error(format!(
            "{}: key `task` is \"{}\": search runs hover and gait configs",
            config_path(&spec).display(),
            other.name()
        ))),
    };
    result.map(|()| kind.name())
}

/// How `search` runs, besides what it runs.
struct Settings {
    threads: Option<u16>,
    evaluator: Option<Py<PyAny>>,
    quiet: bool,
}

fn config_path(spec: &RunSpec) -> &Path {
    match spec {
        RunSpec::New { config, .. } => config,
        RunSpec::Resume { dir, .. } => dir,
    }
}

/// The run for task `T`, with the GIL released (a Python evaluator attaches for each batch,
/// the observer for each iteration's signal check).
fn run<T: Task>(py: Python<'_>, spec: &RunSpec, settings: &Settings) -> PyResult<()> {
    let failure: Failure = Arc::default();
    let keep = |e: PyErr| {
        let message = e.to_string();
        *failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
        RunError::failed(message)
    };
    let factory = |task: &T| -> Result<Box<dyn Evaluator>, RunError> {
        match &settings.evaluator {
            None => match pools::evaluator(settings.threads.map(usize::from)) {
                Ok(local) => Ok(Box::new(local)),
                Err(e) => Err(keep(e)),
            },
            Some(python) => {
                let config_toml = toml::to_string(task.config()).map_err(RunError::failed)?;
                match RemoteEvaluator::bind(python, task, &config_toml, Arc::clone(&failure)) {
                    Ok(remote) => Ok(Box::new(remote)),
                    Err(e) => Err(keep(e)),
                }
            }
        }
    };
    let stop = StopToken::new();
    let mut face = PythonFace::new(settings.quiet, stop.clone());
    let outcome = py.detach(|| kestrel_run::run::<T>(spec, &factory, &mut face, &stop));
    // A Ctrl-C during the evaluation, after the last check: run Python's handler now.
    let pending = py.check_signals();
    let kept = failure.lock().unwrap_or_else(|e| e.into_inner()).take();
    match outcome {
        Ok(Outcome::Completed { .. }) => pending,
        Ok(Outcome::Stopped {
            dir,
            iterations_done,
            iterations,
        }) => Err(stopped::<T>(
            face.interrupted.take(),
            &dir,
            iterations_done,
            iterations,
        )),
        // The Python exception that stopped the evaluator is raised as it was.
        Err(e) => Err(kept.unwrap_or_else(|| match e {
            RunError::Input(e) => value_error(e),
            other => runtime_error(other),
        })),
    }
}

/// The `KeyboardInterrupt` of a run the user stopped: it says how to continue.
fn stopped<T: Task>(
    interrupted: Option<PyErr>,
    dir: &Path,
    iterations_done: u64,
    iterations: u64,
) -> PyErr {
    let message = format!(
        "interrupted after {iterations_done} of {iterations} iterations; the checkpoint in {} \
         holds them. Continue with: kestrel_rl.search(None, resume={:?}) (or kestrel {} \
         --resume {})",
        dir.display(),
        dir.display().to_string(),
        T::NAME,
        dir.display()
    );
    match interrupted {
        Some(e) => Python::attach(|py| {
            if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                PyKeyboardInterrupt::new_err(message)
            } else {
                // Another exception a signal handler raised: as it was.
                e
            }
        }),
        None => PyKeyboardInterrupt::new_err(message),
    }
}

/// What Python sees of a run: the CLI's banner and log lines on stderr unless `quiet`,
/// and Python's signal check after every iteration.
struct PythonFace {
    quiet: bool,
    stop: StopToken,
    /// The exception a signal handler raised, which stopped the run.
    interrupted: Option<PyErr>,
    session: Instant,
    best: f64,
    total: u64,
    first: u64,
}

impl PythonFace {
    fn new(quiet: bool, stop: StopToken) -> Self {
        Self {
            quiet,
            stop,
            interrupted: None,
            session: Instant::now(),
            best: f64::NEG_INFINITY,
            total: 0,
            first: 0,
        }
    }
}

impl<T: Task> Observer<T> for PythonFace {
    fn started(&mut self, run: &Started<'_>) {
        self.total = run.search.iterations;
        self.first = run.first_iteration;
        self.session = Instant::now();
        if !self.quiet {
            eprintln!("{}", run.banner(T::NAME));
        }
    }

    fn iteration(&mut self, record: &IterationRecord, _state: &SearchState) {
        self.best = self.best.max(record.objective);
        if !self.quiet {
            let elapsed = self.session.elapsed().as_secs_f64();
            let line = progress_line(record, self.best, self.total, self.first, elapsed);
            eprintln!("{line}");
        }
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.interrupted = Some(e);
            self.stop.raise();
        }
    }

    fn warning(&mut self, message: &str) {
        if !self.quiet {
            eprintln!("warning: {message}");
        }
    }
}
