//! `[robot]`: exactly one robot file, and an override of one replacing the other.

use super::*;

/// A config whose file sets `robot`, with the overrides `set` applied to it.
fn resolved(robot: GaitRobotSection, set: &[&str]) -> GaitConfig {
    let mut config = GaitConfig::for_robot("unused.urdf");
    config.robot = robot;
    config.resolve_paths(Path::new("/configs"), &|key| set.contains(&key));
    config
}

#[test]
fn an_override_of_robot_mjcf_replaces_the_files_urdf() {
    let mut config = resolved(GaitRobotSection::urdf("../assets/aibo.urdf"), &[]);
    config.robot.mjcf = Some("go1.xml".into());
    config.resolve_paths(Path::new("/configs"), &|key| key == "robot.mjcf");
    assert!(config.robot.validate().is_ok());
    assert_eq!(config.robot.key(), "robot.mjcf");
    assert_eq!(config.robot.file().format, RobotFormat::Mjcf);
    // Given by --set, it is relative to the current directory.
    let cwd = std::env::current_dir().unwrap();
    assert_eq!(config.robot.file().path, cwd.join("go1.xml"));
    // And the other way round.
    let mut config = resolved(GaitRobotSection::mjcf("go1.xml"), &[]);
    assert_eq!(config.robot.file().path, PathBuf::from("/configs/go1.xml"));
    config.robot.urdf = Some("a.urdf".into());
    config.resolve_paths(Path::new("/configs"), &|key| key == "robot.urdf");
    assert_eq!(config.robot.key(), "robot.urdf");
    assert!(config.robot.mjcf.is_none());
}

#[test]
fn both_robot_files_or_neither_is_an_error_at_the_key() {
    let both = GaitRobotSection {
        urdf: Some("a.urdf".into()),
        mjcf: Some("b.xml".into()),
        package_paths: Vec::new(),
    };
    let e = resolved(both.clone(), &[]).validate().unwrap_err();
    assert_eq!(e.key, "robot.mjcf", "{e}");
    assert!(e.to_string().contains("exactly one"), "{e}");
    // Both from overrides: neither replaces the other.
    let e = resolved(both, &["robot.urdf", "robot.mjcf"])
        .validate()
        .unwrap_err();
    assert_eq!(e.key, "robot.mjcf", "{e}");
    let neither = GaitRobotSection {
        package_paths: Vec::new(),
        urdf: None,
        mjcf: None,
    };
    let e = resolved(neither, &[]).validate().unwrap_err();
    assert_eq!(e.key, "robot.urdf", "{e}");
}

#[test]
fn a_robot_section_with_only_mjcf_reads_as_mjcf() {
    let config: GaitConfig =
        toml::from_str("task = \"gait\"\n[robot]\nmjcf = \"go1.xml\"\n").unwrap();
    assert_eq!(config.robot, GaitRobotSection::mjcf("go1.xml"));
    // Without a [robot] section: the bundled Aibo, as before.
    let config: GaitConfig = toml::from_str("task = \"gait\"\n").unwrap();
    assert_eq!(config.robot, GaitRobotSection::urdf("assets/aibo.urdf"));
}
