//! [`Valid`]: a config section that has been checked, so that whatever takes one need not
//! check it again.
//!
//! A section is validated once, where it is built (read from a file, derived from another,
//! written in code), and the constructors downstream take `Valid<Section>` instead of
//! `Section`: a value that has not been checked does not reach them, because the only ways
//! to get a `Valid` are to run the section's [`Validate::validate`] or to take a part of a
//! value that is [`Valid`] already ([`Valid::part`], for a whole whose check covers it).
//!
//! ```
//! use kestrel_config::{KeyError, Valid, Validate, check};
//!
//! #[derive(Clone, Debug)]
//! struct Servo { gain: f64 }
//!
//! impl Validate for Servo {
//!     fn validate(&self) -> Result<(), KeyError> {
//!         check::positive("gain", self.gain)
//!     }
//! }
//!
//! /// Needs no check of its own: `servo` was checked where it was built.
//! fn stiffness(servo: &Valid<Servo>) -> f64 {
//!     1.0 / servo.gain
//! }
//!
//! let e = Servo { gain: 0.0 }.validated().unwrap_err().within("servo");
//! assert_eq!(e.to_string(), "key `servo.gain` must be > 0 (got 0)");
//! assert_eq!(stiffness(&Servo { gain: 4.0 }.validated().unwrap()), 0.25);
//! ```
//!
//! A plain section does not reach such a function:
//!
//! ```compile_fail
//! # use kestrel_config::{KeyError, Valid, Validate};
//! # struct Servo { gain: f64 }
//! # impl Validate for Servo {
//! #     fn validate(&self) -> Result<(), KeyError> { Ok(()) }
//! # }
//! fn stiffness(servo: &Valid<Servo>) -> f64 { 1.0 / servo.gain }
//! stiffness(&Servo { gain: 0.0 });
//! ```
//!
//! and its field cannot be set from outside, nor changed once it holds a value:
//!
//! ```compile_fail
//! # use kestrel_config::{KeyError, Valid, Validate};
//! # struct Servo { gain: f64 }
//! # impl Validate for Servo {
//! #     fn validate(&self) -> Result<(), KeyError> { Ok(()) }
//! # }
//! let mut servo = Servo { gain: 1.0 }.validated().unwrap();
//! servo.gain = 0.0;
//! ```

use std::ops::Deref;

use serde::{Serialize, Serializer};

use crate::KeyError;

/// A config section that checks its own values.
///
/// Keys in the error are relative to the section (`gain`, `gusts.scale`); whoever holds the
/// section where it sits in a bigger one prefixes them with [`KeyError::within`].
pub trait Validate {
    /// Checks every value, naming the key of the first bad one.
    fn validate(&self) -> Result<(), KeyError>;

    /// The section, checked: the one way into a [`Valid`] besides [`Valid::part`].
    fn validated(self) -> Result<Valid<Self>, KeyError>
    where
        Self: Sized,
    {
        Valid::new(self)
    }
}

/// A section whose [`Validate::validate`] checks its part `P` with `P`'s own check, failing
/// whenever `P`'s would: a [`Valid`] whole then holds a valid `P`, which [`Valid::part`]
/// hands down without checking it again.
///
/// Implement it beside the whole's `validate`, for parts that `validate` checks
/// unconditionally (`self.env.validate().map_err(|e| e.within("env"))?`): that is the whole
/// proof, so it is written where the check is. A part checked only under some condition, or
/// checked by a rule of the whole's rather than its own, is not covered.
pub trait Covers<P: Validate> {
    /// The part.
    fn part(&self) -> &P;
}

/// A `T` whose [`Validate::validate`] passed: read it through `Deref`, take it out with
/// [`into_inner`](Self::into_inner); there is no way to change it in place, so it stays
/// valid. To change a valid section, take it out, change it and validate it again.
#[derive(Clone, Debug, PartialEq)]
pub struct Valid<T>(T);

impl<T: Validate> Valid<T> {
    /// `value`, if its check passes; the error's key is relative to `T`.
    pub fn new(value: T) -> Result<Self, KeyError> {
        value.validate()?;
        Ok(Self(value))
    }

    /// The valid part `P` of this valid whole, without checking it again: sound because the
    /// whole's check ran and [`Covers`] says it checks `P` with `P`'s own check.
    pub fn part<P>(&self) -> Valid<P>
    where
        T: Covers<P>,
        P: Validate + Clone,
    {
        let part = self.0.part().clone();
        debug_assert!(
            part.validate().is_ok(),
            "a Covers impl claims a part its whole's check does not check"
        );
        Valid(part)
    }
}

impl<T> Valid<T> {
    /// The value, no longer marked valid (to change it, or to hand it to code that takes a
    /// plain `T`).
    pub fn into_inner(self) -> T {
        self.0
    }
}

impl<T> Deref for Valid<T> {
    type Target = T;

    fn deref(&self) -> &T {
        &self.0
    }
}

impl<T> AsRef<T> for Valid<T> {
    fn as_ref(&self) -> &T {
        &self.0
    }
}

/// Written as the value itself. (There is no `Deserialize`: a value read back is checked
/// again, by [`Valid::new`].)
impl<T: Serialize> Serialize for Valid<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check;

    #[derive(Clone, Debug, PartialEq)]
    struct Part {
        gain: f64,
    }

    impl Validate for Part {
        fn validate(&self) -> Result<(), KeyError> {
            check::positive("gain", self.gain)
        }
    }

    #[derive(Clone, Debug)]
    struct Whole {
        part: Part,
        steps: usize,
    }

    impl Validate for Whole {
        fn validate(&self) -> Result<(), KeyError> {
            self.part.validate().map_err(|e| e.within("part"))?;
            check::at_least("steps", self.steps as u64, 1)
        }
    }

    impl Covers<Part> for Whole {
        fn part(&self) -> &Part {
            &self.part
        }
    }

    #[test]
    fn only_a_value_that_passes_its_check_is_valid() {
        assert_eq!(Part { gain: 2.0 }.validated().unwrap().gain, 2.0);
        let e = Part { gain: -1.0 }.validated().unwrap_err();
        assert_eq!(e.key, "gain");
    }

    #[test]
    fn a_whole_reports_its_parts_keys_within_it_and_hands_them_down_valid() {
        let bad = Whole {
            part: Part { gain: 0.0 },
            steps: 3,
        };
        assert_eq!(Valid::new(bad).unwrap_err().key, "part.gain");
        let whole = Valid::new(Whole {
            part: Part { gain: 3.0 },
            steps: 3,
        })
        .unwrap();
        let part: Valid<Part> = whole.part();
        assert_eq!(part.into_inner(), Part { gain: 3.0 });
        assert_eq!(whole.steps, 3);
    }
}
