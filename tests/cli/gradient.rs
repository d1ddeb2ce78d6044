//! `kestrel gradient` as a user runs it: the real binary on a study shrunk with `--set`.

use crate::common::{kestrel, stderr};

use std::process::Output;

/// A study of seconds: 5 s episodes, two budgets, two repetitions, one eps.
const SMALL: [&str; 24] = [
    "--set",
    "env.episode_steps=50",
    "--set",
    r#"gradient.estimators=["central", "regression", "lr-action", "lr-parameter", "analytic"]"#,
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
    // Fixed, so that the analytic rows do not follow the machine's load.
    "--set",
    "gradient.analytic_cost=6.5",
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

/// The hover has an exact gradient: the study's reference is analytic, and the old
/// finite-difference one stands beside it on the same scenarios.
fn assert_analytic_reference(report: &serde_json::Value) {
    let reference = &report["reference"];
    assert_eq!(reference["estimator"], "analytic");
    assert_eq!(reference["seeding"], "fixed");
    assert_eq!(reference["episodes"], 8);
    assert_eq!(reference["gradient"].as_array().unwrap().len(), 12);
    let fd = &report["finite_difference_reference"];
    assert_eq!(fd["estimator"], "central");
    assert_eq!(
        (fd["episodes"].as_u64(), fd["eps"].as_f64()),
        (Some(8), Some(0.01))
    );
    assert_eq!(fd["rollouts"], 8 * 24);
    for key in ["cosine", "relative_error", "difference"] {
        assert!(report["reference_agreement"][key].is_number(), "{key}");
    }
    assert_eq!(report["analytic_cost"]["rollout_equivalents"], 6.5);
    assert_eq!(report["skipped"], serde_json::json!([]));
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
    assert_eq!(
        keys,
        [
            "reference",
            "rows",
            "fits",
            "finite_difference_reference",
            "reference_agreement",
            "analytic_cost",
            "analytic_vs_central",
            "skipped"
        ]
    );

    assert_analytic_reference(&report);

    let rows = report["rows"].as_array().unwrap();
    // 5 estimators x 2 seedings x 2 budgets (lr-parameter's 12 pairs need 24 rollouts per
    // scenario, so both budgets give it 1 and 2 scenarios; analytic's 24 and 48 rollouts
    // are 4 and 7 gradients at 6.5 rollouts each).
    assert_eq!(rows.len(), 20, "{rows:#?}");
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
    for name in [
        "central",
        "regression",
        "lr-action",
        "lr-parameter",
        "analytic",
    ] {
        assert!(estimators.contains(&name), "{name} missing");
    }
    let analytic: Vec<(u64, u64)> = rows
        .iter()
        .filter(|r| r["estimator"] == "analytic")
        .map(|r| (r["n"].as_u64().unwrap(), r["episodes"].as_u64().unwrap()))
        .collect();
    assert_eq!(analytic, [(26, 4), (46, 7), (26, 4), (46, 7)]);
    assert_eq!(report["analytic_vs_central"].as_array().unwrap().len(), 4);
    let fits = report["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 10);
    for fit in fits {
        for key in ["estimator", "seeding", "slope"] {
            assert!(!fit[key].is_null(), "fit lacks {key}: {fit}");
        }
    }

    let svg = std::fs::read_to_string(dir.join("study.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("central / fixed"));
    assert!(svg.contains("analytic / fixed"));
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
    assert!(table.contains("reference: analytic gradient, fixed seeding"));
    assert!(table.contains("finite-difference reference: central differences"));
    assert!(table.contains("analytic vs central at equal budget"));
    assert!(table.contains("lr-parameter"));
}

/// The study's JSON report of `extra` on the small study, run with `--json --quiet`.
fn study_json(name: &str, extra: &[&str]) -> serde_json::Value {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join(name);
    let mut args = vec!["--json", "--quiet"];
    args.extend(extra);
    let o = small_study(dir.to_str().unwrap(), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("stdout is JSON")
}

fn analytic_vs_central(report: &serde_json::Value) -> Vec<(f64, f64)> {
    report["analytic_vs_central"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["analytic_rmse"].as_f64().unwrap(),
                r["central_rmse"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn gradient_norm(report: &serde_json::Value) -> f64 {
    let g = report["reference"]["scaled_gradient"].as_array().unwrap();
    g.iter()
        .map(|v| v.as_f64().unwrap().powi(2))
        .sum::<f64>()
        .sqrt()
}

const ANALYTIC_AND_CENTRAL: [&str; 6] = [
    "--set",
    r#"gradient.estimators=["central", "analytic"]"#,
    "--set",
    "gradient.repetitions=3",
    "--set",
    "gradient.reference_episodes=64",
];

#[test]
fn in_the_gusts_analytic_beats_central_at_equal_budget_and_the_references_agree() {
    let report = study_json("gradient-analytic", &ANALYTIC_AND_CENTRAL);
    // Both estimators average the same kind of scenarios; at 6.5 rollouts a gradient the
    // analytic one averages 3.7 times as many of them as central's 24 rollouts a
    // scenario, and has no truncation error.
    let pairs = analytic_vs_central(&report);
    assert_eq!(pairs.len(), 4, "{report:#}");
    for (analytic, central) in pairs {
        assert!(
            analytic < central,
            "analytic {analytic} vs central {central}"
        );
    }
    // Central differences of eps 0.01 on the reference's 64 scenarios are the analytic
    // gradient to their truncation and rounding.
    let agreement = &report["reference_agreement"];
    assert!(
        agreement["cosine"].as_f64().unwrap() > 0.9999,
        "{agreement}"
    );
    assert!(
        agreement["relative_error"].as_f64().unwrap() < 1e-2,
        "{agreement}"
    );
    // The measured cost, whatever the load: below central differences' 24.
    let measured = report["analytic_cost"]["measured_rollout_equivalents"]
        .as_f64()
        .unwrap();
    assert!((1.0..24.0).contains(&measured), "{measured}");
}

#[test]
fn without_gusts_analytic_is_the_reference_to_rounding_and_central_is_not() {
    // Without gusts or wind every scenario flies the same episode: the analytic estimate is
    // the reference itself, and central differences keep their truncation error.
    let mut extra = ANALYTIC_AND_CENTRAL.to_vec();
    extra.extend(["--set", "env.gusts.scale=0.0"]);
    let report = study_json("gradient-calm", &extra);
    let g = gradient_norm(&report);
    assert!(g > 0.0);
    for (analytic, central) in analytic_vs_central(&report) {
        assert!(analytic <= 1e-9 * g, "analytic {analytic} vs |g| {g}");
        assert!(
            central >= 1e3 * analytic.max(1e-12 * g),
            "central {central}"
        );
    }
}

#[test]
fn bad_input_exits_2_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("gradient-bad");
    let out = dir.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (
            &["--set", "gradient.analytic_cost=0"],
            "gradient.analytic_cost",
        ),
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
