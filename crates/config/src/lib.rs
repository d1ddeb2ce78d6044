//! kestrel-config: config values and what is wrong with them.
//!
//! Every kestrel crate checks its own config sections and reports a bad value as one
//! [`KeyError`]: the dotted key, what was expected, and (once a file has been read) where
//! the value came from. The [`file`] module reads a TOML file, applies `--set`-style
//! [`Override`]s, and locates every mistake at `FILE:LINE:COLUMN`, so the command line and
//! the Python package report bad input alike. A section is checked once, where it is built,
//! into a [`Valid`] value that the code downstream takes without checking it again.
//!
//! ```
//! use kestrel_config::{KeyError, check};
//!
//! fn validate(gain: f64) -> Result<(), KeyError> {
//!     check::positive("gain", gain)
//! }
//! let e = validate(-1.0).unwrap_err().within("env");
//! assert_eq!(e.to_string(), "key `env.gain` must be > 0 (got -1)");
//! ```

#![warn(missing_docs)]

pub mod check;
mod error;
pub mod file;
mod valid;

pub use error::{ConfigError, KeyError};
pub use file::{ConfigFile, ConfigKind, ConfigSource, Override};
pub use valid::{Covers, Valid, Validate};

// The README's examples run as doctests, so that what crates.io shows compiles.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
