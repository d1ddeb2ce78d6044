//! numpy arguments checked and copied into Rust.
//!
//! numpy itself refuses a wrong dtype or number of dimensions (`TypeError`); what is
//! checked here is the shape, as a `ValueError` naming the argument. Arrays are copied
//! while the GIL is held: the copy honours any strides or order, and no other Python thread
//! can change the values once the GIL is released for the rollouts.

use numpy::{Element, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::PyResult;

use crate::errors::value_error;

/// A `[rows, cols]` matrix, row-major, checked to have `cols` columns.
pub fn matrix<T: Element + Copy>(
    name: &str,
    array: &PyReadonlyArray2<'_, T>,
    cols: usize,
) -> PyResult<(Vec<T>, usize)> {
    let [rows, got] = [array.shape()[0], array.shape()[1]];
    if got != cols {
        return Err(value_error(format!(
            "{name} must have shape [N, {cols}] (got [{rows}, {got}])"
        )));
    }
    Ok((array.as_array().iter().copied().collect(), rows))
}

/// A vector, checked to have `len` entries when given.
pub fn vector<T: Element + Copy>(
    name: &str,
    array: &PyReadonlyArray1<'_, T>,
    len: Option<usize>,
) -> PyResult<Vec<T>> {
    let got = array.len();
    if let Some(len) = len.filter(|&len| len != got) {
        return Err(value_error(format!(
            "{name} must have shape [{len}] (got [{got}])"
        )));
    }
    Ok(array.as_array().iter().copied().collect())
}

/// Checks that `name` (`len` long) matches `other` (`expected` long).
pub fn same_length(name: &str, len: usize, other: &str, expected: usize) -> PyResult<()> {
    if len == expected {
        Ok(())
    } else {
        Err(value_error(format!(
            "{name} has {len} entries but {other} has {expected}: they must match"
        )))
    }
}
