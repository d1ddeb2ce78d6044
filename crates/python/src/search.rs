//! `kestrel_rl.search`: the CLI's search driver (`kestrel hover`, `kestrel gait`) run from
//! Python, writing the same run directory, on the local pool or a Python evaluator.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use kestrel::cli::SearchArgs;
use kestrel::commands::search::{CliTask, run_with};
use kestrel_config::ConfigKind;
use kestrel_config::file::peek_kind;
use kestrel_optim::Evaluator;
use kestrel_tasks::{GaitTask, HoverTask};

use crate::errors::{command_error, runtime_error, value_error};
use crate::remote::{Failure, RemoteEvaluator, RemoteFailed};
use crate::{convert, pools, signals};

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
    let args = SearchArgs {
        config,
        out,
        resume,
        overrides: convert::overrides(overrides)?,
        threads,
        force,
        quiet,
        print_config: false,
    };
    let kind = match (&args.resume, &args.config) {
        (Some(dir), _) => {
            let config = dir.join("config.toml");
            if !config.is_file() {
                return Err(value_error(format!(
                    "{}: no config.toml: not the directory of an unfinished kestrel run",
                    dir.display()
                )));
            }
            peek_kind(&config)
        }
        (None, Some(path)) => peek_kind(path),
        (None, None) => return Err(value_error("search needs a config (or resume=RUN_DIR)")),
    }
    .map_err(value_error)?;
    let result = match kind {
        ConfigKind::Hover => run::<HoverTask>(py, &args, evaluator),
        ConfigKind::Gait => run::<GaitTask>(py, &args, evaluator),
        other => Err(value_error(format!(
            "{}: key `task` is \"{}\": search runs hover and gait configs",
            args.config.as_deref().unwrap_or(Path::new("?")).display(),
            other.name()
        ))),
    };
    result.map(|()| kind.name())
}

/// The driver for task `T`, with the GIL released (a Python evaluator attaches for each
/// batch) and kestrel's SIGINT/SIGTERM handling for the run only.
fn run<T: CliTask>(
    py: Python<'_>,
    args: &SearchArgs,
    evaluator: Option<Py<PyAny>>,
) -> PyResult<()> {
    let failure: Failure = Arc::default();
    let factory = |task: &T| -> anyhow::Result<Box<dyn Evaluator>> {
        match &evaluator {
            None => Ok(Box::new(pools::evaluator(args.threads.map(usize::from))?)),
            Some(python) => {
                let config_toml = toml::to_string(task.config())?;
                let remote =
                    RemoteEvaluator::bind(python, task, &config_toml, Arc::clone(&failure))?;
                Ok(Box::new(remote))
            }
        }
    };
    let outcome = py.detach(|| {
        signals::with_kestrel_handlers(|| {
            catch_unwind(AssertUnwindSafe(|| run_with::<T>(args, &factory)))
        })
    });
    // Python's own handler saw any Ctrl-C too: run it now, once.
    let pending = py.check_signals();
    match outcome {
        Ok(Ok(())) => pending,
        // A PyErr from the factory (a Python evaluator's `_bind`) is raised as it was.
        Ok(Err(e)) => Err(match e.downcast::<PyErr>() {
            Ok(python) => python,
            Err(e) => command_error(&e),
        }),
        Err(payload) if payload.is::<RemoteFailed>() => {
            let python = failure.lock().unwrap_or_else(|e| e.into_inner()).take();
            Err(python.unwrap_or_else(|| runtime_error("the evaluator failed")))
        }
        // A bug: its message as a RuntimeError, never a panic unwinding into Python.
        Err(payload) => Err(runtime_error(format!(
            "kestrel panicked: {}",
            panic_message(payload.as_ref())
        ))),
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}
