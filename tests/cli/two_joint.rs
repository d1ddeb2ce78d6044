//! A quadruped whose legs are two hinges (hip pitch and knee, no abduction) through the
//! real binary: inspected with each leg's two joints, searched with the lateral gait
//! parameters held fixed (and said so), walked without falling, exported joint by joint.

use crate::common::{kestrel, short_gait_run, stderr, summary};

use std::path::Path;

const TWO_JOINT: &str = "crates/sim/tests/fixtures/two_joint_quadruped.urdf";
const LATERAL: [&str; 3] = ["front_locus_y", "rear_locus_y", "locus_skew"];

#[test]
fn inspect_lists_each_leg_s_two_joints_and_the_fixed_lateral_parameters() {
    let o = kestrel(&["inspect", "--json", TWO_JOINT]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let legs = r["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 4, "{r}");
    for (leg, end) in legs.iter().zip(["FL", "FR", "RL", "RR"]) {
        let joints = &leg["joints"];
        assert_eq!(
            *joints,
            serde_json::json!([format!("{end}_hip"), format!("{end}_knee")])
        );
    }
    let d = &r["derived"];
    assert_eq!(
        d["servos"].as_array().unwrap().len(),
        8,
        "one servo per real joint"
    );
    for name in LATERAL {
        assert_eq!(
            d["lower_bounds"][name], d["upper_bounds"][name],
            "{name}: {d}"
        );
    }
    assert_ne!(d["lower_bounds"]["period"], d["upper_bounds"]["period"]);
    let text = kestrel(&["inspect", TWO_JOINT]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("front_left   joints FL_hip, FL_knee"),
        "{text}"
    );
}

fn short_run(dir: &Path) -> std::process::Output {
    let robot = format!("robot.urdf=\"{TWO_JOINT}\"");
    short_gait_run(
        dir,
        3.0,
        &[
            &robot,
            "search.iterations=2",
            "search.perturbations=4",
            "eval.episodes=2",
            "eval.robustness_episodes=1",
        ],
    )
}

#[test]
fn a_two_joint_robot_walks_with_its_lateral_parameters_fixed_and_exports_its_joints() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let o = short_run(&dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("locus_skew = 0.0000 fixed, not searched: the legs have no abduction joint"),
        "{err}"
    );
    let s = summary(&dir);
    let eval = &s["eval"];
    assert_eq!(eval["initial_falls"], 0, "{eval}");
    assert_eq!(eval["falls"], 0, "{eval}");
    assert_eq!(eval["robust_falls"], 0, "{eval}");
    assert!(eval["speed_m_s"].as_f64().unwrap() > 0.05, "{eval}");
    // The search never moved the fixed parameters off their values.
    let params: toml::Table =
        toml::from_str(&std::fs::read_to_string(dir.join("params.toml")).unwrap()).unwrap();
    assert_eq!(params["params"]["locus_skew"].as_float(), Some(0.0));
    // The export writes the eight real joints, no absent abduction.
    let o = kestrel(&["export", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("export/trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "segment,time_s,FL_hip,FL_knee,FR_hip,FR_knee,RL_hip,RL_knee,RR_hip,RR_knee"
    );
    assert!(csv.lines().skip(1).all(|l| l.split(',').count() == 10));
    let joints = std::fs::read_to_string(dir.join("export/joints.csv")).unwrap();
    assert_eq!(joints.lines().count(), 1 + 8, "{joints}");
}
