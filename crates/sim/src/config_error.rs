//! The error a config section reports when one of its values is out of range.

use std::fmt;

/// A value in a config section that parsed but is not acceptable.
///
/// `key` is the dotted path relative to the section (`gusts.scale`); the caller that
/// knows the section's place in the file prefixes it (`env.gusts.scale`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InvalidValue {
    /// Dotted key of the offending value.
    pub key: String,
    /// What was expected, e.g. "a number > 0".
    pub expected: String,
}

impl InvalidValue {
    /// An invalid `key` for which `expected` describes the accepted values.
    pub fn new(key: impl Into<String>, expected: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            expected: expected.into(),
        }
    }

    /// The same error with `prefix.` in front of its key.
    pub fn within(mut self, prefix: &str) -> Self {
        self.key = format!("{prefix}.{}", self.key);
        self
    }
}

impl fmt::Display for InvalidValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` must be {}", self.key, self.expected)
    }
}

impl std::error::Error for InvalidValue {}

/// Checks `value` is finite and strictly positive.
pub(crate) fn positive(key: &str, value: f64) -> Result<(), InvalidValue> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(InvalidValue::new(
            key,
            format!("a finite number > 0 (got {value})"),
        ))
    }
}

/// Checks `value` is finite and not negative.
pub(crate) fn non_negative(key: &str, value: f64) -> Result<(), InvalidValue> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(InvalidValue::new(
            key,
            format!("a finite number >= 0 (got {value})"),
        ))
    }
}

/// Checks `value` is finite.
pub(crate) fn finite(key: &str, value: f64) -> Result<(), InvalidValue> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InvalidValue::new(
            key,
            format!("a finite number (got {value})"),
        ))
    }
}
