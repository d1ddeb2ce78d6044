//! `kestrel gradient` as a user runs it: the real binary on a study shrunk with `--set`.

use crate::common::{kestrel, stderr};

use std::process::Output;

/// A study of seconds: 5 s episodes, two budgets, two repetitions, one eps.
const SMALL: [&str; 22] = [
    "--set",
    "env.episode_steps=50",
    "--set",
    r#"gradient.estimators=["central", "regression", "lr-action", "lr-parameter"]"#,
    "--set",
    r#"gradient.seedings=["fixed", "independent"]"#,
    "--set",
    "gradient.min_rollouts=24",
    "--set",
    "gradient.max_rollouts=48",
    "--set",
    "gradient.budgets=2",
    "--set",
    "gradient.repetitions=2",
    "--set",
    "gradient.eps_grid=[0.05]",
    "--set",
    "gradient.action_sigmas=[0.05]",
    "--set",
    "gradient.perturbations=12",
    "--set",
    "gradient.reference_episodes=8",
];

fn small_study(out: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "gradient",
        "--config",
        "configs/gradient.toml",
        "--out",
        out,
        "--threads",
        "2",
    ];
    args.extend(SMALL);
    args.extend(extra);
    kestrel(&args)
}

#[test]
fn json_report_has_the_documented_shape_and_the_files_are_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("gradient");
    let out = dir.to_str().unwrap();
    let o = small_study(out, &["--json", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let keys: Vec<&String> = report.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["reference", "rows", "fits"]);

    let reference = &report["reference"];
    assert_eq!(reference["estimator"], "central");
    assert_eq!(reference["seeding"], "fixed");
    assert_eq!(reference["episodes"], 8);
    assert_eq!(reference["eps"], 0.01);
    assert_eq!(reference["gradient"].as_array().unwrap().len(), 12);

    let rows = report["rows"].as_array().unwrap();
    // 4 estimators x 2 seedings x 2 budgets (lr-parameter's 12 pairs need 24 rollouts per
    // scenario, so both budgets give it 1 and 2 scenarios).
    assert_eq!(rows.len(), 16, "{rows:#?}");
    for row in rows {
        for key in ["estimator", "seeding", "n", "eps", "rmse", "cosine"] {
            assert!(!row[key].is_null(), "row lacks {key}: {row}");
        }
        assert!(row["rmse"].as_f64().unwrap() > 0.0);
        let cosine = row["cosine"].as_f64().unwrap();
        assert!((-1.0..=1.0).contains(&cosine), "{row}");
    }
    let estimators: Vec<&str> = rows
        .iter()
        .map(|r| r["estimator"].as_str().unwrap())
        .collect();
    for name in ["central", "regression", "lr-action", "lr-parameter"] {
        assert!(estimators.contains(&name), "{name} missing");
    }
    let fits = report["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 8);
    for fit in fits {
        for key in ["estimator", "seeding", "slope"] {
            assert!(!fit[key].is_null(), "fit lacks {key}: {fit}");
        }
    }

    let svg = std::fs::read_to_string(dir.join("study.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("central / fixed"));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap()).unwrap();
    assert_eq!(file["rows"], report["rows"]);
    assert_eq!(file["theta"]["elevator_pitch"], -0.3952);

    // Without --json: the table, on stdout.
    let o = small_study(out, &["--quiet"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a completed study is not overwritten"
    );
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = small_study(out, &["--quiet", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("reference: central differences, fixed seeding"));
    assert!(table.contains("lr-parameter"));
}

#[test]
fn bad_input_exits_2_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("gradient-bad");
    let out = dir.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--set", "gradient.bogus=1"], "bogus"),
        (&["--set", "gradient.repetitions=1"], "gradient.repetitions"),
        (
            &["--set", r#"gradient.estimators=["kohl-stone"]"#],
            "gradient.estimators",
        ),
        (&["--set", "theta.not_a_gain=1.0"], "theta.not_a_gain"),
        (&["--set", "env.substeps=0"], "env.substeps"),
    ];
    for (extra, key) in cases {
        let o = small_study(out, extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(key), "{extra:?}: {}", stderr(&o));
        assert!(!dir.join("study.json").exists());
    }
    // A hover config is not a study config.
    let o = kestrel(&["gradient", "--config", "configs/hover.toml", "--out", out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("task"), "{}", stderr(&o));
}
