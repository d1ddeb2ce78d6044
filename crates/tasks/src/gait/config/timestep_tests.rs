//! An MJCF robot's `<option timestep>` as the default `env.dt`, through the config loader:
//! each test writes its config and robot file into a temporary directory of its own.

use std::path::Path;

use kestrel_config::Override;
use kestrel_config::file::load;

use super::GaitConfig;
use super::timestep::{CONTROL_PERIOD_S, fitted_step};

/// An MJCF file whose `<option>` element is `option` (empty: none), in `dir`.
fn write_mjcf(dir: &Path, option: &str) {
    let text = format!("<mujoco model=\"t\">{option}<worldbody/></mujoco>\n");
    std::fs::write(dir.join("robot.xml"), text).unwrap();
}

/// The config `env` (TOML lines of `[env]`) with `robot.mjcf` in `dir`, loaded with `set`.
fn load_with(dir: &Path, env: &str, set: &[&str]) -> Result<GaitConfig, String> {
    let path = dir.join("gait.toml");
    let text = format!("task = \"gait\"\n[robot]\nmjcf = \"robot.xml\"\n[env]\n{env}\n");
    std::fs::write(&path, text).unwrap();
    let overrides: Vec<Override> = set.iter().map(|s| s.parse().unwrap()).collect();
    load::<GaitConfig>(&path, &overrides)
        .map(|(config, _)| config.into_inner())
        .map_err(|e| e.to_string())
}

#[test]
fn a_files_timestep_is_the_default_dt_with_control_at_100_hz() {
    let dir = tempfile::tempdir().unwrap();
    write_mjcf(dir.path(), r#"<option timestep="0.002"/>"#);
    let config = load_with(dir.path(), "", &[]).unwrap();
    assert_eq!(config.env.dt, 0.002);
    assert_eq!(config.env.control_substeps, 5);
    // A step that does not divide the period: the largest one under it that does.
    write_mjcf(dir.path(), r#"<option timestep="0.004"/>"#);
    let config = load_with(dir.path(), "", &[]).unwrap();
    assert_eq!(config.env.control_substeps, 3);
    assert!((config.env.control_dt() as f64 - CONTROL_PERIOD_S).abs() < 1e-9);
    assert!(config.env.dt <= 0.004);
}

#[test]
fn without_an_option_timestep_the_dt_is_kestrels_default() {
    let dir = tempfile::tempdir().unwrap();
    write_mjcf(dir.path(), r#"<option cone="elliptic"/>"#);
    let config = load_with(dir.path(), "", &[]).unwrap();
    let default = kestrel_sim::quadruped::QuadrupedConfig::default();
    assert_eq!(config.env.dt, default.dt);
    assert_eq!(config.env.control_substeps, default.control_substeps);
}

#[test]
fn a_dt_the_config_sets_wins_over_the_files() {
    let dir = tempfile::tempdir().unwrap();
    write_mjcf(dir.path(), r#"<option timestep="0.002"/>"#);
    let config = load_with(dir.path(), "dt = 0.005", &[]).unwrap();
    assert_eq!((config.env.dt, config.env.control_substeps), (0.005, 2));
    let config = load_with(dir.path(), "", &["env.dt=0.0025"]).unwrap();
    assert_eq!((config.env.dt, config.env.control_substeps), (0.0025, 2));
    // Substeps set, dt not: the file's step as written, the config's substeps.
    let config = load_with(dir.path(), "control_substeps = 4", &[]).unwrap();
    assert_eq!((config.env.dt, config.env.control_substeps), (0.002, 4));
}

#[test]
fn a_timestep_that_is_not_one_is_refused_at_robot_mjcf() {
    let dir = tempfile::tempdir().unwrap();
    write_mjcf(dir.path(), r#"<option timestep="-0.002"/>"#);
    let e = load_with(dir.path(), "", &[]).unwrap_err();
    assert!(e.contains("robot.mjcf") && e.contains("timestep"), "{e}");
    write_mjcf(dir.path(), r#"<option timestep="0.05"/>"#);
    let e = load_with(dir.path(), "control_substeps = 1", &[]).unwrap_err();
    assert!(e.contains("robot.mjcf") && e.contains("env.dt"), "{e}");
    // Fitted into the control period, the same step is fine: one 10 ms substep.
    let config = load_with(dir.path(), "", &[]).unwrap();
    assert_eq!((config.env.dt, config.env.control_substeps), (0.01, 1));
}

#[test]
fn a_urdf_robot_keeps_the_configs_dt() {
    let dir = tempfile::tempdir().unwrap();
    write_mjcf(dir.path(), r#"<option timestep="0.002"/>"#);
    std::fs::write(dir.path().join("robot.urdf"), "<robot name=\"r\"/>").unwrap();
    let config = load_with(dir.path(), "", &["robot.urdf=robot.urdf"]);
    // --set robot.urdf replaces the file's mjcf: the default step.
    let config = config.unwrap();
    assert_eq!((config.env.dt, config.env.control_substeps), (0.005, 2));
}

#[test]
fn fitted_steps_divide_the_control_period() {
    for (timestep, substeps) in [(0.005, 2), (0.002, 5), (0.001, 10), (0.0025, 4), (0.03, 1)] {
        let (dt, n) = fitted_step(timestep);
        assert_eq!(n, substeps, "{timestep}");
        assert!(f64::from(dt) <= timestep + 1e-9, "{timestep}: {dt}");
        assert!((f64::from(dt) * n as f64 - CONTROL_PERIOD_S).abs() < 1e-9);
    }
    // The default step comes out as the default's bits.
    assert_eq!(fitted_step(0.005).0, 0.005_f32);
}
