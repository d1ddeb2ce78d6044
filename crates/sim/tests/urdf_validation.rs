//! Bad values in a URDF: refused with the element named, or repaired with a warning on request.

use kestrel_sim::urdf::{self, LoadOptions, UrdfError};

fn robot(inertial: &str, extra_joint: &str) -> String {
    format!(
        r#"<robot name="t">
  <link name="base">{inertial}
    <collision><geometry><box size="0.2 0.1 0.05"/></geometry></collision>
  </link>
  <link name="arm">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="j" type="revolute">
    <origin xyz="0.1 0 0" rpy="0 0 0"/>{extra_joint}
    <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="5"/>
  </joint>
</robot>"#
    )
}

const GOOD: &str = r#"<inertial><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>"#;

fn load(text: &str, repair: bool) -> Result<urdf::RobotModel, UrdfError> {
    urdf::load_str(
        "test.urdf",
        text,
        &LoadOptions {
            repair,
            recompute_inertia: false,
        },
    )
}

#[test]
fn a_good_robot_loads_without_warnings() {
    let m = load(&robot(GOOD, ""), false).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert!((m.mass() - 1.1).abs() < 1e-6);
}

#[test]
fn negative_mass_is_refused_or_repaired() {
    let bad = GOOD.replace(r#"mass value="1""#, r#"mass value="-1""#);
    let e = load(&robot(&bad, ""), false).unwrap_err().to_string();
    assert!(
        e.contains("test.urdf") && e.contains("link \"base\" > inertial > mass"),
        "{e}"
    );
    let m = load(&robot(&bad, ""), true).unwrap();
    assert!(
        m.warnings.iter().any(|w| w.contains("link \"base\"")),
        "{:?}",
        m.warnings
    );
    assert!(m.links[0].inertial.unwrap().mass > 0.0);
}

#[test]
fn zero_mass_with_inertia_is_refused_or_made_massless() {
    let bad = GOOD.replace(r#"mass value="1""#, r#"mass value="0""#);
    assert!(load(&robot(&bad, ""), false).is_err());
    let m = load(&robot(&bad, ""), true).unwrap();
    assert!(m.links[0].inertial.is_none());
}

#[test]
fn non_positive_definite_inertia_is_refused_or_recomputed() {
    for bad in [
        GOOD.replace(r#"ixx="0.001""#, r#"ixx="-0.001""#),
        GOOD.replace(r#"ixy="0""#, r#"ixy="0.5""#),
        // Triangle inequality: izz > ixx + iyy.
        GOOD.replace(r#"izz="0.004""#, r#"izz="0.01""#),
    ] {
        let e = load(&robot(&bad, ""), false).unwrap_err().to_string();
        assert!(e.contains("link \"base\" > inertial > inertia"), "{e}");
        let m = load(&robot(&bad, ""), true).unwrap();
        assert!(
            m.warnings.iter().any(|w| w.contains("recomputed")),
            "{:?}",
            m.warnings
        );
        // The box's own inertia at 1 kg: m (b^2 + c^2) / 12 about x.
        let i = m.links[0].inertial.unwrap().inertia;
        assert!((i.x_axis.x - (0.01 + 0.0025) / 12.0).abs() < 1e-5, "{i:?}");
    }
}

#[test]
fn nan_is_refused_naming_the_element() {
    let bad = GOOD.replace(r#"iyy="0.004""#, r#"iyy="NaN""#);
    let e = load(&robot(&bad, ""), false).unwrap_err().to_string();
    assert!(e.contains("link \"base\" > inertial"), "{e}");
    let text = robot(GOOD, "").replace(r#"xyz="0.1 0 0""#, r#"xyz="nan 0 0""#);
    let e = load(&text, true).unwrap_err().to_string();
    assert!(e.contains("joint \"j\" > origin"), "{e}");
}

#[test]
fn missing_inertial_is_a_massless_link() {
    let m = load(&robot("", ""), false).unwrap();
    assert!(m.links[0].inertial.is_none());
}

#[test]
fn broken_trees_are_refused() {
    let text = robot(GOOD, "").replace(r#"<child link="arm"/>"#, r#"<child link="nope"/>"#);
    let e = load(&text, false).unwrap_err().to_string();
    assert!(
        e.contains("joint \"j\" > child") && e.contains("nope"),
        "{e}"
    );
    let text = robot(GOOD, "").replace(r#"<parent link="base"/>"#, r#"<parent link="arm"/>"#);
    assert!(load(&text, false).is_err());
}

#[test]
fn zero_axis_on_a_hinge_is_refused() {
    let text = robot(GOOD, "").replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let e = load(&text, false).unwrap_err().to_string();
    assert!(e.contains("joint \"j\" > axis"), "{e}");
}

#[test]
fn not_xml_is_a_parse_error() {
    let e = load("<robot name='x'><link name='a'><inertial>", false).unwrap_err();
    assert!(
        matches!(e, UrdfError::Parse { .. } | UrdfError::Invalid { .. }),
        "{e}"
    );
    assert!(load("", false).is_err());
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = urdf::load("/nonexistent/robot.urdf", &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, UrdfError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"));
}
