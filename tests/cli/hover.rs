//! `kestrel hover` and `kestrel eval` as a user runs them: the real binary, real files.

use crate::common::{kestrel, stderr, summary};

use std::path::Path;
use std::process::Output;

/// A short search: enough to exercise everything, quick enough for CI.
const SHORT: [&str; 6] = [
    "--set",
    "search.iterations=6",
    "--set",
    "search.episodes=3",
    "--set",
    "eval.episodes=4",
];

fn short_hover(out: &Path, threads: &str) -> Output {
    let out = out.to_str().unwrap();
    let mut args = vec!["hover", "--config", "configs/hover.toml", "--out", out];
    args.extend(SHORT);
    args.extend(["--threads", threads, "--quiet"]);
    kestrel(&args)
}

#[test]
fn hover_writes_the_run_directory_and_eval_reproduces_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let o = short_hover(&dir, "2");
    assert!(o.status.success(), "{}", stderr(&o));
    for file in [
        "summary.json",
        "history.csv",
        "params.toml",
        "curve.svg",
        "trajectory.csv",
    ] {
        let len = std::fs::metadata(dir.join(file))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 0, "{file} missing or empty");
    }
    let s = summary(&dir);
    assert_eq!(s["task"], "hover");
    assert_eq!(s["iterations"], 6);
    let eval = &s["eval"];
    for key in [
        "objective",
        "initial_objective",
        "episodes",
        "rms_position_m",
        "initial_rms_position_m",
        "crashes",
        "initial_crashes",
    ] {
        assert!(!eval[key].is_null(), "eval.{key} missing: {eval}");
    }
    assert_eq!(eval["episodes"], 4);
    // Six iterations already beat the weak baseline on unseen scenarios.
    let (after, before) = (
        eval["objective"].as_f64().unwrap(),
        eval["initial_objective"].as_f64().unwrap(),
    );
    assert!(after > before, "{after} vs {before}");

    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 6);
    assert!(history.starts_with("iteration,objective,gradient_norm,step_norm,rollouts,seconds"));
    let trajectory = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(trajectory.lines().count(), 1 + 600);
    assert!(
        std::fs::read_to_string(dir.join("curve.svg"))
            .unwrap()
            .contains("<svg")
    );

    // eval on the saved parameters gives exactly the summary's held-out objective.
    let params = dir.join("params.toml");
    let o = kestrel(&[
        "eval",
        "--config",
        "configs/hover.toml",
        "--params",
        params.to_str().unwrap(),
        "--episodes",
        "4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["objective"].as_f64(), eval["objective"].as_f64());
    assert_eq!(e["crashes"], eval["crashes"]);

    // A completed run is never overwritten unless asked.
    let o = short_hover(&dir, "2");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
}

#[test]
fn one_and_two_threads_give_byte_identical_results() {
    let tmp = tempfile::tempdir().unwrap();
    let (one, two) = (tmp.path().join("t1"), tmp.path().join("t2"));
    let a = short_hover(&one, "1");
    let b = short_hover(&two, "2");
    assert!(
        a.status.success() && b.status.success(),
        "{}{}",
        stderr(&a),
        stderr(&b)
    );
    assert_eq!(
        std::fs::read(one.join("params.toml")).unwrap(),
        std::fs::read(two.join("params.toml")).unwrap()
    );
    let (sa, sb) = (summary(&one), summary(&two));
    for block in ["initial", "final", "eval"] {
        assert_eq!(sa[block]["objective"], sb[block]["objective"], "{block}");
    }
    assert_eq!(sa["threads"], 1);
    assert_eq!(sb["threads"], 2);
}

#[test]
fn bad_input_exits_2_naming_file_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bad");
    let out = dir.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--set", "search.epss=0.1"], "search.epss"),
        (&["--set", "search.eps=-1"], "search.eps"),
        (
            &["--set", "search.iterations=\"many\""],
            "search.iterations",
        ),
        (
            &["--set", "env.gusts.ar_coefficient=2"],
            "env.gusts.ar_coefficient",
        ),
        (&["--set", "robot.urdf=no/such.urdf"], "no/such.urdf"),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["hover", "--config", "configs/hover.toml", "--out", out];
        args.extend(extra);
        let o = kestrel(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{extra:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
    // A mistake inside the file is located by line and column.
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("typo.toml");
    std::fs::write(&config, "task = \"hover\"\n[search]\nitertions = 3\n").unwrap();
    let o = kestrel(&["hover", "--config", config.to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    let msg = stderr(&o);
    assert!(
        msg.contains("typo.toml:3:1") && msg.contains("search.itertions"),
        "{msg}"
    );
    assert!(!dir.join("summary.json").exists());
}
