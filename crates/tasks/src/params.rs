//! What both tasks' configs share: `[initial]` parameters by name, `[eval]`, and parameters
//! written out by name.

use std::collections::BTreeMap;

use kestrel_config::KeyError;
use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize};

/// `[eval]`: the held-out evaluation of the initial and final parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalSection {
    /// Held-out episodes (scenarios the search never saw).
    pub episodes: usize,
}

impl Default for EvalSection {
    fn default() -> Self {
        Self { episodes: 20 }
    }
}

impl EvalSection {
    /// Checks the section; keys are relative to `[eval]`.
    pub fn validate(&self) -> Result<(), KeyError> {
        kestrel_config::check::at_least("episodes", self.episodes as u64, 1)
    }
}

/// Checks an `[initial]` section: every key is one of the task's parameter `names` and every
/// value is finite. Keys are relative to `[initial]`.
pub fn check_initial(
    initial: &BTreeMap<String, f64>,
    names: &[&str],
    task: &str,
) -> Result<(), KeyError> {
    for (name, v) in initial {
        if !names.contains(&name.as_str()) {
            return Err(KeyError::new(
                name,
                format!("is not a {task} parameter (expected one of {names:?})"),
            ));
        }
        kestrel_config::check::finite(name, *v)?;
    }
    Ok(())
}

/// `defaults` with the `[initial]` values applied by name.
pub(crate) fn with_initial(
    names: &[&str],
    defaults: &[f64],
    initial: &BTreeMap<String, f64>,
) -> Vec<f64> {
    names
        .iter()
        .zip(defaults)
        .map(|(name, default)| initial.get(*name).copied().unwrap_or(*default))
        .collect()
}

/// Parameter values with their names, serialised as a map in parameter order.
#[derive(Clone, Copy, Debug)]
pub struct NamedParams<'a> {
    /// The names, in vector order.
    pub names: &'a [&'static str],
    /// The values.
    pub values: &'a [f64],
}

impl NamedParams<'_> {
    /// (name, value) pairs in parameter order.
    pub fn pairs(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.names.iter().copied().zip(self.values.iter().copied())
    }
}

impl Serialize for NamedParams<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.names.len()))?;
        for (name, value) in self.pairs() {
            map.serialize_entry(name, &value)?;
        }
        map.end()
    }
}
