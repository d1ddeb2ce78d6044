//! The MJCF loader on a file of kestrel's own written in the idioms it must handle
//! (tests/fixtures/mjcf_idioms.xml), on mjcf-rs's geom merge directly, and on the two
//! MuJoCo Menagerie quadrupeds of the test data.

use kestrel_config::Validate;
use kestrel_sim::Env;
use kestrel_sim::mjcf;
use kestrel_sim::quadruped::{Gain, QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::robot_file::{RobotFile, RobotFormat};
use kestrel_sim::urdf::{Geometry, LoadOptions, RobotReport, UrdfError};
use rapier3d::math::Vector;

fn fixture() -> String {
    format!(
        "{}/tests/fixtures/mjcf_idioms.xml",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn the_idioms_file_loads_as_a_quadruped_of_its_written_mass() {
    let model = mjcf::load(fixture(), &LoadOptions::default()).unwrap();
    let report = RobotReport::from_model(&model);
    assert_eq!(report.legs.len(), 4, "{report}");
    // 4 + 4 x (0.5 + 0.6 + 0.15): the inertials as written.
    assert!((report.mass_kg - 9.0).abs() < 1e-5, "{report}");
    assert_eq!(model.format, RobotFormat::Mjcf);
    // Read from `<option timestep>`.
    assert_eq!(model.timestep, Some(0.004));
    // The floor of the worldbody is left out, and says so; the absent mesh is a visual geom,
    // so nothing is missing.
    assert!(report.warnings.iter().any(|w| w.contains("worldbody")));
    assert!(
        report.warnings.iter().all(|w| !w.contains("mesh")),
        "{report}"
    );
}

#[test]
fn the_written_timestep_is_the_files_own_and_absent_where_it_writes_none() {
    let text = std::fs::read_to_string(fixture()).unwrap();
    assert_eq!(mjcf::written_timestep(&text), Some(0.004));
    // mjcf-rs fills MuJoCo's 0.002 s in where the file writes none; the written step does not.
    let none = r#"<mujoco><option cone="elliptic"/><worldbody/></mujoco>"#;
    assert_eq!(mjcf::written_timestep(none), None);
}

#[test]
fn a_geom_that_sets_its_pos_keeps_its_class_euler() {
    // The hip housing's class turns its cylinder about x by 90 degrees; each hip geom sets
    // its own pos. mjcf-rs 0.36.1 as published dropped the class's euler there
    // (vendor/mjcf-rs/PATCHES.md): the cylinder would stand along z.
    let model = mjcf::load(fixture(), &LoadOptions::default()).unwrap();
    let hip = &model.links[model.link_index("FL_hip").unwrap()];
    let [shape] = hip.shapes.as_slice() else {
        panic!("one shape: {:?}", hip.shapes)
    };
    assert!(matches!(shape.geometry, Geometry::Cylinder { .. }));
    let axis = shape.pose.rotation * Vector::Z;
    assert!(axis.y.abs() > 0.9999, "cylinder axis {axis:?}");
    assert!((shape.pose.translation - Vector::new(0.0, 0.04, 0.0)).length() < 1e-6);
}

#[test]
fn mjcf_rs_merges_a_geoms_pos_and_its_class_orientation_separately() {
    // The patch to the vendored mjcf-rs, on its own API: position and orientation are
    // separate attributes, inherited separately (MuJoCo's semantics).
    let xml = r#"<mujoco><compiler angle="degree"/>
      <default><default class="turned"><geom type="capsule" size="0.01 0.1" euler="0 90 0" pos="1 2 3"/></default></default>
      <worldbody><body name="b">
        <geom name="own_pos" class="turned" pos="0 0 0.5"/>
        <geom name="own_quat" class="turned" quat="1 0 0 0"/>
        <geom name="neither" class="turned"/>
      </body></worldbody></mujoco>"#;
    let model = mjcf_rs::Model::from_str(xml, ".").unwrap();
    let geom = |name: &str| {
        let (b, g) = model.geom_by_name(name).unwrap();
        model.bodies[b].body.geoms[g].pose
    };
    let turned = mjcf_rs::glam::DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2);
    let own_pos = geom("own_pos");
    assert!(own_pos.rotation.angle_between(turned) < 1e-9);
    assert_eq!(own_pos.translation.to_array(), [0.0, 0.0, 0.5]);
    let own_quat = geom("own_quat");
    assert!(
        own_quat
            .rotation
            .angle_between(mjcf_rs::glam::DQuat::IDENTITY)
            < 1e-9
    );
    assert_eq!(own_quat.translation.to_array(), [1.0, 2.0, 3.0]);
    let neither = geom("neither");
    assert!(neither.rotation.angle_between(turned) < 1e-9);
    assert_eq!(neither.translation.to_array(), [1.0, 2.0, 3.0]);
}

#[test]
fn the_files_actuators_armature_and_friction_are_the_servos() {
    let config = QuadrupedConfig::default().validated().unwrap();
    let file = RobotFile::detect(fixture());
    assert_eq!(file.format, RobotFormat::Mjcf);
    let robot = QuadrupedRobot::load_file(&file, &config, &[]).unwrap();
    for (i, s) in robot.servos.iter().enumerate() {
        let knee = i % 3 == 2;
        // `auto` gains are the position actuators' kp and kv; the force range is the effort
        // (the knee class overrides it); armature, damping and frictionloss are the joint's.
        assert_eq!((s.kp, s.kd), (60.0, 1.5), "servo {i}");
        assert_eq!(s.effort, if knee { 18.0 } else { 12.0 }, "servo {i}");
        assert_eq!((s.armature, s.damping, s.friction), (0.004, 0.5, 0.05));
        // MJCF writes no speed limit, and its position actuators have none.
        assert!(s.velocity.is_infinite());
    }
    // Gains set in the config win over the file's.
    let mut given = config.into_inner();
    given.kp = Gain::Value(30.0);
    let given = given.validated().unwrap();
    let robot = QuadrupedRobot::load_file(&file, &given, &[]).unwrap();
    assert!(robot.servos.iter().all(|s| s.kp == 30.0 && s.kd == 1.5));
}

#[test]
fn a_motors_control_range_is_its_torque_limit() {
    // The Menagerie Go2's idiom: torque motors whose class writes ctrlrange, no forcerange,
    // and no gains (kestrel derives them); here with a gear of 2 on the knees.
    let text = std::fs::read_to_string(fixture())
        .unwrap()
        .replace(
            r#"<position kp="60" kv="1.5" forcerange="-12 12"/>"#,
            r#"<motor ctrlrange="-12 12"/>"#,
        )
        .replace(
            r#"<position forcerange="-18 18"/>"#,
            r#"<motor ctrlrange="-18 18"/>"#,
        )
        .replace(
            "<position class=\"knee\"",
            "<motor gear=\"2\" class=\"knee\"",
        )
        .replace("<position ", "<motor ");
    assert!(
        !text.contains("<position") && text.contains("<motor gear"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("motors.xml");
    std::fs::write(&path, &text).unwrap();
    let config = QuadrupedConfig::default().validated().unwrap();
    let robot = QuadrupedRobot::load_file(&RobotFile::detect(&path), &config, &[]).unwrap();
    for (i, s) in robot.servos.iter().enumerate() {
        let knee = i % 3 == 2;
        // The knee class's own ctrlrange (18) times its gear; the others' 12.
        assert_eq!(s.effort, if knee { 36.0 } else { 12.0 }, "servo {i}");
        // No position gains in a motor: derived from the effort and the leg's inertia.
        assert!(s.kp > 0.0 && s.kp != 60.0, "servo {i}: {s:?}");
    }
    let warnings = robot.warnings.join("\n");
    assert!(!warnings.contains("no forcerange"), "{warnings}");
}

#[test]
fn the_home_keyframe_is_the_standing_posture_and_the_robot_stands_in_it() {
    let config = QuadrupedConfig {
        episode_s: 1.5,
        ..QuadrupedConfig::default()
    }
    .validated()
    .unwrap();
    let robot = QuadrupedRobot::load_file(&RobotFile::detect(fixture()), &config, &[]).unwrap();
    // The keyframe named home, not the first one.
    let home = robot.standing_posture().unwrap();
    assert_eq!(&home[..3], &[0.0, 0.8, -1.6]);
    let mut env = QuadrupedEnv::new(robot, config).unwrap();
    env.set_initial_joints(home);
    let start = env.reset(3);
    let last = loop {
        let step = env.step(&home);
        if step.terminated || step.truncated {
            break step.observation;
        }
    };
    let metrics = env.outcome();
    assert!(!metrics.fell, "{metrics:?}");
    // Held by its servos, it settles by at most a few centimetres.
    let sag = start.torso_position[2] - last.torso_position[2];
    assert!(sag.abs() < 0.03, "sagged {sag} m");
}

#[test]
fn a_broken_mjcf_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.xml");
    std::fs::write(&path, "<mujoco><worldbody><body name=\"a\">").unwrap();
    let e = mjcf::load(&path, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, UrdfError::Mjcf { .. }), "{e}");
    assert!(e.to_string().contains("broken.xml"), "{e}");
    // An actuator on a joint that does not exist names the actuator.
    let text = std::fs::read_to_string(fixture())
        .unwrap()
        .replace("joint=\"FL_hip_joint\"", "joint=\"no_such_joint\"");
    let e = mjcf::load_str(dir.path().join("x.xml"), &text, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("actuator \"FL_hip\""), "{e}");
}

#[test]
fn a_body_without_inertial_gets_its_geoms_mass() {
    // MuJoCo's inertiafromgeom: a 0.1 m box of density 1000 weighs 1 kg.
    let xml = r#"<mujoco><worldbody><body name="b"><freejoint/>
      <geom type="box" size="0.05 0.05 0.05"/></body></worldbody></mujoco>"#;
    let model = mjcf::load_str("box.xml", xml, &LoadOptions::default()).unwrap();
    assert!((model.mass() - 1.0).abs() < 1e-4, "{}", model.mass());
}

/// The Menagerie's two Unitree quadrupeds: their masses as MuJoCo computes them
/// (`mujoco.MjModel.from_xml_path(...).body_mass.sum()`, MuJoCo 3).
const MENAGERIE: [(&str, f64); 2] = [
    ("mjcf-corpus/go1.xml", 12.743_448),
    ("mjcf-corpus/a1.xml", 12.453),
];

#[test]
fn the_menagerie_quadrupeds_load_with_four_legs_and_mujocos_mass() {
    for (name, mujoco_mass) in MENAGERIE {
        let Some(path) = kestrel_test_data::file(name) else {
            return;
        };
        let model = mjcf::load(&path, &LoadOptions::default()).unwrap();
        let report = RobotReport::from_model(&model);
        assert_eq!(report.legs.len(), 4, "{name}: {report}");
        assert!(
            (report.mass_kg - mujoco_mass).abs() < 0.01 * mujoco_mass,
            "{name}: {} kg against MuJoCo's {mujoco_mass}",
            report.mass_kg
        );
        let robot =
            QuadrupedRobot::from_model(model, &QuadrupedConfig::default().validated().unwrap())
                .unwrap();
        assert!(robot.servos.iter().all(|s| s.kp == 100.0), "{name}");
        assert!(robot.standing_posture().is_some(), "{name}");
    }
}
