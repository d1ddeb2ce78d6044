//! The loader on the project's own robots, on small files of its own that reproduce the
//! real-world idioms, and on every file of the real-world corpus (third-party files, read from
//! the test-data directory: those parts skip, saying so, where `KESTREL_TEST_DATA` is unset).

use kestrel_config::Validate;
use kestrel_sim::Env;
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::urdf::{self, LoadOptions, UrdfError};

/// The corpus files `names`, or `None` (the skip printed) without the test data.
fn corpus(names: &[&str]) -> Option<Vec<String>> {
    let relative: Vec<String> = names.iter().map(|n| format!("urdf-corpus/{n}")).collect();
    let relative: Vec<&str> = relative.iter().map(String::as_str).collect();
    let paths = kestrel_test_data::files(&relative)?;
    Some(paths.iter().map(|p| p.display().to_string()).collect())
}

/// One corpus file, or `None` (the skip printed) without the test data.
fn corpus_file(name: &str) -> Option<String> {
    corpus(&[name]).map(|mut one| one.remove(0))
}

/// `own` files followed by the corpus files `names` where the test data is there.
fn with_corpus(mut own: Vec<String>, names: &[&str]) -> Vec<String> {
    own.extend(corpus(names).unwrap_or_default());
    own
}

/// A file of kestrel's own that reproduces a real-world idiom.
fn fixture(name: &str) -> String {
    format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"))
}

const CORPUS_QUADRUPEDS: [&str; 4] = [
    "unitree_a1.urdf",
    "unitree_go2.urdf",
    "stanford_pupper_v2b_floating.urdf",
    "aibo_ers7_dkotfis.urdf",
];

fn aibo() -> String {
    asset("aibo.urdf")
}

fn asset(name: &str) -> String {
    format!("{}/../../assets/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Every quadruped description the project has: its own two and the corpus's four (where
/// the test data is there).
fn quadrupeds() -> Vec<String> {
    with_corpus(
        vec![aibo(), asset("industrial_quadruped.urdf")],
        &CORPUS_QUADRUPEDS,
    )
}

fn assert_quadruped(path: &str) {
    let report =
        urdf::inspect(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_eq!(report.legs.len(), 4, "{path}: {report}");
    for leg in &report.legs {
        assert_eq!(leg.joints.len(), 3, "{path}: {report}");
    }
    let mut names: Vec<&str> = report.legs.iter().map(|l| l.name.as_str()).collect();
    names.sort();
    assert_eq!(
        names,
        ["front_left", "front_right", "rear_left", "rear_right"]
    );
}

#[test]
fn aibo_has_four_legs_of_three_joints() {
    assert_quadruped(&aibo());
    let report = urdf::inspect(aibo(), &LoadOptions::default()).unwrap();
    assert!((report.mass_kg - 1.5).abs() < 0.1, "{}", report.mass_kg);
    assert!(report.warnings.is_empty(), "{report}");
    let fl = report.legs.iter().find(|l| l.name == "front_left").unwrap();
    assert_eq!(fl.joints, ["fl_rotator", "fl_abductor", "fl_knee"]);
    assert_eq!(fl.foot, "fl_foot");
}

#[test]
fn every_quadruped_has_four_legs_of_three_joints() {
    for f in quadrupeds() {
        assert_quadruped(&f);
    }
}

/// The sum of a file's `<mass value>`s, read from the text alone (comments left out), as a
/// check on the loader that shares nothing with it. (`<mass>` elements without a `value`, as
/// in SDF links inside `<gazebo>`, are not URDF masses.)
fn written_mass(path: &str) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let mut uncommented = String::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("<!--") {
        uncommented.push_str(&rest[..i]);
        rest = rest[i..].find("-->").map_or("", |e| &rest[i + e + 3..]);
    }
    uncommented.push_str(rest);
    uncommented
        .split("<mass")
        .skip(1)
        .filter_map(|m| {
            let tag = &m[..m.find('>').unwrap()];
            let value = tag.split_once("value=")?.1.split(['"', '\'']).nth(1)?;
            Some(
                value
                    .parse::<f64>()
                    .unwrap_or_else(|e| panic!("{path}: {value}: {e}")),
            )
        })
        .sum()
}

#[test]
fn the_total_mass_is_the_files_link_masses() {
    let mut names = CORPUS_QUADRUPEDS.to_vec();
    names.extend(["crazyflie_cf2x.urdf", "pr2_gripper_mimic.urdf"]);
    let own = vec![aibo(), asset("industrial_quadruped.urdf")];
    for f in with_corpus(own, &names) {
        let report = urdf::inspect(&f, &LoadOptions::default()).unwrap();
        let written = written_mass(&f);
        assert!(
            (report.mass_kg - written).abs() <= 0.01 * written,
            "{f}: {} kg loaded, {written} kg written",
            report.mass_kg
        );
    }
}

#[test]
fn the_industrial_quadruped_loads_in_its_idioms() {
    let path = asset("industrial_quadruped.urdf");
    let model = urdf::load(&path, &LoadOptions::default()).unwrap();
    assert!((29.0..33.0).contains(&model.mass()), "{}", model.mass());
    let all = model.warnings.join("\n");
    // Twelve rotors folded, the lidar's +-1e16 read as unlimited, and nothing else: the KDL
    // root, the sensor frames and the <gazebo> element need no word.
    assert_eq!(all.matches("held fixed").count(), 12, "{all}");
    assert!(all.contains("joint \"lidar_spin\" > limit"), "{all}");
    assert_eq!(model.warnings.len(), 13, "{all}");
    let report = urdf::RobotReport::from_model(&model);
    let fl = report.legs.iter().find(|l| l.name == "front_left").unwrap();
    assert_eq!(fl.joints, ["LF_HAA", "LF_HFE", "LF_KFE"]);
    assert_eq!(fl.foot, "LF_FOOT");
}

#[test]
fn the_industrial_quadruped_simulates() {
    let model = urdf::load(asset("industrial_quadruped.urdf"), &LoadOptions::default()).unwrap();
    let config = QuadrupedConfig::default().validated().unwrap();
    let robot = QuadrupedRobot::from_model(model, &config).unwrap();
    let mut env = QuadrupedEnv::new(robot, config).unwrap();
    env.reset(1);
    for _ in 0..100 {
        let step = env.step(&[0.0; 12]);
        let o = step.observation;
        assert!(
            o.torso_position
                .iter()
                .chain(&o.joint_positions)
                .all(|v| v.is_finite()),
            "{o:?}"
        );
        if step.terminated {
            break;
        }
    }
}

/// Whether a joint name marks the `front`/`rear` and `left`/`right` corner of `position`, in
/// the conventions of the corpus and the project's own files (`leftFrontLegMotor`,
/// `FL_hip_joint`, `legLF1`, `fl_rotator`, the hind legs' `hl_rotator` and `LH_HAA`).
fn name_matches_corner(joint: &str, position: &str) -> bool {
    let n = joint.to_lowercase();
    let (front, left) = (position.starts_with("front"), position.ends_with("left"));
    let words = (
        if front { "front" } else { "rear" },
        if left { "left" } else { "right" },
    );
    let code: &[&str] = match (front, left) {
        (true, true) => &["fl", "lf"],
        (true, false) => &["fr", "rf"],
        (false, true) => &["rl", "lb", "hl", "lh"],
        (false, false) => &["rr", "rb", "hr", "rh"],
    };
    (n.contains(words.0) && n.contains(words.1)) || code.iter().any(|c| n.contains(c))
}

#[test]
fn legs_sit_at_the_corners_their_names_say() {
    for f in quadrupeds() {
        let report = urdf::inspect(&f, &LoadOptions::default()).unwrap();
        for leg in &report.legs {
            assert!(
                name_matches_corner(&leg.joints[0], &leg.name),
                "{f}: {} found at {}",
                leg.joints[0],
                leg.name
            );
        }
    }
}

#[test]
fn ers7_warns_about_placeholders_and_head_chain() {
    let Some(ers7) = corpus_file("aibo_ers7_dkotfis.urdf") else {
        return;
    };
    let report = urdf::inspect(ers7, &LoadOptions::default()).unwrap();
    let all = report.warnings.join("\n");
    assert!(all.contains("headPan"), "{all}");
    assert!(all.contains("radius of gyration"), "{all}");
    assert!(all.contains("mesh"), "{all}");
    let fl = report.legs.iter().find(|l| l.name == "front_left").unwrap();
    assert!(fl.joints[0].starts_with("leg"), "{report}");
}

#[test]
fn ers7_inertia_recomputed_on_request() {
    let options = LoadOptions {
        recompute_inertia: true,
        ..Default::default()
    };
    let Some(ers7) = corpus_file("aibo_ers7_dkotfis.urdf") else {
        return;
    };
    let model = urdf::load(ers7, &options).unwrap();
    let all = model.warnings.join("\n");
    assert!(all.contains("recomputed"), "{all}");
    for link in &model.links {
        if let Some(i) = link.inertial {
            let largest = i
                .inertia
                .to_cols_array()
                .iter()
                .fold(0.0f32, |a, b| a.max(b.abs()));
            assert!(largest < 0.05, "{}: {largest}", link.name);
        }
    }
}

#[test]
fn unevaluated_xacro_is_refused_naming_the_joint_and_attribute() {
    let e = urdf::load(fixture("xacro_leftover.urdf"), &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, UrdfError::Xacro { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("xacro_leftover.urdf"), "{msg}");
    assert!(msg.contains("joint \"imu_joint\""), "{msg}");
    assert!(msg.contains("`rpy`"), "{msg}");
}

#[test]
fn husky_xacro_is_refused_naming_joint_and_attribute() {
    let Some(husky) = corpus_file("husky_xacro_leftover.urdf") else {
        return;
    };
    let e = urdf::load(husky, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, UrdfError::Xacro { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("husky_xacro_leftover.urdf"), "{msg}");
    assert!(msg.contains("joint \""), "{msg}");
    assert!(msg.contains("`rpy`") || msg.contains("`xyz`"), "{msg}");
}

#[test]
fn a_xacro_macro_file_is_refused_for_having_no_links() {
    let mut files = vec![fixture("xacro_macro_only.urdf")];
    files.extend(corpus_file("spot_feet_macro_xacro_only.urdf"));
    for f in files {
        let e = urdf::load(&f, &LoadOptions::default()).unwrap_err();
        assert!(matches!(e, UrdfError::NoLinks { .. }), "{f}: {e}");
        assert!(e.to_string().contains("no <link>"), "{f}: {e}");
    }
}

#[test]
fn other_corpus_files_load_or_refuse_cleanly() {
    let Some(files) = corpus(&["crazyflie_cf2x.urdf", "pr2_gripper_mimic.urdf"]) else {
        return;
    };
    for f in files {
        let report =
            urdf::inspect(&f, &LoadOptions::default()).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(report.legs.is_empty(), "{f}: {report}");
        assert!(report.mass_kg > 0.0);
    }
}

#[test]
fn report_serialises_with_the_documented_keys() {
    let report = urdf::inspect(aibo(), &LoadOptions::default()).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    for key in ["name", "links", "joints", "mass_kg", "legs", "warnings"] {
        assert!(json.get(key).is_some(), "{key} missing in {json}");
    }
    let leg = &json["legs"][0];
    for key in ["name", "joints", "foot"] {
        assert!(leg.get(key).is_some(), "{key} missing in {leg}");
    }
}

/// `cargo test -p kestrel-sim --test sim urdf_corpus -- --ignored --nocapture` prints what the
/// loader makes of every file, for a human to read.
#[test]
#[ignore]
fn print_reports() {
    let mut files = vec![aibo(), asset("industrial_quadruped.urdf")];
    if let Some(corpus) = kestrel_test_data::file("urdf-corpus") {
        for entry in std::fs::read_dir(corpus).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "urdf") {
                files.push(path.display().to_string());
            }
        }
    }
    files.sort();
    for f in files {
        match urdf::inspect(&f, &LoadOptions::default()) {
            Ok(r) => println!("{r}"),
            Err(e) => println!("ERROR {e}\n"),
        }
    }
}

/// The robots the simulation runs, one line per link and joint, f32 values in their shortest
/// round-trip form: two loads print the same text exactly when their models are bit-identical.
/// Warnings are left out: they do not change what is simulated.
fn model_fingerprint(model: &urdf::RobotModel) -> String {
    let mut out = format!("root {}\n", model.root);
    for link in &model.links {
        out += &format!("{link:?}\n");
    }
    for joint in &model.joints {
        out += &format!("{joint:?}\n");
    }
    out
}

const RECORDED_MODELS: &str = "tests/fixtures/recorded_models.txt";

/// The record's sections, by heading (`== FILE recompute_inertia=BOOL`), in heading order.
type Sections = std::collections::BTreeMap<String, String>;

/// The sections of `text`, a record in the file's format.
fn sections(text: &str) -> Sections {
    let mut out = Sections::new();
    let mut heading = String::new();
    for line in text.lines() {
        if line.starts_with("== ") {
            heading = line.to_owned();
            out.insert(heading.clone(), String::new());
        } else {
            let body = out
                .get_mut(&heading)
                .expect("a record starts with a heading");
            *body += line;
            *body += "\n";
        }
    }
    out
}

/// The sections `files` load to now, under the default options and under the quadruped
/// config's (`recompute_inertia`).
fn loaded_sections(files: &[String]) -> Sections {
    let mut out = Sections::new();
    for file in files {
        for recompute_inertia in [false, true] {
            let options = LoadOptions {
                repair: false,
                recompute_inertia,
                ..Default::default()
            };
            let model = urdf::load(file, &options).unwrap_or_else(|e| panic!("{file}: {e}"));
            let name = std::path::Path::new(file)
                .file_name()
                .unwrap()
                .to_string_lossy();
            let heading = format!("== {name} recompute_inertia={recompute_inertia}");
            out.insert(heading, model_fingerprint(&model));
        }
    }
    out
}

/// The bundled Aibo and the corpus robots (where the test data is there) load to the models
/// recorded before the loader learnt the real-world idioms (fixed-joint merging, huge limits,
/// folded rotors): the existing simulation results stay bit-identical. `KESTREL_RECORD_MODELS=1`
/// rewrites the record (the test data is needed then), for a change that is meant to alter a
/// model.
#[test]
fn models_match_the_recorded_ones() {
    const CORPUS: [&str; 6] = [
        "aibo_ers7_dkotfis.urdf",
        "crazyflie_cf2x.urdf",
        "pr2_gripper_mimic.urdf",
        "stanford_pupper_v2b_floating.urdf",
        "unitree_a1.urdf",
        "unitree_go2.urdf",
    ];
    let corpus = corpus(&CORPUS);
    let all_files = corpus.is_some();
    let mut files = vec![aibo()];
    files.extend(corpus.unwrap_or_default());
    let now = loaded_sections(&files);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(RECORDED_MODELS);
    if std::env::var_os("KESTREL_RECORD_MODELS").is_some() {
        assert!(
            all_files,
            "recording needs every file: set {}",
            kestrel_test_data::VAR
        );
        let text: String = now.iter().map(|(h, body)| format!("{h}\n{body}")).collect();
        std::fs::write(&path, text).unwrap();
        return;
    }
    let recorded = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (KESTREL_RECORD_MODELS=1 writes it)",
            path.display()
        )
    });
    let recorded = sections(&recorded);
    for (heading, body) in &now {
        let then = recorded
            .get(heading)
            .unwrap_or_else(|| panic!("{heading}: not in the record"));
        for (now, then) in body.lines().zip(then.lines()) {
            assert_eq!(
                now, then,
                "{heading}: the model differs from the recorded one"
            );
        }
        assert_eq!(
            body.lines().count(),
            then.lines().count(),
            "{heading}: not the recorded model"
        );
    }
    if all_files {
        let stale: Vec<&String> = recorded.keys().filter(|h| !now.contains_key(*h)).collect();
        assert!(stale.is_empty(), "recorded but no longer loaded: {stale:?}");
    }
}
