//! What ends a kestrel command, and with which exit code.

use std::fmt;

/// Bad input: a config, parameter file or URDF that cannot be used. The message names the
/// file, the key or element, and what was expected. Exit code 2.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    message: String,
}

impl InputError {
    /// An input error whose whole message is `message`.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for InputError {}

/// Exit codes, documented in the README's "When things go wrong".
pub mod exit {
    /// Success.
    pub const OK: u8 = 0;
    /// The run failed for a reason other than its input (I/O, a bug).
    pub const FAILURE: u8 = 1;
    /// Bad input: config, parameters or URDF.
    pub const INPUT: u8 = 2;
}
