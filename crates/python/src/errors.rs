//! Rust errors as Python exceptions: bad input is a `ValueError` carrying the Rust message
//! (file, key, line and column, what was expected), never a panic.

use std::fmt::Display;

use pyo3::PyErr;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};

use kestrel::error::{exit, exit_code};

/// Bad input: a config, a parameter array, a URDF, a settings dict.
pub fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Something other than the input went wrong (a file that cannot be written, a search that
/// produced a non-finite parameter).
pub fn runtime_error(e: impl Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A command's error classified as the CLI classifies it for its exit code: input errors
/// are `ValueError`, a run stopped by SIGINT or SIGTERM is `KeyboardInterrupt` (its message
/// says how to resume), anything else `RuntimeError` with its chain of causes.
pub fn command_error(e: &anyhow::Error) -> PyErr {
    match exit_code(e) {
        exit::INPUT => value_error(e),
        exit::SIGINT | exit::SIGTERM | exit::SIGUSR1 | exit::SIGUSR2 => {
            PyKeyboardInterrupt::new_err(e.to_string())
        }
        _ => runtime_error(format!("{e:#}")),
    }
}
