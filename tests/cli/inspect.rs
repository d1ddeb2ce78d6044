//! `kestrel inspect` as a user runs it: the real binary on the project's robots, on small
//! files of its own in the real-world idioms, and on every file of the real-world URDF corpus
//! (third-party files, from the test-data directory: those parts skip, saying so, where
//! `KESTREL_TEST_DATA` is unset).

use crate::common::{kestrel, stderr};

use std::path::{Path, PathBuf};
use std::process::Output;

/// The corpus files `names`, or none (the skip printed) without the test data.
fn corpus(names: &[&str]) -> Vec<PathBuf> {
    let relative: Vec<String> = names.iter().map(|n| format!("urdf-corpus/{n}")).collect();
    let relative: Vec<&str> = relative.iter().map(String::as_str).collect();
    kestrel_test_data::files(&relative).unwrap_or_default()
}

/// A file of kestrel's own, relative to the repository root.
fn own(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn inspect_json(path: &Path) -> (Output, Option<serde_json::Value>) {
    inspect_json_with(path, &[])
}

fn inspect_json_with(path: &Path, flags: &[&str]) -> (Output, Option<serde_json::Value>) {
    let mut args = flags.to_vec();
    args.push(path.to_str().unwrap());
    inspect_json_args(&args)
}

/// `kestrel inspect --json ARGS...`: the run and its report, if stdout is JSON.
fn inspect_json_args(args: &[&str]) -> (Output, Option<serde_json::Value>) {
    let mut all = vec!["inspect", "--json"];
    all.extend_from_slice(args);
    let o = kestrel(&all);
    let json = serde_json::from_slice(&o.stdout).ok();
    (o, json)
}

#[test]
fn finds_four_legs_of_three_joints_on_every_quadruped() {
    let mut files = vec![
        own("assets/aibo.urdf"),
        own("assets/industrial_quadruped.urdf"),
    ];
    files.extend(corpus(&[
        "unitree_a1.urdf",
        "unitree_go2.urdf",
        "stanford_pupper_v2b_floating.urdf",
        "aibo_ers7_dkotfis.urdf",
    ]));
    for file in files {
        let (o, json) = inspect_json(&file);
        assert!(o.status.success(), "{}: {}", file.display(), stderr(&o));
        let report = json.unwrap_or_else(|| panic!("{}: stdout is not JSON", file.display()));
        for key in ["name", "links", "joints", "mass_kg", "legs", "warnings"] {
            assert!(!report[key].is_null(), "{}: no `{key}`", file.display());
        }
        assert!(report["mass_kg"].as_f64().unwrap() > 0.0);
        let legs = report["legs"].as_array().unwrap();
        assert_eq!(legs.len(), 4, "{}: {report}", file.display());
        let mut names: Vec<&str> = legs.iter().map(|l| l["name"].as_str().unwrap()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 4, "{}: leg names {names:?}", file.display());
        for leg in legs {
            assert_eq!(leg["joints"].as_array().unwrap().len(), 3, "{leg}");
            assert!(!leg["foot"].as_str().unwrap().is_empty(), "{leg}");
        }
    }
}

#[test]
fn the_project_aibo_has_its_documented_shape() {
    let (o, json) = inspect_json(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aibo.urdf"));
    assert!(o.status.success(), "{}", stderr(&o));
    let report = json.unwrap();
    // aibo-gait.md: about 1.5 kg.
    let mass = report["mass_kg"].as_f64().unwrap();
    assert!((1.3..1.7).contains(&mass), "mass {mass}");
    // What the default config derives: the Aibo's 6 rad/s servos hold the gait's targets to
    // 3 rad/s, and its 0.133 m legs scale the objective's speeds by sqrt(0.133 / 0.1301).
    let derived = &report["derived"];
    let servo = &derived["servos"][0];
    assert_eq!(servo["velocity_rad_s"].as_f64(), Some(6.0), "{servo}");
    assert_eq!(servo["target_limit_rad_s"].as_f64(), Some(3.0), "{servo}");
    let scale = derived["objective_speed_scale"].as_f64().unwrap();
    assert!((scale - 1.011).abs() < 1e-3, "{scale}");
    // The plain-text report says the same.
    let o = kestrel(&["inspect", "assets/aibo.urdf"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("legs    4"), "{text}");
}

#[test]
fn xacro_leftovers_are_refused_with_exit_2() {
    let mut files = vec![
        own("crates/sim/tests/fixtures/xacro_leftover.urdf"),
        own("crates/sim/tests/fixtures/xacro_macro_only.urdf"),
    ];
    files.extend(corpus(&[
        "husky_xacro_leftover.urdf",
        "spot_feet_macro_xacro_only.urdf",
    ]));
    for file in files {
        let name = file.file_name().unwrap().to_str().unwrap();
        let (o, _) = inspect_json(&file);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let msg = stderr(&o);
        assert!(msg.contains(name), "{name}: message names no file: {msg}");
        assert!(!msg.contains("panicked"), "{msg}");
    }
}

#[test]
fn every_corpus_file_is_reported_or_refused_never_a_panic() {
    let Some(corpus) = kestrel_test_data::file("urdf-corpus") else {
        return;
    };
    let mut seen = 0;
    for entry in std::fs::read_dir(corpus).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "urdf") {
            continue;
        }
        seen += 1;
        for args in [&["--json"][..], &[][..], &["--json", "--repair"][..]] {
            let mut all = vec!["inspect"];
            all.extend_from_slice(args);
            all.push(path.to_str().unwrap());
            let o = kestrel(&all);
            let code = o.status.code();
            assert!(
                code == Some(0) || code == Some(2),
                "{} {args:?}: exit {code:?}: {}",
                path.display(),
                stderr(&o)
            );
            assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
            if code == Some(0) && args.contains(&"--json") {
                serde_json::from_slice::<serde_json::Value>(&o.stdout)
                    .unwrap_or_else(|e| panic!("{}: not JSON: {e}", path.display()));
            }
        }
    }
    assert!(seen >= 8, "only {seen} corpus files");
}

#[test]
fn a_missing_file_exits_2() {
    let o = kestrel(&["inspect", "no/such/robot.urdf"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no/such/robot.urdf"), "{}", stderr(&o));
}

#[test]
fn with_a_config_it_shows_what_that_config_derives() {
    let derived = |args: &[&str]| {
        let (o, json) = inspect_json_args(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        json.expect("stdout is JSON")["derived"].clone()
    };
    // The robot comes from the config's robot.urdf; the shipped config derives what the
    // defaults do (it asks for the derived gains).
    let shipped = derived(&["--config", "configs/gait.toml"]);
    assert_eq!(shipped["config"], "configs/gait.toml");
    let default = derived(&["assets/aibo.urdf"]);
    assert_eq!(shipped["servos"], default["servos"]);
    // A --set reaches the derived values: a given gain wins over the derived one, and
    // `[initial]` moves the search's start.
    let set = derived(&[
        "--config",
        "configs/gait.toml",
        "--set",
        "env.kp=5",
        "--set",
        "initial.period=0.4",
    ]);
    for servo in set["servos"].as_array().unwrap() {
        assert_eq!(servo["kp"].as_f64(), Some(5.0), "{servo}");
    }
    let kd = |d: &serde_json::Value| d["servos"][0]["kd"].as_f64().unwrap();
    assert!(kd(&set) < kd(&shipped), "{set}");
    assert_eq!(set["default_gait"]["period"].as_f64(), Some(0.4));
    // A URDF given beside the config is the one inspected, relative to the current directory
    // (not to the config's); so is one given as --set robot.urdf.
    let industrial = "assets/industrial_quadruped.urdf";
    let leg = |d: &serde_json::Value| d["leg_length_m"].as_f64().unwrap();
    let beside = derived(&["--config", "configs/gait.toml", industrial]);
    assert!(leg(&beside) > 0.3, "{beside}");
    let set_urdf = format!("robot.urdf={industrial}");
    let by_set = derived(&["--config", "configs/gait.toml", "--set", &set_urdf]);
    assert_eq!(leg(&by_set), leg(&beside));
    // The text report names the config.
    let o = kestrel(&["inspect", "--config", "configs/gait.toml"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("derived for kestrel gait (configs/gait.toml)"),
        "{text}"
    );
}

#[test]
fn config_mistakes_exit_2_naming_the_key() {
    for (args, expected) in [
        (
            &["--config", "configs/gait.toml", "--set", "env.kp=-5"][..],
            "env.kp",
        ),
        (
            &["--config", "configs/gait.toml", "--set", "env.kpp=5"][..],
            "kpp",
        ),
        (
            &["--config", "configs/hover.toml"][..],
            "kestrel inspect derives",
        ),
        (&["--set", "env.kp=5", "assets/aibo.urdf"][..], "--config"),
        (&["--config", "no/such/gait.toml"][..], "no/such/gait.toml"),
        (
            &[
                "--config",
                "configs/gait.toml",
                "--set",
                "robot.urdf=no/such.urdf",
            ][..],
            "robot.urdf",
        ),
    ] {
        let mut all = vec!["inspect"];
        all.extend_from_slice(args);
        let o = kestrel(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn derived_gains_are_the_ones_kestrel_gait_runs_with() {
    // The ERS-7 file's inertias are placeholders: `kestrel gait` recomputes them
    // (env.recompute_inertia, on by default) before deriving its gains, whatever the flags
    // of the report's own loading say.
    let Some(ers7) = kestrel_test_data::file("urdf-corpus/aibo_ers7_dkotfis.urdf") else {
        return;
    };
    let derived = |flags: &[&str]| {
        let (o, json) = inspect_json_with(&ers7, flags);
        assert!(o.status.success(), "{}", stderr(&o));
        json.expect("stdout is JSON")["derived"]["servos"].clone()
    };
    let plain = derived(&[]);
    assert_eq!(plain, derived(&["--recompute-inertia"]));
    let with_gait = derived(&["--config", "configs/gait.toml"]);
    assert_eq!(plain, with_gait);
}

#[test]
fn a_robot_gait_cannot_walk_has_no_derived_section_or_says_why() {
    // Not a quadruped (the project's helicopter): the loader's report alone without a config;
    // an error with one.
    let helicopter = own("assets/helicopter.urdf");
    let (o, json) = inspect_json(&helicopter);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = json.unwrap();
    assert!(report.get("derived").is_none(), "{report}");
    let o = kestrel(&[
        "inspect",
        "--config",
        "configs/gait.toml",
        helicopter.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("helicopter.urdf"), "{}", stderr(&o));
    // Given on the command line, the file is not blamed on the config's robot.urdf key.
    assert!(!stderr(&o).contains("robot.urdf"), "{}", stderr(&o));
    // A quadruped the gait refuses (a negative link mass, loaded here with --repair): the
    // report says why there is nothing derived.
    let tmp = tempfile::tempdir().unwrap();
    let broken = tmp.path().join("broken.urdf");
    let aibo = std::fs::read_to_string("assets/aibo.urdf").unwrap();
    let torso = "<mass value=\"0.8\"/>";
    assert!(aibo.contains(torso));
    std::fs::write(&broken, aibo.replacen(torso, "<mass value=\"-0.8\"/>", 1)).unwrap();
    let (o, json) = inspect_json_with(&broken, &["--repair"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = json.unwrap();
    assert!(report.get("derived").is_none(), "{report}");
    let why = report["derived_error"].as_str().unwrap();
    assert!(
        why.contains("kestrel gait (default config) refuses it"),
        "{why}"
    );
}

#[test]
fn the_workspace_binary_says_it_simulates_with_the_patched_rapier() {
    // The workspace applies vendor/rapier3d through [patch.crates-io]: the report reads the
    // linked rapier3d's own version, so it says "patched" only where the patch is linked.
    let aibo = own("assets/aibo.urdf");
    let (o, json) = inspect_json(&aibo);
    assert!(o.status.success(), "{}", stderr(&o));
    let rapier = &json.unwrap()["rapier3d"];
    assert_eq!(rapier["multibody_patch"].as_bool(), Some(true), "{rapier}");
    assert_eq!(
        rapier["version"].as_str(),
        Some("0.36.1+kestrel-multibody-patch"),
        "{rapier}"
    );
    let o = kestrel(&["inspect", aibo.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.lines()
            .any(|l| l == "physics rapier3d 0.36.1 with kestrel's multibody patch"),
        "{text}"
    );
}

#[test]
fn reads_mjcf_files_with_the_same_report() {
    // A file of kestrel's own in the MJCF idioms, and the Menagerie's Go1 and A1 where the
    // test data is there: four legs, the file's mass (MuJoCo's: 12.743 and 12.453 kg).
    let mut files = vec![(own("crates/sim/tests/fixtures/mjcf_idioms.xml"), 9.0)];
    for (name, mass) in [
        ("mjcf-corpus/go1.xml", 12.743),
        ("mjcf-corpus/a1.xml", 12.453),
    ] {
        if let Some(path) = kestrel_test_data::file(name) {
            files.push((path, mass));
        }
    }
    for (file, mass) in files {
        let (o, json) = inspect_json(&file);
        assert!(o.status.success(), "{}: {}", file.display(), stderr(&o));
        let report = json.unwrap();
        assert_eq!(report["legs"].as_array().unwrap().len(), 4, "{report}");
        let kg = report["mass_kg"].as_f64().unwrap();
        assert!(
            (kg - mass).abs() < 0.01 * mass,
            "{}: {kg} kg",
            file.display()
        );
        // What the gait derives: the file's position actuators are the servos.
        let servo = &report["derived"]["servos"][0];
        assert!(servo["kp"].as_f64().unwrap() >= 60.0, "{servo}");
    }
}
