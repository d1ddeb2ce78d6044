//! Range checks that name the key: `check::positive("dt", dt)?`.

use crate::KeyError;

/// `ok`, or a [`KeyError`] for `key` with the expectation `expected()`.
pub fn require(ok: bool, key: &str, expected: impl FnOnce() -> String) -> Result<(), KeyError> {
    if ok {
        Ok(())
    } else {
        Err(KeyError::new(key, expected()))
    }
}

/// `value` is finite and > 0.
pub fn positive(key: &str, value: impl Into<f64>) -> Result<(), KeyError> {
    let v = value.into();
    require(v.is_finite() && v > 0.0, key, || {
        format!("must be > 0 (got {v})")
    })
}

/// `value` is finite and >= 0.
pub fn non_negative(key: &str, value: impl Into<f64>) -> Result<(), KeyError> {
    let v = value.into();
    require(v.is_finite() && v >= 0.0, key, || {
        format!("must be >= 0 (got {v})")
    })
}

/// `value` is finite.
pub fn finite(key: &str, value: impl Into<f64>) -> Result<(), KeyError> {
    let v = value.into();
    require(v.is_finite(), key, || {
        format!("must be a finite number (got {v})")
    })
}

/// `value` lies in `[low, high]`.
pub fn within(key: &str, value: impl Into<f64>, low: f64, high: f64) -> Result<(), KeyError> {
    let v = value.into();
    require((low..=high).contains(&v), key, || {
        format!("must be in [{low}, {high}] (got {v})")
    })
}

/// `value` is at least `min`.
pub fn at_least(key: &str, value: u64, min: u64) -> Result<(), KeyError> {
    require(value >= min, key, || {
        format!("must be at least {min} (got {value})")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_the_key_and_the_value() {
        assert!(positive("a", 1.0).is_ok());
        assert_eq!(
            positive("a", 0.0).unwrap_err().expected,
            "must be > 0 (got 0)"
        );
        assert!(positive("a", f64::NAN).is_err());
        assert!(non_negative("a", 0.0f32).is_ok());
        assert!(finite("a", f64::INFINITY).is_err());
        assert_eq!(
            within("a", 2.0, -1.0, 1.0).unwrap_err().to_string(),
            "key `a` must be in [-1, 1] (got 2)"
        );
        assert_eq!(
            at_least("n", 0, 1).unwrap_err().expected,
            "must be at least 1 (got 0)"
        );
    }
}
