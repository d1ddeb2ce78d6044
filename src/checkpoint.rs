//! checkpoint.toml: the resumable state of a search run.
//!
//! A checkpoint holds everything the rest of the run depends on: the fully resolved config,
//! the search state (parameters, Adam's moments, iteration, rollout counts, step scale, best
//! iterate), the history so far, and fingerprints of the files the config names (the URDF).
//! Every seed is derived from (master seed, iteration), so resuming from it continues
//! exactly the run that was interrupted, and the final params.toml is byte-identical to an
//! uninterrupted run's.
//!
//! It is TOML because TOML round-trips every `f64` exactly (NaN and infinities included),
//! and a checkpoint one bit off would resume a different run. It is rewritten atomically
//! after every iteration, so a killed run loses at most the iteration in flight.

use std::path::{Path, PathBuf};

use kestrel_optim::{IterationRecord, SearchState};
use serde::{Deserialize, Serialize};

use crate::error::InputError;
use crate::run_dir::{self, CHECKPOINT};

/// The checkpoint file format this kestrel reads and writes.
pub const FORMAT: u32 = 1;

/// The kestrel version that writes checkpoints; a checkpoint from another version is
/// refused, because its physics or estimators may differ and the resumed run would not be
/// the one that was started.
pub const KESTREL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// A file the config names, with a fingerprint of its content when the run started.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputFile {
    /// The config key naming it (`robot.urdf`).
    pub key: String,
    /// Its absolute or resolved path.
    pub path: PathBuf,
    /// Its length in bytes.
    pub bytes: u64,
    /// FNV-1a 64 of its content, in hex: enough to notice an edited file, not a security
    /// measure.
    pub fnv1a64: String,
}

impl InputFile {
    /// Fingerprints `path`, named by config key `key`.
    pub fn read(key: &str, path: &Path) -> std::io::Result<Self> {
        let content = std::fs::read(path)?;
        Ok(Self {
            key: key.to_owned(),
            path: path.to_owned(),
            bytes: content.len() as u64,
            fnv1a64: format!("{:016x}", fnv1a64(&content)),
        })
    }
}

/// FNV-1a, 64 bits: a stable hash (std's hashers may change between Rust releases).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The resumable state of one run (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// [`FORMAT`].
    pub format: u32,
    /// The kestrel version that started the run.
    pub kestrel_version: String,
    /// The task (`hover`, `gait`).
    pub task: String,
    /// The iterations at which the run was resumed, in order (empty if never).
    pub resumed_at: Vec<u64>,
    /// The files the config names.
    pub inputs: Vec<InputFile>,
    /// The search state after the last completed iteration.
    pub state: SearchState,
    /// One record per completed iteration.
    pub history: Vec<IterationRecord>,
    /// The fully resolved config (paths absolute), as the run's config type serialises it.
    pub config: toml::Table,
}

impl Checkpoint {
    /// A checkpoint for a run of `task` with resolved `config`, at `state`.
    pub fn new<C: Serialize>(
        task: &str,
        config: &C,
        inputs: Vec<InputFile>,
        state: SearchState,
    ) -> anyhow::Result<Self> {
        Ok(Self {
            format: FORMAT,
            kestrel_version: KESTREL_VERSION.to_owned(),
            task: task.to_owned(),
            resumed_at: Vec::new(),
            inputs,
            state,
            history: Vec::new(),
            config: config_table(config)?,
        })
    }

    /// Writes `dir/checkpoint.toml` atomically and synced to disk.
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        self.write_with(dir, true)
    }

    /// Writes `dir/checkpoint.toml` atomically; synced to disk only if `sync` (see
    /// [`run_dir::write_atomic_unsynced`]).
    pub fn write_with(&self, dir: &Path, sync: bool) -> anyhow::Result<()> {
        let path = dir.join(CHECKPOINT);
        let text = toml::to_string(self)
            .map_err(|e| anyhow::anyhow!("cannot serialise the checkpoint: {e}"))?;
        let written = if sync {
            run_dir::write_atomic(&path, text.as_bytes())
        } else {
            run_dir::write_atomic_unsynced(&path, text.as_bytes())
        };
        written.map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))
    }

    /// Reads `dir/checkpoint.toml` of a `task` run; a missing, malformed or foreign
    /// checkpoint is an input error naming the file.
    pub fn read(dir: &Path, task: &str) -> Result<Self, InputError> {
        let path = dir.join(CHECKPOINT);
        let file = path.display();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| InputError::new(format!("{file}: cannot read the checkpoint: {e}")))?;
        // Check the version before the layout, so an old checkpoint gets the real reason.
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            InputError::new(format!("{file}: not a kestrel checkpoint: {}", e.message()))
        })?;
        let format = table.get("format").and_then(toml::Value::as_integer);
        if format != Some(i64::from(FORMAT)) {
            return Err(InputError::new(format!(
                "{file}: checkpoint format {} cannot be read by this kestrel (format {FORMAT})",
                format.map_or("unknown".to_owned(), |f| f.to_string())
            )));
        }
        let checkpoint: Checkpoint = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| {
                let key = e.path().to_string();
                InputError::new(format!(
                    "{file}: key `{key}`: {} (the checkpoint is damaged)",
                    e.into_inner()
                ))
            })?;
        if checkpoint.kestrel_version != KESTREL_VERSION {
            return Err(InputError::new(format!(
                "{file}: written by kestrel {} but this is kestrel {KESTREL_VERSION}; a resumed \
                 run would not continue the same search: resume it with kestrel {}, or start \
                 a new run",
                checkpoint.kestrel_version, checkpoint.kestrel_version
            )));
        }
        if checkpoint.task != task {
            return Err(InputError::new(format!(
                "{file}: a {} run; resume it with `kestrel {} --resume {}`",
                checkpoint.task,
                checkpoint.task,
                dir.display()
            )));
        }
        if checkpoint.history.len() as u64 != checkpoint.state.iteration {
            return Err(InputError::new(format!(
                "{file}: holds {} history records for {} iterations (the checkpoint is damaged)",
                checkpoint.history.len(),
                checkpoint.state.iteration
            )));
        }
        Ok(checkpoint)
    }

    /// Refuses to go on if a file the config names changed since the run started.
    pub fn check_inputs(&self, dir: &Path) -> Result<(), InputError> {
        for input in &self.inputs {
            let now = InputFile::read(&input.key, &input.path).map_err(|e| {
                InputError::new(format!(
                    "{}: key `{}` names {}, which cannot be read now: {e}",
                    dir.join(CHECKPOINT).display(),
                    input.key,
                    input.path.display()
                ))
            })?;
            if now != *input {
                return Err(InputError::new(format!(
                    "{}: changed since the run in {} started (key `{}`: {} bytes, fnv1a64 {}; \
                     now {} bytes, fnv1a64 {}); a resumed run would search a different task: \
                     restore the file or start a new run",
                    input.path.display(),
                    dir.display(),
                    input.key,
                    input.bytes,
                    input.fnv1a64,
                    now.bytes,
                    now.fnv1a64
                )));
            }
        }
        Ok(())
    }

    /// The seconds the run had searched for when this checkpoint was written.
    pub fn seconds(&self) -> f64 {
        self.history.last().map_or(0.0, |r| r.seconds)
    }
}

/// `config` as a TOML table, the form checkpoints store and compare.
pub fn config_table<C: Serialize>(config: &C) -> anyhow::Result<toml::Table> {
    match toml::Value::try_from(config) {
        Ok(toml::Value::Table(t)) => Ok(t),
        Ok(other) => anyhow::bail!("the config serialised to a {}", other.type_str()),
        Err(e) => anyhow::bail!("cannot serialise the config: {e}"),
    }
}

/// The first key whose value differs between `a` and `b`, with both values (`None` where a
/// side lacks the key).
pub fn first_difference(
    a: &toml::Table,
    b: &toml::Table,
) -> Option<(String, Option<toml::Value>, Option<toml::Value>)> {
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    for key in keys {
        match (a.get(key), b.get(key)) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                if let Some((sub, va, vb)) = first_difference(x, y) {
                    return Some((format!("{key}.{sub}"), va, vb));
                }
            }
            (va, vb) if va != vb => return Some((key.clone(), va.cloned(), vb.cloned())),
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use kestrel_optim::{AdamState, BestIterate, RolloutCounts};

    fn sample() -> Checkpoint {
        let state = SearchState {
            theta: vec![0.1 + 0.2, -1e-300, 1e300, f64::MIN_POSITIVE / 3.0],
            adam: AdamState {
                m: vec![1.0 / 3.0],
                v: vec![2.0f64.sqrt()],
                t: 7,
            },
            iteration: 1,
            counts: RolloutCounts {
                rollouts: 50,
                terminated: 3,
                diverged: 1,
                steps: 4000,
            },
            step_scale: 0.1 + 0.7,
            objective: Some(-1.0 / 3.0),
            best: Some(BestIterate {
                theta: vec![1.0 / 7.0, 0.0, -2.0, 5e-310],
                iteration: 0,
                objective: -2.0f64.sqrt(),
            }),
        };
        let mut config = toml::Table::new();
        config.insert("task".into(), "hover".into());
        let mut c = Checkpoint {
            format: FORMAT,
            kestrel_version: KESTREL_VERSION.into(),
            task: "hover".into(),
            resumed_at: vec![1],
            inputs: Vec::new(),
            state,
            history: Vec::new(),
            config,
        };
        c.history.push(IterationRecord {
            iteration: 0,
            objective: f64::NAN,
            gradient_norm: 0.7,
            step_norm: 0.2,
            rollouts: 50,
            seconds: 0.123456789,
            terminated: 3,
            diverged: 1,
            halvings: 2,
            step_scale: 0.25,
        });
        c
    }

    #[test]
    fn round_trips_every_bit() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let c = sample();
        c.write(dir).unwrap();
        let back = Checkpoint::read(dir, "hover").unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.state.theta), bits(&c.state.theta));
        assert_eq!(back.state.adam, c.state.adam);
        assert!(back.history[0].objective.is_nan());
        assert_eq!(back.history[0].seconds, c.history[0].seconds);
        assert_eq!(back.state.counts, c.state.counts);
        // What a resumed search needs besides theta: its step scale, theta's known score,
        // and the best iterate, to the bit.
        assert_eq!(
            back.state.step_scale.to_bits(),
            c.state.step_scale.to_bits()
        );
        assert_eq!(back.state.objective, c.state.objective);
        assert_eq!(back.state.best, c.state.best);
        assert_eq!(back.history[0].halvings, 2);
        assert_eq!(back.history[0].step_scale, 0.25);
        let err = Checkpoint::read(dir, "gait").unwrap_err();
        assert!(err.message().contains("kestrel hover --resume"), "{err}");
    }

    #[test]
    fn damaged_checkpoints_are_input_errors() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join(CHECKPOINT);
        assert!(Checkpoint::read(dir, "hover").is_err());
        std::fs::write(&path, "format = 1\ntask = [").unwrap();
        assert!(Checkpoint::read(dir, "hover").is_err());
        std::fs::write(&path, "format = 99\n").unwrap();
        let err = Checkpoint::read(dir, "hover").unwrap_err();
        assert!(err.message().contains("format 99"), "{err}");
        let mut c = sample();
        c.history.clear();
        c.write(dir).unwrap();
        let err = Checkpoint::read(dir, "hover").unwrap_err();
        assert!(err.message().contains("damaged"), "{err}");
    }

    #[test]
    fn differences_are_named_by_dotted_key() {
        let a: toml::Table = "x = 1\n[search]\neps = 0.05\nseed = 1\n".parse().unwrap();
        let b: toml::Table = "x = 1\n[search]\neps = 0.1\nseed = 1\n".parse().unwrap();
        let (key, va, vb) = first_difference(&a, &b).unwrap();
        assert_eq!(key, "search.eps");
        assert_eq!(va, Some(toml::Value::Float(0.05)));
        assert_eq!(vb, Some(toml::Value::Float(0.1)));
        assert_eq!(first_difference(&a, &a), None);
        let c: toml::Table = "x = 1\n".parse().unwrap();
        assert_eq!(first_difference(&a, &c).unwrap().0, "search");
    }

    #[test]
    fn fnv_matches_the_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
