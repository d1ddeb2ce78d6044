//! Python values to and from the formats kestrel's configs and reports use: TOML values
//! (overrides, settings dicts) in, JSON reports out.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};

use kestrel_config::Override;

use crate::errors::value_error;

/// A Python value as the TOML value a config file would hold: bool, int, float, str (and
/// `os.PathLike`), lists and tuples as arrays, dicts with str keys as tables; numpy scalars
/// and arrays by their Python values.
pub fn to_toml(value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(d)?));
    }
    if value.cast::<PyList>().is_ok() || value.cast::<PyTuple>().is_ok() {
        let items: PyResult<Vec<_>> = value.try_iter()?.map(|v| to_toml(&v?)).collect();
        return Ok(toml::Value::Array(items?));
    }
    if value.cast::<PyFloat>().is_ok() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    // Python ints and numpy integers (anything with __index__).
    if value.hasattr("__index__")? {
        let i: i64 = value
            .extract()
            .map_err(|_| value_error(format!("{value} does not fit a 64-bit TOML integer")))?;
        return Ok(toml::Value::Integer(i));
    }
    if value.hasattr("__fspath__")? {
        let os = value.py().import("os")?;
        return to_toml(&os.call_method1("fspath", (value,))?);
    }
    // numpy arrays and scalars (float32, bool_): their Python values.
    if value.hasattr("tolist")? {
        let plain = value.call_method0("tolist")?;
        if !plain.is(value) {
            return to_toml(&plain);
        }
    }
    if let Ok(f) = value.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "{} is not a config value: use a bool, int, float, str, list or dict",
        value.get_type().name()?
    )))
}

/// A dict with str keys as a TOML table.
pub fn to_table(dict: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| value_error(format!("config keys are strings, not {key:?}")))?;
        table.insert(key, to_toml(&value)?);
    }
    Ok(table)
}

/// `{"search.seed": 2}` as the CLI's `--set search.seed=2` overrides.
pub fn overrides(dict: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let Some(dict) = dict else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(dict.len());
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| value_error(format!("override keys are strings, not {key:?}")))?;
        // Parsed as `KEY=0` for the CLI's own check of the dotted key, then given the value.
        let mut o: Override = format!("{key}=0")
            .parse()
            .map_err(|e| value_error(format!("overrides: {e}")))?;
        o.value = to_toml(&value)?;
        out.push(o);
    }
    Ok(out)
}

/// `patch` written over `base`, table by table (the keys `patch` does not name keep their
/// values).
pub fn merge(base: &mut toml::Table, patch: toml::Table) {
    for (key, value) in patch {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(p)) => merge(b, p),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// A config section from a TOML table, its errors naming the key under `section`
/// (`env.wind.kind: unknown variant ...`).
pub fn section<T: serde::de::DeserializeOwned>(section: &str, table: toml::Table) -> PyResult<T> {
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let key = e.path().to_string();
        let key = if key == "." {
            section.to_owned()
        } else {
            format!("{section}.{key}")
        };
        value_error(format!("key `{key}`: {}", e.into_inner()))
    })
}

/// A value's TOML table (a config section serialised).
pub fn table_of(value: &impl serde::Serialize) -> toml::Table {
    match toml::Value::try_from(value) {
        Ok(toml::Value::Table(t)) => t,
        _ => unreachable!("config sections serialise to tables"),
    }
}

/// A serde value as the Python object `json.loads` makes of its JSON: floats exact (JSON
/// carries the shortest decimal that reads back as the same f64), maps in field order.
pub fn to_python<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(crate::errors::runtime_error)?;
    py.import("json")?.call_method1("loads", (text,))
}
