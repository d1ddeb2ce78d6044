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
            ..Default::default()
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

// --- The idioms of real-world descriptions, which load by default. ---

fn load_default(text: &str) -> urdf::RobotModel {
    urdf::load_str("test.urdf", text, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn warnings_of(model: &urdf::RobotModel) -> String {
    model.warnings.join("\n")
}

/// A body whose geometry is on the root `base` and whose mass is on `base_inertia`, fixed to
/// it (the KDL idiom), with a leg link on a hinge. `root_inertial` goes into `base`.
fn kdl_robot(root_inertial: &str, body_inertia: &str) -> String {
    format!(
        r#"<robot name="kdl">
  <link name="base">{root_inertial}
    <collision><geometry><box size="0.6 0.3 0.16"/></geometry></collision>
  </link>
  <joint name="base_to_base_inertia" type="fixed">
    <parent link="base"/><child link="base_inertia"/><origin xyz="0 0 0.01"/>
  </joint>
  <link name="base_inertia">
    <inertial><mass value="14"/><inertia {body_inertia}/></inertial>
  </link>
  <joint name="hip" type="revolute">
    <parent link="base"/><child link="thigh"/><origin xyz="0.3 0.1 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="80" velocity="10"/>
  </joint>
  <link name="thigh">
    <inertial><mass value="2"/><inertia ixx="0.016" ixy="0" ixz="0" iyy="0.016" iyz="0" izz="0.0016"/></inertial>
    <collision><origin xyz="0 0 -0.15"/><geometry><capsule radius="0.04" length="0.22"/></geometry></collision>
  </link>
</robot>"#
    )
}

const BODY_INERTIA: &str = r#"ixx="0.135" ixy="0" ixz="0" iyy="0.45" iyz="0" izz="0.525""#;

#[test]
fn a_massless_root_with_the_mass_in_a_fixed_child_loads() {
    let m = load_default(&kdl_robot("", BODY_INERTIA));
    assert!((m.mass() - 16.0).abs() < 1e-4, "{}", m.mass());
    // The child has no geometry of its own: it is judged against the body it is fixed into,
    // not as a link 1 cm across.
    assert!(m.warnings.is_empty(), "{}", warnings_of(&m));
    let options = LoadOptions {
        recompute_inertia: true,
        ..Default::default()
    };
    let recomputed = urdf::load_str("test.urdf", &kdl_robot("", BODY_INERTIA), &options).unwrap();
    assert_eq!(recomputed.links, m.links, "a plausible inertia is kept");
}

#[test]
fn a_point_mass_root_is_judged_with_the_body_it_is_fixed_to() {
    // The spelling the issue met: a token mass without inertia on the KDL root.
    let point = r#"<inertial><mass value="0.001"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
    let m = load_default(&kdl_robot(point, BODY_INERTIA));
    let all = warnings_of(&m);
    assert!(
        all.contains("link \"base\" > inertial > inertia: inertia is not positive definite")
            && all.contains("accepted"),
        "{all}"
    );
    assert!((m.mass() - 16.001).abs() < 1e-4, "{}", m.mass());
    // On its own, as the only link of its rigid body, the same point mass is refused as before.
    let alone = robot(point, "");
    let e = load(&alone, false).unwrap_err().to_string();
    assert!(
        e.contains("link \"base\" > inertial > inertia: inertia is not positive definite"),
        "{e}"
    );
    assert!(!e.contains("merged"), "{e}");
}

#[test]
fn a_rigid_body_of_point_masses_is_refused() {
    let point = r#"<inertial><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
    let text = kdl_robot(point, r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#);
    let e = urdf::load_str("test.urdf", &text, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("test.urdf") && e.contains("link \"base\" > inertial > inertia"),
        "{e}"
    );
    assert!(e.contains("nor is the merged inertia"), "{e}");
    // Repair recomputes them from the body's geometry.
    let m = load(&text, true).unwrap();
    assert!(
        warnings_of(&m)
            .contains("link \"base_inertia\" > inertial: inertia is not positive definite")
            && warnings_of(&m).contains("rigid body it is fixed into"),
        "{}",
        warnings_of(&m)
    );
}

#[test]
fn an_impossible_inertia_is_refused_even_inside_a_rigid_body() {
    // Merging never excuses a tensor no mass distribution has.
    let text = kdl_robot(
        "",
        r#"ixx="-0.1" ixy="0" ixz="0" iyy="0.45" iyz="0" izz="0.525""#,
    );
    let e = urdf::load_str("test.urdf", &text, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("link \"base_inertia\" > inertial > inertia"),
        "{e}"
    );
}

#[test]
fn an_implausible_inertia_without_geometry_is_judged_against_its_body() {
    // 20 kg m^2 on 14 kg: a radius of gyration of 1.2 m, in a body 0.6 m long.
    let text = kdl_robot("", r#"ixx="20" ixy="0" ixz="0" iyy="20" iyz="0" izz="20""#);
    let m = load_default(&text);
    let all = warnings_of(&m);
    assert!(
        all.contains("link \"base_inertia\" > inertial: radius of gyration")
            && all.contains("without geometry of its own, in a rigid body about 0.300 m across"),
        "{all}"
    );
    let options = LoadOptions {
        recompute_inertia: true,
        ..Default::default()
    };
    let m = urdf::load_str("test.urdf", &text, &options).unwrap();
    // Recomputed from the body's box, at the link's mass: 14 (0.3^2 + 0.16^2) / 12 about x.
    let i = m.links[1].inertial.unwrap();
    assert!((i.mass - 14.0).abs() < 1e-5);
    assert!(
        (i.inertia.x_axis.x - 14.0 * (0.09 + 0.0256) / 12.0).abs() < 1e-4,
        "{i:?}"
    );
}

#[test]
fn a_zero_mass_with_inertia_inside_a_massive_body_is_massless() {
    let zero = r#"<inertial><mass value="0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>"#;
    let m = load_default(&kdl_robot(zero, BODY_INERTIA));
    assert!(m.links[0].inertial.is_none());
    let all = warnings_of(&m);
    assert!(
        all.contains(
            "link \"base\" > inertial: zero mass with a non-zero inertia; treated as massless"
        ),
        "{all}"
    );
}

/// `robot()`'s hinge as another joint type, with limits `limit`.
fn with_joint(kind: &str, limit: &str) -> String {
    robot(GOOD, "")
        .replace(r#"type="revolute""#, &format!(r#"type="{kind}""#))
        .replace(
            r#"<limit lower="-1" upper="1" effort="1" velocity="5"/>"#,
            &format!("<limit {limit}/>"),
        )
}

#[test]
fn limits_of_1e16_are_the_sdf_spelling_of_unlimited() {
    for (kind, limit) in [
        (
            "revolute",
            r#"lower="-1e16" upper="1e16" effort="1" velocity="5""#,
        ),
        (
            "prismatic",
            r#"lower="-1e16" upper="1e16" effort="1" velocity="5""#,
        ),
        (
            "revolute",
            r#"lower="-1.5" upper="1e16" effort="1" velocity="5""#,
        ),
    ] {
        let m = load_default(&with_joint(kind, limit));
        assert_eq!(m.joints[0].limits, None, "{kind} {limit}");
        let all = warnings_of(&m);
        assert!(
            all.contains("joint \"j\" > limit") && all.contains("treated as unlimited"),
            "{all}"
        );
    }
    // On a continuous joint the limits say nothing: no warning needed.
    let m = load_default(&with_joint(
        "continuous",
        r#"lower="-1e16" upper="1e16" effort="1" velocity="5""#,
    ));
    assert!(m.warnings.is_empty(), "{}", warnings_of(&m));
}

#[test]
fn non_finite_limits_stay_refused() {
    for limit in [
        r#"lower="NaN" upper="1" effort="1" velocity="5""#,
        r#"lower="-inf" upper="inf" effort="1" velocity="5""#,
        r#"lower="-1e16" upper="NaN" effort="1" velocity="5""#,
    ] {
        let e = load(&with_joint("revolute", limit), true)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("joint \"j\" > limit") && e.contains("expected finite numbers"),
            "{e}"
        );
    }
}

/// `robot()` with a motor-rotor link `rotor` under `arm` on a continuous joint.
fn with_rotor(rotor_body: &str) -> String {
    robot(GOOD, "").replace(
        "</robot>",
        &format!(
            r#"  <link name="rotor">{rotor_body}</link>
  <joint name="rotor_joint" type="continuous">
    <parent link="arm"/><child link="rotor"/><axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
</robot>"#
        ),
    )
}

const ROTOR_INERTIA: &str = r#"<inertial><mass value="0"/><inertia ixx="2e-5" ixy="0" ixz="0" iyy="3.5e-5" iyz="0" izz="2e-5"/></inertial>"#;

#[test]
fn a_massless_rotor_leaf_is_folded_into_its_parent() {
    for body in [ROTOR_INERTIA, ""] {
        let m = load_default(&with_rotor(body));
        let j = m.joint_index("rotor_joint").unwrap();
        assert_eq!(m.joints[j].kind, urdf::JointKind::Fixed, "{body}");
        assert_eq!(m.joints[j].axis, rapier3d::math::Vector::ZERO);
        let rotor = m.link_index("rotor").unwrap();
        assert!(m.links[rotor].inertial.is_none());
        assert!((m.mass() - 1.1).abs() < 1e-6);
        let all = warnings_of(&m);
        assert!(
            all.contains("joint \"rotor_joint\"") && all.contains("held fixed"),
            "{all}"
        );
        assert_eq!(all.contains("dropped"), !body.is_empty(), "{all}");
    }
}

#[test]
fn a_massless_rotor_with_geometry_or_children_is_not_folded() {
    // A moving shape without mass cannot be simulated: refused, as before.
    let shaped = format!(
        "{ROTOR_INERTIA}<collision><geometry><sphere radius=\"0.02\"/></geometry></collision>"
    );
    let e = load(&with_rotor(&shaped), false).unwrap_err().to_string();
    assert!(
        e.contains("link \"rotor\" > inertial > mass: mass 0 is not positive"),
        "{e}"
    );
    // A massless frame with children is part of a chain, not a rotor: left moving.
    let text = with_rotor("").replace(
        "</robot>",
        r#"<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="rotor"/><child link="tip"/></joint></robot>"#,
    );
    let m = load_default(&text);
    let j = m.joint_index("rotor_joint").unwrap();
    assert_eq!(m.joints[j].kind, urdf::JointKind::Continuous);
}

#[test]
fn extension_elements_are_skipped_with_a_warning() {
    let extensions = r#"
  <loop_joint name="closing" type="revolute"><link1 link="base" xyz="0 0 0"/><link2 link="arm" xyz="0 0 0"/></loop_joint>
  <drake:joint name="planar_x" type="planar"><parent link="base"/><child link="arm"/></drake:joint>
  <drake:linear_bushing_rpy><drake:bushing_frameA name="a"/></drake:linear_bushing_rpy>
</robot>"#;
    let plain = robot(GOOD, "");
    for declared in [false, true] {
        let mut text = plain.replace("</robot>", extensions);
        if declared {
            text = text.replace(
                r#"<robot name="t">"#,
                r#"<robot name="t" xmlns:drake="http://drake.mit.edu">"#,
            );
        }
        let m = load_default(&text);
        assert_eq!(m.joints, load_default(&plain).joints, "declared {declared}");
        let all = warnings_of(&m);
        for expected in [
            "loop_joint \"closing\"",
            "<drake:joint> (1 element)",
            "<drake:linear_bushing_rpy>",
        ] {
            assert!(all.contains(expected), "{expected}: {all}");
        }
        assert!(!all.contains("bushing_frameA"), "{all}");
    }
    // ROS's own extensions stay silent, as before.
    let ros = plain.replace(
        "</robot>",
        r#"<gazebo reference="arm"><mu1>0.5</mu1></gazebo>
  <transmission name="t"><type>SimpleTransmission</type><joint name="j"/></transmission></robot>"#,
    );
    assert!(load_default(&ros).warnings.is_empty());
}
