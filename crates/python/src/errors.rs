//! Rust errors as Python exceptions: bad input is a `ValueError` carrying the Rust message
//! (file, key, line and column, what was expected), never a panic.

use std::fmt::Display;

use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// Bad input: a config, a parameter array, a URDF, a settings dict.
pub fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Something other than the input went wrong (a file that cannot be written, a search that
/// produced a non-finite parameter).
pub fn runtime_error(e: impl Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}
