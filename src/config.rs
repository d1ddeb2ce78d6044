//! Config files: TOML read, overridden with `--set KEY=VALUE`, checked, and turned into one
//! validated struct per command.
//!
//! Errors name the file, the dotted key (with line and column where the file gives them)
//! and what was expected. Relative paths inside a config file are relative to that file's
//! directory; relative paths given with `--set` are relative to the current directory.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// Which job a config file is for: its top-level `task` key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Task {
    /// `kestrel hover`
    Hover,
    /// `kestrel gait`
    Gait,
    /// `kestrel gradient`
    Gradient,
}

impl Task {
    /// The task's name as written in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Task::Hover => "hover",
            Task::Gait => "gait",
            Task::Gradient => "gradient",
        }
    }
}

/// One `--set KEY=VALUE`.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Dotted key, e.g. `search.iterations`.
    pub key: String,
    /// The value: parsed as TOML, or taken as a string when it is not valid TOML
    /// (so `--set robot.urdf=../x.urdf` needs no quotes).
    pub value: toml::Value,
}

impl std::str::FromStr for Override {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (key, raw) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}` is not KEY=VALUE"))?;
        let key = key.trim();
        let valid_key = !key.is_empty()
            && key.split('.').all(|part| {
                !part.is_empty()
                    && part
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            });
        if !valid_key {
            return Err(format!(
                "`{key}` is not a dotted config key (like search.iterations)"
            ));
        }
        let raw = raw.trim();
        let value = format!("v = {raw}")
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(raw.to_owned()));
        Ok(Self {
            key: key.to_owned(),
            value,
        })
    }
}

/// What a command's config does after parsing: resolve its paths and check its values.
pub trait RunConfig: DeserializeOwned + Serialize {
    /// The task this config type is for.
    const TASK: Task;

    /// The config's `task` key.
    fn task(&self) -> Task;

    /// Makes relative paths absolute: `base` is the config file's directory; paths whose
    /// key `is_overridden` came from `--set` and stay relative to the current directory.
    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool);

    /// Checks every value, naming the key of the first bad one.
    fn validate(&self) -> Result<(), (String, String)>;
}

/// Resolves `path` (from config key `key`) against `base` unless it was overridden, and
/// makes it absolute, so a resolved config saved into a run directory still points at the
/// same file.
pub fn resolve(path: &mut PathBuf, key: &str, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
    if path.is_relative() && !is_overridden(key) {
        *path = base.join(&*path);
    }
    if let Ok(absolute) = std::path::absolute(&*path) {
        *path = absolute;
    }
}

/// Reads the top-level `task` of the config at `path`.
pub fn peek_task(path: &Path) -> Result<Task, InputError> {
    #[derive(Deserialize)]
    struct Peek {
        task: Option<Task>,
    }
    let text = read(path)?;
    let peek: Peek = deserialize(path, &text)?;
    peek.task.ok_or_else(|| {
        InputError::new(format!(
            "{}: missing top-level key `task` (expected \"hover\", \"gait\" or \"gradient\")",
            path.display()
        ))
    })
}

fn read(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path)
        .map_err(|e| InputError::new(format!("{}: cannot read config: {e}", path.display())))
}

/// Line and column (1-based) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn deserialize<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, InputError> {
    let file = path.display();
    let located = |e: &toml::de::Error| match e.span() {
        Some(span) => {
            let (line, col) = line_col(text, span.start);
            format!("{file}:{line}:{col}")
        }
        None => file.to_string(),
    };
    let deserializer = toml::de::Deserializer::parse(text)
        .map_err(|e| InputError::new(format!("{}: invalid TOML: {}", located(&e), e.message())))?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        InputError::new(format!(
            "{}: key `{key}`: {}",
            located(&inner),
            inner.message()
        ))
    })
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

/// Loads the config of type `T` from `path` with `overrides` applied, resolved and
/// validated.
pub fn load<T: RunConfig>(path: &Path, overrides: &[Override]) -> Result<T, InputError> {
    let text = read(path)?;
    let file = path.display();
    // Parse the file alone first: its mistakes get line and column.
    let mut config: T = deserialize(path, &text)?;
    if !overrides.is_empty() {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            InputError::new(format!("{file}: invalid TOML: {}", e.message()))
        })?;
        for o in overrides {
            set_key(&mut table, &o.key, o.value.clone())
                .map_err(|m| InputError::new(format!("--set {}: {m}", o.key)))?;
        }
        config = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let key = e.path().to_string();
            let origin = if overrides.iter().any(|o| key.starts_with(&o.key)) {
                format!("--set {key}")
            } else {
                format!("{file} (with --set overrides): key `{key}`")
            };
            InputError::new(format!("{origin}: {}", e.into_inner()))
        })?;
    }
    if config.task() != T::TASK {
        return Err(InputError::new(format!(
            "{file}: key `task` is \"{}\" but this command runs \"{}\": run `kestrel {}` with \
             this config",
            config.task().name(),
            T::TASK.name(),
            config.task().name()
        )));
    }
    let base = path.parent().unwrap_or(Path::new("."));
    config.resolve_paths(base, &|key| overrides.iter().any(|o| o.key == key));
    config.validate().map_err(|(key, expected)| {
        let origin = if overrides.iter().any(|o| o.key == key) {
            "--set".to_owned()
        } else {
            file.to_string()
        };
        InputError::new(format!("{origin}: key `{key}` {expected}"))
    })?;
    Ok(config)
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
    fn line_and_column() {
        assert_eq!(line_col("a\nbc\nd", 3), (2, 2));
        assert_eq!(line_col("abc", 0), (1, 1));
    }
}
