//! `kestrel gait` and `kestrel eval` on a gait as a user runs them: the real binary, real
//! files. Runs are cut short with `--set` (few iterations, short episodes) so the whole file
//! takes well under a minute of rollouts.

use crate::common::{kestrel, stderr, summary};

use std::path::Path;
use std::process::Output;

/// A short search: two iterations of few policies on 2 s episodes, a small evaluation and
/// sweep. Enough to exercise every file and key.
const SHORT: [&str; 16] = [
    "--set",
    "search.iterations=2",
    "--set",
    "search.episodes=1",
    "--set",
    "search.perturbations=4",
    "--set",
    "env.episode_s=2.0",
    "--set",
    "eval.episodes=2",
    "--set",
    "eval.robustness_episodes=1",
    "--set",
    "search.seed=3",
    "--quiet",
    "--force",
];

fn short_gait(out: &Path, threads: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "gait",
        "--config",
        "configs/gait.toml",
        "--out",
        out.to_str().unwrap(),
        "--threads",
        threads,
    ];
    args.extend(SHORT);
    args.extend(extra);
    kestrel(&args)
}

const EVAL_KEYS: [&str; 9] = [
    "objective",
    "initial_objective",
    "episodes",
    "speed_m_s",
    "initial_speed_m_s",
    "falls",
    "initial_falls",
    "robust_min_speed_m_s",
    "robust_falls",
];

#[test]
fn gait_writes_the_run_directory_and_eval_reproduces_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let o = short_gait(&dir, "2", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    for file in [
        "summary.json",
        "history.csv",
        "params.toml",
        "curve.svg",
        "gait.svg",
        "trajectory.csv",
        "config.toml",
    ] {
        let len = std::fs::metadata(dir.join(file))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 0, "{file} missing or empty");
    }
    let s = summary(&dir);
    assert_eq!(s["task"], "gait");
    assert_eq!(s["method"], "kohl-stone");
    assert_eq!(s["iterations"], 2);
    let eval = &s["eval"];
    for key in EVAL_KEYS
        .iter()
        .chain(&["foot_slip_m_s", "max_tilt_deg", "saturation"])
    {
        assert!(!eval[key].is_null(), "eval.{key} missing: {eval}");
    }
    assert_eq!(eval["episodes"], 2);
    assert_eq!(eval["robustness"].as_array().unwrap().len(), 6, "{eval}");
    // The default gait walks forward and does not fall, before and after two iterations.
    assert!(eval["initial_speed_m_s"].as_f64().unwrap() > 0.05, "{eval}");
    assert!(eval["speed_m_s"].as_f64().unwrap() > 0.05, "{eval}");
    assert_eq!(eval["initial_falls"], 0, "{eval}");

    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 2);
    // One row per 10 ms control step of the 2 s evaluation episode.
    let trajectory = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(trajectory.lines().count(), 1 + 200);
    assert!(trajectory.starts_with("time_s,x_m,"), "{trajectory:.80}");

    // eval on the saved parameters gives exactly the summary's held-out objective.
    let params = dir.join("params.toml");
    let o = kestrel(&[
        "eval",
        "--config",
        "configs/gait.toml",
        "--params",
        params.to_str().unwrap(),
        "--set",
        "env.episode_s=2.0",
        "--set",
        "search.seed=3",
        "--episodes",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["task"], "gait");
    assert_eq!(e["objective"].as_f64(), eval["objective"].as_f64(), "{e}");
    assert_eq!(e["speed_m_s"].as_f64(), eval["speed_m_s"].as_f64(), "{e}");
    assert_eq!(e["falls"], eval["falls"]);

    // Gait parameters are refused by a hover eval, and the reverse, with exit 2.
    let o = kestrel(&[
        "eval",
        "--config",
        "configs/hover.toml",
        "--params",
        params.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn one_and_two_threads_give_byte_identical_params() {
    let tmp = tempfile::tempdir().unwrap();
    let (one, two) = (tmp.path().join("t1"), tmp.path().join("t2"));
    let a = short_gait(&one, "1", &[]);
    let b = short_gait(&two, "2", &[]);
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
    for key in EVAL_KEYS {
        assert_eq!(sa["eval"][key], sb["eval"][key], "eval.{key}");
    }
    assert_eq!(sa["final"]["objective"], sb["final"]["objective"]);
}

/// The third-party ERS-7 walks with the default gait scaled to its legs, through the whole
/// command.
#[test]
fn the_ers7_walks_forward_without_falling() {
    let Some(urdf) = kestrel_test_data::file("urdf-corpus/aibo_ers7_dkotfis.urdf") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ers7");
    let set = format!("robot.urdf={}", toml_string(&urdf));
    let o = short_gait(
        &dir,
        "2",
        &[
            "--set",
            &set,
            "--set",
            "env.episode_s=4.0",
            "--set",
            "eval.episodes=3",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&dir);
    assert_eq!(s["robot"], "Aibo", "{s}");
    let eval = &s["eval"];
    assert!(eval["initial_speed_m_s"].as_f64().unwrap() > 0.03, "{eval}");
    assert!(eval["speed_m_s"].as_f64().unwrap() > 0.03, "{eval}");
    assert_eq!(eval["initial_falls"], 0, "{eval}");
    assert_eq!(eval["falls"], 0, "{eval}");
    assert_eq!(eval["robust_falls"], 0, "{eval}");
}

/// A path as a TOML string value (`--set` parses values as TOML).
fn toml_string(p: &Path) -> String {
    toml::Value::String(p.to_str().unwrap().to_owned()).to_string()
}

#[test]
fn bad_gait_input_exits_2_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bad");
    let cases: [(&[&str], &str); 9] = [
        (&["--set", "initial.periodd=0.3"], "initial.periodd"),
        (
            &["--set", "search.final_step_fraction=0"],
            "search.final_step_fraction",
        ),
        (
            &["--set", "search.step_decay_start=1"],
            "search.step_decay_start",
        ),
        (
            &["--set", "policy.target_speed_fraction=-1"],
            "policy.target_speed_fraction",
        ),
        (
            &["--set", "env.servo.velocity_feedforward=1"],
            "env.servo.velocity_feedforward",
        ),
        (
            &["--set", "objective.fall_penalty_m_s=-1"],
            "objective.fall_penalty_m_s",
        ),
        (
            &["--set", "objective.saturation_allowance=2"],
            "objective.saturation_allowance",
        ),
        (&["--set", "env.dt=0"], "env.dt"),
        (&["--set", "robot.urdf=\"no/such.urdf\""], "no/such.urdf"),
    ];
    for (extra, expected) in cases {
        let o = short_gait(&dir, "1", extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{extra:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        assert!(!dir.join("summary.json").exists());
    }
    // A URDF that is not a quadruped (the project's helicopter) is refused as such.
    let helicopter = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/helicopter.urdf");
    let set = format!("robot.urdf={}", toml_string(&helicopter));
    let o = short_gait(&dir, "1", &["--set", &set]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("quadruped"), "{}", stderr(&o));
}

#[test]
fn the_shipped_gait_configs_load_and_resolve_the_same_step() {
    // Both gait configs leave env.dt and control_substeps to the default (the MJCF robot's own
    // step where it writes one): for the Aibo that is 5 ms x 2, 100 Hz control.
    for (config, kind) in [
        ("configs/gait.toml", "max-speed"),
        ("configs/gait-velocity.toml", "velocity"),
    ] {
        let o = kestrel(&["gait", "--config", config, "--print-config"]);
        assert!(o.status.success(), "{config}: {}", stderr(&o));
        let printed = String::from_utf8(o.stdout).unwrap();
        let resolved: toml::Value = toml::from_str(&printed).unwrap();
        assert_eq!(resolved["env"]["dt"].as_float(), Some(0.005), "{config}");
        assert_eq!(resolved["env"]["control_substeps"].as_integer(), Some(2));
        assert_eq!(
            resolved["objective"]["kind"].as_str(),
            Some(kind),
            "{config}"
        );
    }
}
