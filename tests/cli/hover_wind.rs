//! Hover in wind as a user runs it: a fixed-seeding search never ends below its start and
//! reports its best iterate, the held-out evaluation sweeps both competition winds, and the
//! integral class searches, evaluates and replays like the lecture's.

use crate::common::{kestrel, stderr, summary};

use std::path::Path;

/// A short hover search in constant wind into `out`, with `extra` arguments.
fn windy_run(out: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "hover",
        "--config",
        "configs/hover.toml",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "env.wind.kind=\"constant\"",
        "--set",
        "search.iterations=8",
        "--set",
        "search.episodes=3",
        "--set",
        "env.episode_steps=300",
        "--set",
        "eval.episodes=4",
        "--quiet",
    ];
    args.extend(extra);
    let o = kestrel(&args);
    assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    summary(out)
}

/// history.csv's objective column.
fn history_objectives(dir: &Path) -> Vec<f64> {
    std::fs::read_to_string(dir.join("history.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_fixed_seeding_run_ends_with_its_best_iterate_never_below_its_start() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("best");
    for extra in [&[][..], &["--set", "search.backtracks=3"]] {
        let s = windy_run(&dir, &[&["--force"], extra].concat());
        let h = history_objectives(&dir);
        let last = &s["final"];
        let reported = last["objective"].as_f64().unwrap();
        assert_eq!(s["initial"]["objective"].as_f64(), Some(h[0]));
        assert!(reported >= h[0], "{extra:?}: ends below its start");
        assert!(
            h.iter().all(|&v| reported >= v),
            "{extra:?}: {reported} vs {h:?}"
        );
        assert_eq!(last["keep"], "best");
        assert_eq!(last["selection"]["scenarios"], "search");
        assert_eq!(last["selection"]["objective"].as_f64(), Some(reported));
        let at = last["iteration"].as_u64().unwrap();
        if at < 8 {
            assert_eq!(h[at as usize], reported, "the iteration it came from");
        }
        if !extra.is_empty() {
            assert!(h.windows(2).all(|w| w[1] >= w[0]), "monotone: {h:?}");
        }
    }
    // params.toml holds the chosen iterate's parameters, as summary.json's `final` does.
    let s = summary(&dir);
    let params: toml::Table = std::fs::read_to_string(dir.join("params.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let written = params["params"]["aileron_y"].as_float();
    assert_eq!(written, s["final"]["params"]["aileron_y"].as_f64());
}

#[test]
fn the_evaluation_sweeps_both_winds_for_the_initial_and_final_controller() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let s = windy_run(&dir, &["--set", "env.wind.kind=\"none\""]);
    let wind = s["eval"]["wind"].as_array().unwrap();
    let settings: Vec<&str> = wind
        .iter()
        .map(|w| w["setting"].as_str().unwrap())
        .collect();
    assert_eq!(settings, ["wind=constant", "wind=sinusoidal"]);
    for w in wind {
        for key in [
            "objective",
            "initial_objective",
            "rms_position_m",
            "crashes",
        ] {
            assert!(!w[key].is_null(), "{key}: {w}");
        }
        // Wind costs the weak baseline more than the calm-air gusts do.
        let windy = w["initial_objective"].as_f64().unwrap();
        assert!(windy < s["eval"]["initial_objective"].as_f64().unwrap());
    }
    // A run in constant wind sweeps the same winds: its own is the first.
    let windy = tmp.path().join("sweep-windy");
    let t = windy_run(&windy, &[]);
    let own = &t["eval"]["wind"][0];
    assert_eq!(own["objective"], t["eval"]["objective"]);
    assert_eq!(own["initial_objective"], t["eval"]["initial_objective"]);
}

#[test]
fn the_integral_class_searches_evaluates_and_replays() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("integral");
    let class = "policy.class=\"integral15\"";
    let s = windy_run(&dir, &["--set", class]);
    let params = std::fs::read_to_string(dir.join("params.toml")).unwrap();
    for name in ["collective_iz", "elevator_ix", "aileron_iy", "rudder_yaw"] {
        assert!(params.contains(&format!("\n{name} = ")), "{name}: {params}");
    }
    assert_eq!(s["final"]["params"].as_object().unwrap().len(), 15);
    let path = dir.join("params.toml");
    let eval = |extra: &[&str]| {
        let mut args = vec![
            "eval",
            "--config",
            "configs/hover.toml",
            "--params",
            path.to_str().unwrap(),
            "--episodes",
            "4",
            "--json",
            "--set",
            "env.wind.kind=\"constant\"",
            "--set",
            "env.episode_steps=300",
        ];
        args.extend(extra);
        kestrel(&args)
    };
    let o = eval(&["--set", class]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["objective"], s["eval"]["objective"]);
    // The lecture's config cannot read 15 parameters, and says which key it does not know.
    let o = eval(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("params.aileron_iy` is not a parameter of this hover config"),
        "{msg}"
    );
    let o = kestrel(&["replay", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("replay.html").exists());
    // lr-action derives the integral class's score: it runs, and improves on its start.
    let lr = tmp.path().join("integral-lr");
    let s = windy_run(
        &lr,
        &[
            "--set",
            class,
            "--set",
            "search.method=\"lr-action\"",
            "--set",
            "search.sigma=0.02",
        ],
    );
    let eval = &s["eval"];
    assert!(eval["objective"].as_f64() >= eval["initial_objective"].as_f64());
}

#[test]
fn bad_class_and_safeguard_values_exit_2_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bad");
    let out = dir.to_str().unwrap();
    for (set, key) in [
        ("policy.class=\"pid\"", "policy.class"),
        ("policy.integral_limit_m_s=0", "policy.integral_limit_m_s"),
        ("initial.aileron_iy=0.01", "initial.aileron_iy"),
        ("search.backtracks=99", "search.backtracks"),
        ("search.first_step_gain=-1", "search.first_step_gain"),
        ("search.keep=\"first\"", "search.keep"),
        ("search.selection_episodes=0", "search.selection_episodes"),
    ] {
        let o = kestrel(&[
            "hover",
            "--config",
            "configs/hover.toml",
            "--out",
            out,
            "--set",
            set,
        ]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(key), "{set}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
    assert!(!dir.exists());
}
