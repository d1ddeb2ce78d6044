//! A gait run is a pure function of its config: for every estimator the gait task takes, a
//! run on 1 thread and one on 2 write byte-identical params.toml and the same summary numbers.

use crate::common::{kestrel, stderr, summary};

use std::path::{Path, PathBuf};

fn run(method: &str, threads: u16, out: &Path) {
    let method_key = format!("search.method=\"{method}\"");
    let threads_arg = threads.to_string();
    let o = kestrel(&[
        "gait",
        "--config",
        "configs/gait.toml",
        "--out",
        out.to_str().unwrap(),
        "--set",
        &method_key,
        "--set",
        "search.seeding=\"common\"",
        "--set",
        "search.iterations=2",
        "--set",
        "search.episodes=1",
        "--set",
        "search.perturbations=12",
        "--set",
        "env.episode_s=1.0",
        "--set",
        "eval.episodes=2",
        "--set",
        "eval.robustness_episodes=0",
        "--threads",
        &threads_arg,
        "--quiet",
    ]);
    assert!(
        o.status.success(),
        "{method} on {threads} threads: {}",
        stderr(&o)
    );
}

fn summary_numbers(dir: &Path) -> Vec<String> {
    let s = summary(dir);
    ["rollouts", "failed_rollouts", "initial", "final", "eval"]
        .iter()
        .map(|k| s[k].to_string())
        .collect()
}

#[test]
fn gait_runs_are_bit_identical_on_one_and_two_threads_for_every_estimator() {
    for method in [
        "kohl-stone",
        "central",
        "forward",
        "regression",
        "lr-parameter",
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let dirs: Vec<PathBuf> = [1u16, 2]
            .iter()
            .map(|t| {
                let d = tmp.path().join(format!("{t}-threads"));
                run(method, *t, &d);
                d
            })
            .collect();
        assert_eq!(
            std::fs::read(dirs[0].join("params.toml")).unwrap(),
            std::fs::read(dirs[1].join("params.toml")).unwrap(),
            "{method}: params.toml differs between 1 and 2 threads"
        );
        assert_eq!(
            summary_numbers(&dirs[0]),
            summary_numbers(&dirs[1]),
            "{method}"
        );
    }
}
