//! A hover run is a pure function of its config: for every estimator, a repeated run and a
//! run on another thread count write byte-identical params.toml and history (less the
//! wall-clock column), and the same summary numbers.

use crate::common::{kestrel, stderr, summary};

use std::path::Path;

/// A short hover run of `method` on `threads` threads into `out`.
fn run(method: &str, threads: u16, out: &Path, config: &str) {
    let method = format!("search.method=\"{method}\"");
    let threads = threads.to_string();
    let o = kestrel(&[
        "hover",
        "--config",
        config,
        "--out",
        out.to_str().unwrap(),
        "--set",
        &method,
        "--set",
        "search.iterations=6",
        "--set",
        "search.episodes=3",
        // `common` seeding: fresh scenarios every iteration, so the iteration's seeds matter.
        "--set",
        "search.seeding=\"common\"",
        "--set",
        "env.episode_steps=200",
        "--set",
        "eval.episodes=3",
        "--threads",
        &threads,
        "--quiet",
    ]);
    assert!(
        o.status.success(),
        "{method} on {threads} threads: {}",
        stderr(&o)
    );
}

/// What must be identical between two runs of one config.
fn fingerprint(dir: &Path) -> (Vec<u8>, Vec<String>, Vec<String>) {
    let params = std::fs::read(dir.join("params.toml")).unwrap();
    let history = std::fs::read_to_string(dir.join("history.csv"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut c: Vec<&str> = l.split(',').collect();
            c.remove(5); // seconds
            c.join(",")
        })
        .collect();
    let s = summary(dir);
    let numbers = ["rollouts", "failed_rollouts", "initial", "final", "eval"]
        .iter()
        .map(|k| s[k].to_string())
        .collect();
    (params, history, numbers)
}

fn check(method: &str, config: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dirs = [(1u16, "one"), (2, "two"), (2, "two-again")]
        .map(|(threads, name)| (threads, tmp.path().join(name)));
    for (threads, dir) in &dirs {
        run(method, *threads, dir, config);
    }
    let one = fingerprint(&dirs[0].1);
    let two = fingerprint(&dirs[1].1);
    let again = fingerprint(&dirs[2].1);
    assert_eq!(one, two, "{method}: 1 vs 2 threads");
    assert_eq!(two, again, "{method}: repeated run");
    assert_eq!(one.1.len(), 7, "{method}: 6 history rows");
    // The search moved: comparing two untouched initial vectors would prove nothing.
    let s = summary(&dirs[0].1);
    assert_ne!(
        s["initial"]["params"], s["final"]["params"],
        "{method}: no step taken"
    );
}

#[test]
fn forward_differences_are_deterministic() {
    check("forward", "configs/hover.toml");
}

#[test]
fn central_differences_are_deterministic() {
    check("central", "configs/hover.toml");
}

#[test]
fn regression_is_deterministic() {
    check("regression", "configs/hover.toml");
}

#[test]
fn parameter_space_likelihood_ratio_is_deterministic() {
    check("lr-parameter", "configs/hover.toml");
}

#[test]
fn kohl_stone_is_deterministic() {
    check("kohl-stone", "configs/hover.toml");
}

/// `lr-action` needs the exploring hover objective; it runs here once its config exists.
#[test]
fn action_space_likelihood_ratio_is_deterministic() {
    let config = "configs/hover-lr-action.toml";
    if !Path::new(env!("CARGO_MANIFEST_DIR")).join(config).exists() {
        eprintln!("skipped: {config} does not exist yet (hover does not explore)");
        return;
    }
    check("lr-action", config);
}
