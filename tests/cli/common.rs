//! Helpers the CLI integration tests share: run the real binary and read what a run wrote.
//! (Each test writes into a `tempfile::tempdir()` of its own: see `main.rs`.)

use std::path::Path;
use std::process::{Command, Output};

/// A `Command` for the kestrel binary, set to run from the workspace root, for tests that
/// need more than [`kestrel`] gives: a spawned child to signal or kill, piped streams.
pub fn kestrel_command() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_kestrel"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Runs the kestrel binary with `args` from the workspace root.
pub fn kestrel(args: &[&str]) -> Output {
    kestrel_command()
        .args(args)
        .output()
        .expect("the kestrel binary runs")
}

/// The command's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A run directory's summary.json.
pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// A gait run of `configs/gait.toml` in `dir` cut as short as the command allows (one
/// iteration of two policies, one held-out episode of `episode_s`, no robustness sweep), with
/// `overrides` (`KEY=VALUE`, replacing the short run's setting of the same key) on top.
pub fn short_gait_run(dir: &Path, episode_s: f64, overrides: &[&str]) -> Output {
    let episode = format!("env.episode_s={episode_s:?}");
    let mut settings: Vec<&str> = vec![
        "search.iterations=1",
        "search.episodes=1",
        "search.perturbations=2",
        &episode,
        "eval.episodes=1",
        "eval.robustness_episodes=0",
    ];
    let key = |s: &str| s.split('=').next().unwrap_or_default().to_owned();
    for o in overrides {
        settings.retain(|s| key(s) != key(o));
        settings.push(o);
    }
    let out = dir.to_str().expect("a UTF-8 temporary path");
    let mut args = vec![
        "gait",
        "--config",
        "configs/gait.toml",
        "--out",
        out,
        "--quiet",
    ];
    for s in &settings {
        args.extend(["--set", s]);
    }
    kestrel(&args)
}
