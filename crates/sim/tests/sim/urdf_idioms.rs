//! The inertial idioms of published quadruped URDFs, each in a small file of its own: loaded
//! with a warning where what is simulated (the rigid body after fixed-joint merging) is
//! physical, still refused, naming the file, the link and what was expected, where it is not.

use kestrel_sim::urdf::{self, LoadOptions, RobotModel, UrdfError};
use rapier3d::math::Vector;
use rapier3d::prelude::MassProperties;

/// A trunk link carrying the body's mass and box, `root` above it on a fixed joint (when
/// given), `extra` fixed to the trunk, and one thigh on a hinge with `thigh_inertia`.
fn robot(root: Option<&str>, extra: &str, thigh_inertia: &str) -> String {
    let root = root.map_or(String::new(), |inertial| {
        format!(
            r#"<link name="base">{inertial}
    <collision><geometry><box size="0.1 0.1 0.05"/></geometry></collision>
  </link>
  <joint name="floating_base" type="fixed">
    <parent link="base"/><child link="trunk"/>
  </joint>"#
        )
    });
    format!(
        r#"<robot name="idiom">
  {root}
  <link name="trunk">
    <inertial><mass value="5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.07"/></inertial>
    <collision><geometry><box size="0.4 0.2 0.1"/></geometry></collision>
  </link>
  {extra}
  <joint name="hip" type="revolute">
    <parent link="trunk"/><child link="thigh"/><origin xyz="0.2 0.1 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="20" velocity="20"/>
  </joint>
  <link name="thigh">
    <inertial><origin xyz="0 0 -0.05" rpy="0.3 0 0.2"/><mass value="1"/>
      <inertia {thigh_inertia}/></inertial>
    <collision><origin xyz="0 0 -0.1"/><geometry><box size="0.03 0.03 0.2"/></geometry></collision>
  </link>
</robot>"#
    )
}

const THIGH: &str = r#"ixx="0.0023" ixy="0" ixz="0" iyy="0.0023" iyz="0" izz="0.0004""#;

/// The KDL placeholder base as most often published: mass 1e-6, all six entries 1e-6.
const PLACEHOLDER: &str = r#"<inertial><mass value="1e-6"/><inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/></inertial>"#;

fn load(text: &str, repair: bool) -> Result<RobotModel, UrdfError> {
    let options = LoadOptions {
        repair,
        ..Default::default()
    };
    urdf::load_str("idiom.urdf", text, &options)
}

fn warnings(m: &RobotModel) -> String {
    m.warnings.join("\n")
}

/// The principal moments of a link's inertia as loaded.
fn moments(m: &RobotModel, link: &str) -> Vector {
    let i = m.links[m.link_index(link).unwrap()].inertial.unwrap();
    MassProperties::with_inertia_matrix(i.com, i.mass, i.inertia).principal_inertia()
}

fn satisfies_triangle(p: Vector) -> bool {
    let tol = 1e-6 * (p.x + p.y + p.z);
    p.x <= p.y + p.z + tol && p.y <= p.x + p.z + tol && p.z <= p.x + p.y + tol
}

#[test]
fn the_all_1e6_placeholder_base_contributes_its_mass_and_none_of_its_inertia() {
    let m = load(&robot(Some(PLACEHOLDER), "", THIGH), false).unwrap_or_else(|e| panic!("{e}"));
    let w = warnings(&m);
    assert!(
        w.contains("link \"base\" > inertial > inertia")
            && w.contains("accepted as a point mass")
            && w.contains("none of this inertia"),
        "{w}"
    );
    let base = m.links[m.link_index("base").unwrap()].inertial.unwrap();
    assert_eq!(base.mass, 1e-6, "its mass is kept");
    assert_eq!(base.inertia.to_cols_array(), [0.0; 9], "its inertia is not");
    assert!((m.mass() - 6.000001).abs() < 1e-5, "{}", m.mass());
}

#[test]
fn the_placeholder_on_a_body_of_its_own_is_still_refused() {
    // No fixed child carries the mass: the placeholder is what would be simulated.
    let text = robot(Some(PLACEHOLDER), "", THIGH).replace(
        r#"<joint name="floating_base" type="fixed">"#,
        r#"<joint name="floating_base" type="revolute"><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
    );
    let e = load(&text, false).unwrap_err().to_string();
    assert!(
        e.starts_with("idiom.urdf: link \"base\" > inertial > inertia")
            && e.contains("expected a physical inertia"),
        "{e}"
    );
}

#[test]
fn a_camera_with_a_non_physical_inertia_on_a_fixed_joint_is_judged_with_its_body() {
    // A sensor's CAD slip: izz far above ixx + iyy, on 60 g fixed to a 5 kg trunk.
    let camera = r#"<joint name="camera_joint" type="fixed">
    <parent link="trunk"/><child link="camera"/><origin xyz="0.2 0 0.05"/>
  </joint>
  <link name="camera">
    <inertial><mass value="0.06"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="5e-5"/></inertial>
    <collision><geometry><box size="0.02 0.09 0.02"/></geometry></collision>
  </link>"#;
    let m = load(&robot(None, camera, THIGH), false).unwrap_or_else(|e| panic!("{e}"));
    let w = warnings(&m);
    assert!(
        w.contains("link \"camera\" > inertial > inertia")
            && w.contains("triangle inequality")
            && w.contains(
                "accepted, as the rigid body of links fixed to \"trunk\" has a physical inertia"
            ),
        "{w}"
    );
    assert!((m.mass() - 6.06).abs() < 1e-5, "{}", m.mass());
}

#[test]
fn a_leg_link_missing_the_triangle_inequality_by_4_percent_is_balanced() {
    // The CAD export's moments (4.08e-4, 1.79e-3, 2.30e-3): 2.30e-3 > 2.198e-3 by 4.4%.
    let thigh = r#"ixx="4.08e-4" ixy="0" ixz="0" iyy="1.79e-3" iyz="0" izz="2.30e-3""#;
    let m = load(&robot(None, "", thigh), false).unwrap_or_else(|e| panic!("{e}"));
    let w = warnings(&m);
    assert!(
        w.contains("link \"thigh\" > inertial > inertia")
            && w.contains("miss the triangle inequality by 4.4%")
            && w.contains("moved to the nearest physical inertia (relative change "),
        "{w}"
    );
    let p = moments(&m, "thigh");
    assert!(satisfies_triangle(p), "{p:?}");
    // The nearest physical inertia moves each moment by a third of the 1.02e-4 excess.
    let mut sorted = p.to_array();
    sorted.sort_by(f32::total_cmp);
    for (got, want) in sorted.iter().zip([4.42e-4, 1.824e-3, 2.266e-3]) {
        assert!((got - want).abs() < 2e-6, "{sorted:?}");
    }
    let thigh = m.links[m.link_index("thigh").unwrap()].inertial.unwrap();
    assert_eq!(thigh.mass, 1.0);
}

#[test]
fn a_leg_link_missing_it_by_30_percent_is_refused_unless_repair() {
    let thigh = r#"ixx="4e-4" ixy="0" ixz="0" iyy="1.2e-3" iyz="0" izz="2.3e-3""#;
    let e = load(&robot(None, "", thigh), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("idiom.urdf: link \"thigh\" > inertial > inertia")
            && e.contains("by 30.4%, beyond the 10% the loader balances")
            && e.contains("expected a physical inertia (or use repair)"),
        "{e}"
    );
    let m = load(&robot(None, "", thigh), true).unwrap();
    assert!(
        warnings(&m).contains("inertia recomputed"),
        "{}",
        warnings(&m)
    );
    assert!(satisfies_triangle(moments(&m, "thigh")));
}

#[test]
fn a_negative_moment_is_refused_even_on_a_negligible_link() {
    // Negligible mass excuses a placeholder tensor, never one no mass distribution has.
    let bad = PLACEHOLDER.replace(r#"ixx="1e-6""#, r#"ixx="-1e-3""#);
    let e = load(&robot(Some(&bad), "", THIGH), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("idiom.urdf: link \"base\" > inertial > inertia"),
        "{e}"
    );
}
