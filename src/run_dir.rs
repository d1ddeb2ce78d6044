//! The run directory a search writes: config.toml and checkpoint.toml from the start,
//! history.csv after every iteration, then params.toml, curve.svg, trajectory.csv and, last,
//! summary.json.
//!
//! Every file is written to a temporary name and renamed into place, so a reader (or a run
//! killed mid-write) never sees half a file. summary.json is written last: its presence
//! marks a completed run, which a new run refuses to overwrite unless forced. A directory
//! with checkpoint.toml and no summary.json holds an unfinished run, resumable with
//! `--resume`; a new run refuses it too unless forced.

use std::io::Write;
use std::path::{Path, PathBuf};

use kestrel_optim::IterationRecord;
use kestrel_tasks::NamedParams;
use serde::Serialize;

use crate::error::InputError;

/// The files of a run directory.
pub const SUMMARY: &str = "summary.json";
/// See [`SUMMARY`].
pub const HISTORY: &str = "history.csv";
/// See [`SUMMARY`].
pub const PARAMS: &str = "params.toml";
/// See [`SUMMARY`].
pub const CURVE: &str = "curve.svg";
/// See [`SUMMARY`].
pub const TRAJECTORY: &str = "trajectory.csv";
/// The resolved config the run uses, written when it starts.
pub const CONFIG: &str = "config.toml";
/// The resumable state, rewritten after every iteration (see [`crate::checkpoint`]).
pub const CHECKPOINT: &str = "checkpoint.toml";

/// The hover run's plot of its held-out episode.
pub const FLIGHT_PLOT: &str = "flight.svg";
/// The gait run's plot of its held-out episode.
pub const GAIT_PLOT: &str = "gait.svg";
/// The page `kestrel replay` writes into a run directory by default.
pub const REPLAY: &str = "replay.html";

/// Every file a run writes, and the replay page made from it. `--force` removes these (and
/// their temporary names) and nothing else: a run directory may hold the user's own files,
/// but a plot or replay left from the previous run would pass for the new run's.
pub const RUN_FILES: [&str; 10] = [
    SUMMARY,
    CHECKPOINT,
    HISTORY,
    PARAMS,
    CURVE,
    TRAJECTORY,
    CONFIG,
    FLIGHT_PLOT,
    GAIT_PLOT,
    REPLAY,
];

/// The temporary name [`write_atomic`] writes `path` under before renaming it.
pub fn temporary_name(path: &Path) -> PathBuf {
    path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ))
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory, then rename).
///
/// The data is synced before the rename, so that after a crash of the whole machine the
/// name never points at an empty file; a killed process needs only the rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_renamed(path, bytes, true)
}

/// [`write_atomic`] without the sync: as safe against a killed process (the kernel keeps
/// the written data), not against the machine losing power. For files rewritten every
/// iteration, where a sync each time costs more than the iteration on slow disks (15 ms per
/// sync measured on a VM disk).
pub fn write_atomic_unsynced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_renamed(path, bytes, false)
}

fn write_renamed(path: &Path, bytes: &[u8], sync: bool) -> std::io::Result<()> {
    let tmp = temporary_name(path);
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        if sync {
            f.sync_all()?;
        }
    }
    std::fs::rename(&tmp, path)
}

/// The default run directory: `runs/<task>-<UTC time>`.
pub fn default_dir(task: &str) -> PathBuf {
    let stamp = humantime::format_rfc3339_seconds(std::time::SystemTime::now())
        .to_string()
        .replace([':', '-'], "");
    PathBuf::from("runs").join(format!("{task}-{stamp}"))
}

/// What a directory holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirState {
    /// No run: absent, empty, or only other files.
    Empty,
    /// An unfinished run: a checkpoint and no summary.
    Unfinished,
    /// A completed run: summary.json.
    Completed,
}

/// What `dir` holds.
pub fn state(dir: &Path) -> DirState {
    if dir.join(SUMMARY).exists() {
        DirState::Completed
    } else if dir.join(CHECKPOINT).exists() {
        DirState::Unfinished
    } else {
        DirState::Empty
    }
}

/// Creates `dir` for a new run. A directory holding a completed or an unfinished run is
/// refused unless `force`, which removes that run's files first (summary.json first of all,
/// so the directory never looks complete while the new run writes into it).
pub fn prepare(dir: &Path, force: bool) -> Result<(), InputError> {
    let shown = dir.display();
    match (state(dir), force) {
        (DirState::Completed, false) => {
            return Err(InputError::new(format!(
                "{shown}: holds a completed run ({SUMMARY} exists); choose another --out or \
                 pass --force to overwrite it"
            )));
        }
        (DirState::Unfinished, false) => {
            return Err(InputError::new(format!(
                "{shown}: holds an unfinished run ({CHECKPOINT} exists, {SUMMARY} does not); \
                 continue it with `--resume {shown}`, choose another --out, or pass --force to \
                 start over"
            )));
        }
        (DirState::Empty, _) => {}
        (_, true) => {
            for name in RUN_FILES {
                for path in [dir.join(name), temporary_name(&dir.join(name))] {
                    match std::fs::remove_file(&path) {
                        Ok(()) => {}
                        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                        Err(e) => {
                            return Err(InputError::new(format!(
                                "{}: cannot remove the previous run's file: {e}",
                                path.display()
                            )));
                        }
                    }
                }
            }
        }
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| InputError::new(format!("{shown}: cannot create run directory: {e}")))
}

/// history.csv's text for `records`.
pub fn history_csv(records: &[IterationRecord]) -> String {
    let mut out = String::from(
        "iteration,objective,gradient_norm,step_norm,rollouts,seconds,terminated,diverged,\
         halvings,step_scale\n",
    );
    for r in records {
        out.push_str(&format!(
            "{},{},{},{},{},{:.3},{},{},{},{}\n",
            r.iteration,
            r.objective,
            r.gradient_norm,
            r.step_norm,
            r.rollouts,
            r.seconds,
            r.terminated,
            r.diverged,
            r.halvings,
            r.step_scale
        ));
    }
    out
}

/// CSV text for serialisable rows (header from the field names).
pub fn rows_csv<T: Serialize>(rows: &[T]) -> std::io::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.serialize(row).map_err(std::io::Error::other)?;
    }
    w.into_inner()
        .map_err(|e| std::io::Error::other(e.to_string()))
}

/// A parameter that cannot be written to params.toml.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("parameter `{name}` is {value}, not a finite number; params.toml is not written")]
pub struct NonFiniteParam {
    /// The parameter.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
}

/// params.toml's text: the task and its named parameters.
///
/// A non-finite parameter is refused (the error names it): such a file could not be read
/// back by `kestrel eval`, and a search that produced one has failed.
pub fn params_toml(task: &str, params: NamedParams) -> Result<String, NonFiniteParam> {
    if let Some((name, value)) = params.pairs().find(|(_, v)| !v.is_finite()) {
        return Err(NonFiniteParam { name, value });
    }
    let mut out = format!(
        "# kestrel {task} parameters, loadable with\n\
         #   kestrel eval --config CONFIG --params THIS_FILE\n\
         task = \"{task}\"\n\n[params]\n"
    );
    for (name, value) in params.pairs() {
        // Rust prints the shortest decimal that reads back as the same f64, so the file
        // round-trips exactly and is byte-identical for identical parameters.
        // Very large or small values in exponent form: TOML's plain form of 1e300 has 300
        // digits. Both forms are the shortest that read back as the same f64.
        let magnitude = value.abs();
        let text = if magnitude >= 1e16 || (magnitude != 0.0 && magnitude < 1e-5) {
            format!("{value:e}")
        } else {
            toml::Value::Float(value).to_string()
        };
        out.push_str(&format!("{name} = {text}\n"));
    }
    Ok(out)
}

/// Reads a params.toml for `task` with parameters `names`, in that order.
pub fn read_params(path: &Path, task: &str, names: &[&str]) -> Result<Vec<f64>, InputError> {
    let file = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::new(format!("{file}: cannot read parameters: {e}")))?;
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        InputError::new(format!("{file}: invalid TOML: {}", e.message()))
    })?;
    match table.get("task").and_then(|t| t.as_str()) {
        Some(t) if t == task => {}
        other => {
            return Err(InputError::new(format!(
                "{file}: key `task` is {other:?}, expected \"{task}\""
            )));
        }
    }
    let params = table
        .get("params")
        .and_then(|p| p.as_table())
        .ok_or_else(|| InputError::new(format!("{file}: missing table [params]")))?;
    if let Some(unknown) = params.keys().find(|k| !names.contains(&k.as_str())) {
        return Err(InputError::new(format!(
            "{file}: key `params.{unknown}` is not a parameter of this {task} config \
             (expected {names:?}); read parameters with a config of the kind that wrote them, \
             such as that run's config.toml"
        )));
    }
    names
        .iter()
        .map(|name| {
            let value = params
                .get(*name)
                .ok_or_else(|| InputError::new(format!("{file}: missing key `params.{name}`")))?;
            let v = value
                .as_float()
                .or_else(|| value.as_integer().map(|i| i as f64))
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    InputError::new(format!(
                        "{file}: key `params.{name}` must be a finite number (got {value})"
                    ))
                })?;
            Ok(v)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_round_trip_exactly() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join("params.toml");
        let params = NamedParams {
            names: &["a", "b", "c", "d"],
            values: &[0.1 + 0.2, -1e-17, 3.0, 1e300],
        };
        write_atomic(&path, params_toml("hover", params).unwrap().as_bytes()).unwrap();
        let back = read_params(&path, "hover", &["a", "b", "c", "d"]).unwrap();
        assert_eq!(back, vec![0.1 + 0.2, -1e-17, 3.0, 1e300]);
        let err = read_params(&path, "gait", &["a", "b", "c", "d"]).unwrap_err();
        assert!(err.message().contains("task"), "{err}");
        let err = read_params(&path, "hover", &["a", "b", "c"]).unwrap_err();
        assert!(err.message().contains("params.d"), "{err}");
        let nan = NamedParams {
            names: &["a"],
            values: &[f64::NAN],
        };
        assert!(params_toml("hover", nan).is_err());
    }

    #[test]
    fn force_clears_only_run_files() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        std::fs::write(dir.join(CHECKPOINT), "x").unwrap();
        std::fs::write(dir.join(GAIT_PLOT), "<svg/>").unwrap();
        std::fs::write(dir.join(REPLAY), "<html/>").unwrap();
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        assert_eq!(state(dir), DirState::Unfinished);
        let err = prepare(dir, false).unwrap_err();
        assert!(err.message().contains("--resume"), "{err}");
        std::fs::write(dir.join(SUMMARY), "{}").unwrap();
        assert_eq!(state(dir), DirState::Completed);
        assert!(
            prepare(dir, false)
                .unwrap_err()
                .message()
                .contains("--force")
        );
        prepare(dir, true).unwrap();
        assert_eq!(state(dir), DirState::Empty);
        assert!(!dir.join(GAIT_PLOT).exists() && !dir.join(REPLAY).exists());
        assert!(dir.join("notes.txt").exists());
    }
}
