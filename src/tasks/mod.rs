//! The tasks kestrel searches: each a config, an objective and its metrics.

pub mod gait;
pub mod hover;
pub mod hover_explore;

use std::collections::BTreeMap;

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
    /// Checks the section.
    pub fn validate(&self) -> Result<(), (String, String)> {
        if self.episodes == 0 {
            return Err(("eval.episodes".into(), "must be >= 1".into()));
        }
        Ok(())
    }
}

/// Checks an `[initial]` section: every key is one of the task's parameter `names` and every
/// value is finite. The error is (key, what was expected).
pub(crate) fn check_initial(
    initial: &BTreeMap<String, f64>,
    names: &[&str],
    task: &str,
) -> Result<(), (String, String)> {
    for (name, v) in initial {
        if !names.contains(&name.as_str()) {
            return Err((
                format!("initial.{name}"),
                format!("is not a {task} parameter (expected one of {names:?})"),
            ));
        }
        if !v.is_finite() {
            return Err((format!("initial.{name}"), "must be a finite number".into()));
        }
    }
    Ok(())
}
