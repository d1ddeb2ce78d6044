//! The errors of config values and config files.

use std::fmt;
use std::path::PathBuf;

/// A config value that parsed but cannot be used.
///
/// `key` is the dotted path (`search.eps`, `env.target_m[1]`) relative to the section that
/// found it; whoever knows the section's place prefixes it with [`within`](Self::within).
/// `expected` is a sentence fragment starting with a verb (`must be > 0 (got 0)`). `origin`
/// is where the value came from (`configs/hover.toml:3:7`, `--set`), once known.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyError {
    /// Dotted key of the offending value.
    pub key: String,
    /// What was expected, starting with a verb.
    pub expected: String,
    /// Where the value came from, if known.
    pub origin: Option<String>,
}

impl KeyError {
    /// `key` is unusable: `expected` says what it must be.
    pub fn new(key: impl Into<String>, expected: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            expected: expected.into(),
            origin: None,
        }
    }

    /// The same error with `prefix.` in front of its key.
    ///
    /// ```
    /// let e = kestrel_config::KeyError::new("scale", "must be >= 0").within("env.gusts");
    /// assert_eq!(e.key, "env.gusts.scale");
    /// ```
    pub fn within(mut self, prefix: &str) -> Self {
        self.key = format!("{prefix}.{}", self.key);
        self
    }

    /// The same error located at `origin`.
    pub fn at(mut self, origin: impl Into<String>) -> Self {
        self.origin = Some(origin.into());
        self
    }
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(origin) = &self.origin {
            write!(f, "{origin}: ")?;
        }
        write!(f, "key `{}` {}", self.key, self.expected)
    }
}

impl std::error::Error for KeyError {}

/// Why a config file could not be used.
#[derive(Debug)]
pub enum ConfigError {
    /// The file could not be read.
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML, or does not have the config's shape (an unknown key, a
    /// wrong type); the message is located.
    Syntax(String),
    /// A value is out of range.
    Key(KeyError),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Read { path, source } => {
                write!(f, "{}: cannot read config: {source}", path.display())
            }
            ConfigError::Syntax(message) => f.write_str(message),
            ConfigError::Key(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ConfigError::Read { source, .. } => Some(source),
            _ => None,
        }
    }
}

impl From<KeyError> for ConfigError {
    fn from(e: KeyError) -> Self {
        ConfigError::Key(e)
    }
}
