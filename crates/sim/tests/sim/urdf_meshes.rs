//! Mesh collision geometry: a quadruped of kestrel's own whose trunk (STL), thighs (OBJ) and
//! shins (COLLADA, in centimetres) are meshes named `package://`, found from the directories
//! above the URDF, read as convex hulls, simulated, and a missing mesh still only a warning.

use kestrel_config::Validate;
use kestrel_sim::Env;
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv};
use kestrel_sim::urdf::{self, Geometry, LoadOptions, RobotModel};
use rapier3d::math::{Real, Vector};

fn dog() -> String {
    format!(
        "{}/tests/fixtures/mesh_quadruped/dog_description/urdf/dog.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn load(options: &LoadOptions) -> RobotModel {
    urdf::load(dog(), options).unwrap_or_else(|e| panic!("{e}"))
}

/// The corners of the box that bounds a link's hull points.
fn hull_bounds(model: &RobotModel, link: &str) -> (Vector, Vector) {
    let link = &model.links[model.link_index(link).unwrap()];
    let [shape] = link.shapes.as_slice() else {
        panic!("{}: {:?}", link.name, link.shapes);
    };
    let Geometry::ConvexHull { hull } = &shape.geometry else {
        panic!("{}: {:?}", link.name, shape.geometry);
    };
    let points = hull.points();
    let lo = points
        .iter()
        .fold(Vector::splat(Real::MAX), |a, p| a.min(*p));
    let hi = points
        .iter()
        .fold(Vector::splat(Real::MIN), |a, p| a.max(*p));
    (lo, hi)
}

fn near(a: Vector, b: Vector) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn stl_obj_and_collada_meshes_load_as_hulls_of_their_files_extent() {
    let model = load(&LoadOptions::default());
    // STL unit cube scaled by the URDF's `scale`.
    let (lo, hi) = hull_bounds(&model, "trunk");
    assert!(
        near(hi, Vector::new(0.2, 0.1, 0.05)) && near(lo, -hi),
        "{lo} {hi}"
    );
    // OBJ in metres.
    let (lo, hi) = hull_bounds(&model, "FL_thigh");
    assert!(near(lo, Vector::new(-0.015, -0.015, -0.15)), "{lo}");
    assert!(near(hi, Vector::new(0.015, 0.015, 0.0)), "{hi}");
    // COLLADA in centimetres: its <unit> is applied.
    let (lo, hi) = hull_bounds(&model, "RR_calf");
    assert!(near(lo, Vector::new(-0.01, -0.01, -0.15)), "{lo}");
    assert!(near(hi, Vector::new(0.01, 0.01, 0.0)), "{hi}");
    // The camera's mesh is not shipped: a warning naming it, and nothing else.
    assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
    let w = &model.warnings[0];
    assert!(
        w.contains("link \"camera\"") && w.contains("camera.stl"),
        "{w}"
    );
    assert_eq!(
        model.links[model.link_index("camera").unwrap()].mesh_collisions,
        1
    );
}

#[test]
fn the_foot_is_the_far_end_of_a_mesh_shin() {
    // No foot sphere: the foot point is the end of the shin's hull farthest from the hip,
    // 0.15 m below the knee.
    let model = load(&LoadOptions::default());
    let mut warnings = Vec::new();
    let legs = urdf::find_legs(&model, Default::default(), &mut warnings).unwrap();
    for leg in &legs.legs {
        assert!(
            (leg.chain.foot.z + 0.15).abs() < 1e-5,
            "{:?}",
            leg.chain.foot
        );
        assert!(
            leg.chain.foot.x.abs() <= 0.01 + 1e-6,
            "{:?}",
            leg.chain.foot
        );
    }
}

#[test]
fn an_implausible_inertia_is_recomputed_from_the_mesh_hull() {
    // The trunk's inertia replaced by a placeholder far beyond its size: recomputed from the
    // hull, a 0.4 x 0.2 x 0.1 m box at 5 kg, as a box primitive would give.
    let text = std::fs::read_to_string(dog()).unwrap().replace(
        r#"<inertia ixx="0.0208" ixy="0" ixz="0" iyy="0.0708" iyz="0" izz="0.0833"/>"#,
        r#"<inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/>"#,
    );
    let options = LoadOptions {
        recompute_inertia: true,
        ..Default::default()
    };
    let model = urdf::load_str(dog(), &text, &options).unwrap_or_else(|e| panic!("{e}"));
    let trunk = model.links[model.link_index("trunk").unwrap()]
        .inertial
        .unwrap();
    let box_moment = |a: Real, b: Real| 5.0 * (a * a + b * b) / 12.0;
    let want = Vector::new(
        box_moment(0.2, 0.1),
        box_moment(0.4, 0.1),
        box_moment(0.4, 0.2),
    );
    let got = Vector::new(
        trunk.inertia.x_axis.x,
        trunk.inertia.y_axis.y,
        trunk.inertia.z_axis.z,
    );
    assert!(
        ((got - want) / want).abs().max_element() < 1e-3,
        "{got} vs {want}"
    );
}

#[test]
fn the_mesh_quadruped_stands_on_its_hull_feet() {
    let config = QuadrupedConfig {
        episode_s: 2.0,
        ..Default::default()
    }
    .validated()
    .unwrap();
    let mut env = QuadrupedEnv::from_urdf(dog(), config).unwrap_or_else(|e| panic!("{e}"));
    env.reset(3);
    let mut policy = |_: &kestrel_sim::quadruped::QuadrupedObservation| [0.0; 12];
    let m = kestrel_sim::run_episode(&mut env, 3, &mut policy, &mut ()).outcome;
    assert!(!m.fell && m.distance_m.abs() < 0.02, "{m:?}");
    // On straight legs the hips stand a leg (0.3 m) above the ground, the foot contact
    // radius below it.
    let obs = env.step(&[0.0; 12]).observation;
    let height = obs.torso_position[2];
    assert!((0.27..0.32).contains(&height), "{height}");
    // The trunk's hull is drawn (and in the contact model) as a convex polyhedron.
    let trunk = &env.body_shapes()[0];
    assert!(
        trunk
            .shapes
            .iter()
            .any(|(s, _)| s.as_convex_polyhedron().is_some()),
        "trunk shapes are not the mesh hull"
    );
}

#[test]
fn a_corrupt_mesh_is_refused_naming_link_and_file_unless_repair() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.obj"), "v 0 0 nonsense\nf 1 2 3\n").unwrap();
    let text = r#"<robot name="r"><link name="body">
        <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
        <collision><geometry><mesh filename="bad.obj"/></geometry></collision>
        </link></robot>"#;
    let file = dir.path().join("r.urdf");
    let e = urdf::load_str(&file, text, &LoadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("link \"body\"") && msg.contains("bad.obj") && msg.contains("expected"),
        "{msg}"
    );
    let options = LoadOptions {
        repair: true,
        ..Default::default()
    };
    let model = urdf::load_str(&file, text, &options).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        model.warnings.iter().any(|w| w.contains("bad.obj")),
        "{:?}",
        model.warnings
    );
}

#[test]
fn package_paths_find_a_package_the_urdf_is_not_in() {
    // The URDF alone in a directory of its own: its package:// meshes are found only through
    // the configured package path, a directory holding the package.
    let urdf_dir = tempfile::tempdir().unwrap();
    let file = urdf_dir.path().join("dog.urdf");
    std::fs::copy(dog(), &file).unwrap();
    let without = urdf::load(&file, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        without.warnings.len(),
        1 + 4 * 2 + 1,
        "{:?}",
        without.warnings
    );
    let packages = format!(
        "{}/tests/fixtures/mesh_quadruped",
        env!("CARGO_MANIFEST_DIR")
    );
    let options = LoadOptions {
        package_paths: vec![packages.into()],
        ..Default::default()
    };
    let with = urdf::load(&file, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(with.links, load(&LoadOptions::default()).links);
}

/// A UV sphere of radius 0.5 as binary STL: `rings * segments * 2` triangles.
fn sphere_stl(rings: usize, segments: usize) -> Vec<u8> {
    let point = |r: usize, s: usize| {
        let (theta, phi) = (
            std::f32::consts::PI * r as f32 / rings as f32,
            std::f32::consts::TAU * s as f32 / segments as f32,
        );
        [
            0.5 * theta.sin() * phi.cos(),
            0.5 * theta.sin() * phi.sin(),
            0.5 * theta.cos(),
        ]
    };
    let mut triangles = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let (a, b) = (point(r, s), point(r, s + 1));
            let (c, d) = (point(r + 1, s), point(r + 1, s + 1));
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
    }
    let mut out = vec![0u8; 80];
    out.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend([0u8; 12]);
        for v in t.iter().flatten() {
            out.extend(v.to_le_bytes());
        }
        out.extend([0u8; 2]);
    }
    out
}

#[test]
#[ignore = "a measurement: run with --ignored --nocapture"]
fn print_mesh_load_cost() {
    // The mesh quadruped with every mesh replaced by one 20 000-triangle sphere: the cost of
    // reading and taking hulls at load, against the same robot with its meshes missing, and
    // what a convex decomposition of the one mesh would cost instead.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ball.stl"), sphere_stl(100, 100)).unwrap();
    let text = std::fs::read_to_string(dog()).unwrap();
    let text = ["trunk.stl", "thigh.obj", "shin.dae"]
        .iter()
        .fold(text, |t, m| {
            t.replace(&format!("package://dog_description/meshes/{m}"), "ball.stl")
        });
    let file = dir.path().join("dog.urdf");
    let median = |text: &str| {
        let mut times: Vec<f64> = (0..5)
            .map(|_| {
                let start = std::time::Instant::now();
                urdf::load_str(&file, text, &LoadOptions::default()).unwrap();
                start.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        times[2]
    };
    let with = median(&text);
    let without = median(&text.replace("ball.stl", "gone.stl"));
    let scene = rapier3d_meshloader::mesh_loader::Loader::default()
        .load(dir.path().join("ball.stl"))
        .unwrap();
    let mesh = &scene.meshes[0];
    let vertices: Vec<Vector> = mesh
        .vertices
        .iter()
        .map(|v| Vector::from_array(*v))
        .collect();
    let start = std::time::Instant::now();
    let parts = rapier3d::geometry::SharedShape::convex_decomposition(&vertices, &mesh.faces);
    let decomposition = start.elapsed().as_secs_f64();
    let n = parts.as_compound().map_or(1, |c| c.shapes().len());
    println!(
        "load with 13 hulls of a 20000-triangle mesh (read once): {with:.4} s; meshes missing: \
         {without:.4} s; one V-HACD decomposition of that mesh: {decomposition:.3} s ({n} parts)"
    );
}
