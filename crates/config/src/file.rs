//! Config files: TOML read, overridden with dotted `KEY=VALUE` pairs, checked, and turned
//! into one validated struct.
//!
//! Errors name the file, the dotted key (with line and column where the file gives them)
//! and what was expected. Relative paths inside a config file are relative to that file's
//! directory; relative paths given as overrides are relative to the current directory.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{ConfigError, KeyError, Valid, Validate};

/// What a config file is for: its top-level `task` key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ConfigKind {
    /// A hover search (`kestrel hover`).
    Hover,
    /// A gait search (`kestrel gait`).
    Gait,
    /// An estimator study (`kestrel gradient`).
    Gradient,
}

impl ConfigKind {
    /// The name as written in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ConfigKind::Hover => "hover",
            ConfigKind::Gait => "gait",
            ConfigKind::Gradient => "gradient",
        }
    }
}

/// One `KEY=VALUE` override (the CLI's `--set`).
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Dotted key, e.g. `search.iterations`.
    pub key: String,
    /// The value: parsed as TOML, or taken as a string when it is not valid TOML
    /// (so `robot.urdf=../x.urdf` needs no quotes).
    pub value: toml::Value,
}

impl Override {
    /// An override of `key` with a value already parsed.
    pub fn new(key: impl Into<String>, value: toml::Value) -> Self {
        Self {
            key: key.into(),
            value,
        }
    }
}

/// A `KEY=VALUE` override that is not one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OverrideSyntax(String);

impl std::fmt::Display for OverrideSyntax {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OverrideSyntax {}

impl std::str::FromStr for Override {
    type Err = OverrideSyntax;

    fn from_str(s: &str) -> Result<Self, OverrideSyntax> {
        let (key, raw) = s
            .split_once('=')
            .ok_or_else(|| OverrideSyntax(format!("`{s}` is not KEY=VALUE")))?;
        let key = key.trim();
        if !is_dotted_key(key) {
            return Err(OverrideSyntax(format!(
                "`{key}` is not a dotted config key (like search.iterations)"
            )));
        }
        let raw = raw.trim();
        let value = format!("v = {raw}")
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(raw.to_owned()));
        Ok(Self::new(key, value))
    }
}

/// Whether `key` is `part(.part)*` of letters, digits, `_` and `-`.
fn is_dotted_key(key: &str) -> bool {
    !key.is_empty()
        && key.split('.').all(|part| {
            !part.is_empty()
                && part
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        })
}

/// What a config type does after parsing: resolve its paths and check its values (its
/// [`Validate`] impl, which checks every section).
pub trait ConfigFile: DeserializeOwned + Serialize + Validate {
    /// What this config type is for.
    const KIND: ConfigKind;

    /// The config's `task` key.
    fn kind(&self) -> ConfigKind;

    /// Makes relative paths absolute: `base` is the config file's directory; paths whose
    /// key `is_overridden` came from an override and stay relative to the current directory.
    fn resolve_paths(&mut self, _base: &Path, _is_overridden: &dyn Fn(&str) -> bool) {}

    /// Fills in the defaults that come from the files the config names (an MJCF robot's own
    /// time step) for the keys that neither the file nor an override set: `is_set` says
    /// which were. Runs after [`Self::resolve_paths`] and before the config is validated, so the
    /// values written to a run directory are the resolved ones and a resume reads them back.
    fn resolve_defaults(&mut self, _is_set: &dyn Fn(&str) -> bool) -> Result<(), KeyError> {
        Ok(())
    }

    /// Files the config names, by dotted key (a URDF): checked to exist before a run starts
    /// and fingerprinted by its checkpoint.
    fn input_files(&self) -> Vec<(String, PathBuf)> {
        Vec::new()
    }
}

/// Resolves `path` (from config key `key`) against `base`, or against the current directory
/// if it was overridden, into an absolute path: a resumed run must find the same file from
/// wherever it is started.
pub fn resolve(path: &mut PathBuf, key: &str, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
    if path.is_relative() && !is_overridden(key) {
        *path = base.join(&*path);
    }
    // Canonical where the file exists (no `configs/../`); a missing file keeps its absolute
    // spelling for the error message. Only an empty path stays as it is.
    if let Ok(absolute) = std::fs::canonicalize(&*path).or_else(|_| std::path::absolute(&*path)) {
        *path = absolute;
    }
}

/// Reads the top-level `task` of the config at `path`.
pub fn peek_kind(path: &Path) -> Result<ConfigKind, ConfigError> {
    #[derive(Deserialize)]
    struct Peek {
        task: Option<ConfigKind>,
    }
    let text = read(path)?;
    let peek: Peek = deserialize(path, &text)?;
    peek.task.ok_or_else(|| {
        ConfigError::Syntax(format!(
            "{}: missing top-level key `task` (expected \"hover\", \"gait\" or \"gradient\")",
            path.display()
        ))
    })
}

fn read(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_owned(),
        source,
    })
}

/// Line and column (1-based) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn deserialize<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, ConfigError> {
    let file = path.display();
    let located = |e: &toml::de::Error| match e.span() {
        Some(span) => {
            let (line, col) = line_col(text, span.start);
            format!("{file}:{line}:{col}")
        }
        None => file.to_string(),
    };
    let deserializer = toml::de::Deserializer::parse(text).map_err(|e| {
        ConfigError::Syntax(format!("{}: invalid TOML: {}", located(&e), e.message()))
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        ConfigError::Syntax(format!(
            "{}: {}{}",
            located(&inner),
            key_prefix(&key),
            inner.message()
        ))
    })
}

/// "key `KEY`: " for an error at `KEY`, nothing at the top level (serde_path_to_error's ".").
fn key_prefix(key: &str) -> String {
    if key == "." {
        String::new()
    } else {
        format!("key `{key}`: ")
    }
}

/// Sets dotted `key` in `table` to `value`, creating tables on the way.
fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let mut parts = key.split('.').peekable();
    let mut table = table;
    while let Some(part) = parts.next() {
        if parts.peek().is_none() {
            table.insert(part.to_owned(), value);
            return Ok(());
        }
        let entry = table
            .entry(part.to_owned())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{part}` in `{key}` is a value, not a table"))?;
    }
    unreachable!("split always yields at least one part")
}

/// Where a loaded config came from: its file's text and the keys the overrides replaced, so
/// that a mistake found after loading (a URDF that does not exist, a run that cannot
/// resume) can be reported at its line and column too.
#[derive(Clone, Debug)]
pub struct ConfigSource {
    path: PathBuf,
    text: String,
    overridden: Vec<String>,
}

impl ConfigSource {
    /// The config file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether `key` (dotted, possibly with `[i]` indices) was set, or lies inside a table
    /// set, by an override.
    pub fn is_overridden(&self, key: &str) -> bool {
        self.overridden.iter().any(|o| covers(o, key))
    }

    /// Whether `key` was given at all: in the file, or by an override.
    pub fn is_set(&self, key: &str) -> bool {
        self.is_overridden(key) || locate(&self.text, key).is_some()
    }

    /// Where `key`'s value came from: `--set`, `FILE:LINE:COLUMN` of its value, or `FILE`
    /// when the key is absent from the file (its default was used).
    pub fn origin(&self, key: &str) -> String {
        if self.is_overridden(key) {
            return "--set".to_owned();
        }
        match locate(&self.text, key) {
            Some(offset) => {
                let (line, col) = line_col(&self.text, offset);
                format!("{}:{line}:{col}", self.path.display())
            }
            None => self.path.display().to_string(),
        }
    }

    /// The error for `key`, located: `ORIGIN: key `KEY` EXPECTED`.
    pub fn error(&self, key: &str, expected: impl Into<String>) -> KeyError {
        self.locate(KeyError::new(key, expected))
    }

    /// `e` located at its key's origin.
    pub fn locate(&self, e: KeyError) -> KeyError {
        let origin = self.origin(&e.key);
        e.at(origin)
    }
}

/// Whether override key `set` covers config key `key` (equal, or a table above it).
fn covers(set: &str, key: &str) -> bool {
    key == set
        || key
            .strip_prefix(set)
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
}

/// Byte offset of the value of dotted `key` (parts may end in `[i]` array indices) in TOML
/// `text`, if the text is valid and holds the key.
fn locate(text: &str, key: &str) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut table: &DeTable<'_> = root.get_ref();
    let mut found: Option<&toml::Spanned<DeValue<'_>>> = None;
    for part in key.split('.') {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if let Some(value) = found {
            table = match value.get_ref() {
                DeValue::Table(t) => t,
                _ => return None,
            };
        }
        let mut value = table
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == name)
            .map(|(_, v)| v)?;
        for index in indices.split('[').skip(1) {
            let i: usize = index.strip_suffix(']')?.parse().ok()?;
            value = match value.get_ref() {
                DeValue::Array(items) => items.get(i)?,
                _ => return None,
            };
        }
        found = Some(value);
    }
    found.map(|v| v.span().start)
}

/// Loads the config of type `T` from `path` with `overrides` applied, resolved and
/// validated, with the [`ConfigSource`] for locating later errors.
pub fn load<T: ConfigFile>(
    path: &Path,
    overrides: &[Override],
) -> Result<(Valid<T>, ConfigSource), ConfigError> {
    let text = read(path)?;
    // Parse the file alone first: its mistakes get line and column.
    let mut config: T = deserialize(path, &text)?;
    if !overrides.is_empty() {
        config = apply_overrides(path, &text, overrides)?;
    }
    let source = ConfigSource {
        path: path.to_owned(),
        text,
        overridden: overrides.iter().map(|o| o.key.clone()).collect(),
    };
    if config.kind() != T::KIND {
        return Err(source
            .error(
                "task",
                format!(
                    "is \"{}\" but a {} config was expected: run `kestrel {}` with this config",
                    config.kind().name(),
                    T::KIND.name(),
                    config.kind().name()
                ),
            )
            .into());
    }
    let base = path.parent().unwrap_or(Path::new("."));
    config.resolve_paths(base, &|key| source.is_overridden(key));
    config
        .resolve_defaults(&|key| source.is_set(key))
        .map_err(|e| source.locate(e))?;
    let config = Valid::new(config).map_err(|e| source.locate(e))?;
    Ok((config, source))
}

/// The file's `text` with `overrides` set, deserialised; errors name the override.
fn apply_overrides<T: DeserializeOwned>(
    path: &Path,
    text: &str,
    overrides: &[Override],
) -> Result<T, ConfigError> {
    let file = path.display();
    let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        ConfigError::Syntax(format!("{file}: invalid TOML: {}", e.message()))
    })?;
    for o in overrides {
        set_key(&mut table, &o.key, o.value.clone())
            .map_err(|m| ConfigError::Syntax(format!("--set {}: {m}", o.key)))?;
    }
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let key = e.path().to_string();
        // The override may name the key, a table above it, or a key below it
        // (`--set search.eps.x=1` makes `search.eps` a table).
        let by_override = overrides
            .iter()
            .any(|o| covers(&o.key, &key) || covers(&key, &o.key));
        let origin = if by_override {
            format!("--set {key}")
        } else {
            format!("{file} (with --set overrides): {}", key_prefix(&key))
        };
        ConfigError::Syntax(format!(
            "{}: {}",
            origin.trim_end_matches([':', ' ']),
            e.into_inner().message()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_parse_as_toml_or_fall_back_to_strings() {
        let o: Override = "search.iterations=5".parse().unwrap();
        assert_eq!(o.value, toml::Value::Integer(5));
        let o: Override = "robot.urdf=../x.urdf".parse().unwrap();
        assert_eq!(o.value, toml::Value::String("../x.urdf".into()));
        let o: Override = "env.target_m=[0, 0, -1.5]".parse().unwrap();
        assert!(o.value.is_array());
        assert!("noequals".parse::<Override>().is_err());
        assert!("a..b=1".parse::<Override>().is_err());
    }

    #[test]
    fn set_key_creates_tables_and_refuses_values_as_tables() {
        let mut t = toml::Table::new();
        set_key(&mut t, "a.b.c", toml::Value::Integer(1)).unwrap();
        assert_eq!(t["a"]["b"]["c"].as_integer(), Some(1));
        assert!(set_key(&mut t, "a.b.c.d", toml::Value::Integer(1)).is_err());
    }

    #[test]
    fn values_are_located_by_dotted_key() {
        let text = "task = \"hover\"\n[search]\neps = 0\n[env]\ntarget_m = [0, 1, 2]\n\
                    gusts = { scale = -1 }\n";
        let at = |key| locate(text, key).map(|o| line_col(text, o));
        assert_eq!(at("search.eps"), Some((3, 7)));
        assert_eq!(at("env.target_m[2]"), Some((5, 19)));
        assert_eq!(at("env.gusts.scale"), Some((6, 19)));
        assert_eq!(at("search.seed"), None);
        assert_eq!(at("env.target_m[9]"), None);
        assert_eq!(at("task.x"), None);
    }

    #[test]
    fn overrides_cover_their_subkeys_only() {
        assert!(covers("env.gusts", "env.gusts.scale"));
        assert!(covers("env.target_m", "env.target_m[1]"));
        assert!(covers("search.eps", "search.eps"));
        assert!(!covers("search.eps", "search.eps2"));
    }

    #[test]
    fn line_and_column() {
        assert_eq!(line_col("a\nbc\nd", 3), (2, 2));
        assert_eq!(line_col("abc", 0), (1, 1));
    }
}
