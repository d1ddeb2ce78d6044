//! A body's geoms as URDF collisions, and its `<inertial>` (or its geoms' mass) as a URDF
//! inertial, both in the body's link frame.

use mjcf_rs::Pose as MPose;
use mjcf_rs::body::{Body, Geom, GeomType, InertiaSpec};
use mjcf_rs::compiler::InertiaFromGeom;
use mjcf_rs::glam::{DMat3, DQuat, DVec3};
use rapier3d::math::Real;
use rapier3d::prelude::MassProperties;
use rapier3d_urdf::urdf_rs;

use super::tree::{Translator, urdf_pose};
use crate::urdf::UrdfError;

/// A geom that collides with something: MuJoCo's visual geoms have `contype` and
/// `conaffinity` both 0.
fn collides(g: &Geom) -> bool {
    g.contype != 0 || g.conaffinity != 0
}

/// The colliding geoms of body `id` (named `name`) as URDF collisions, moved by `to_link`.
pub(super) fn collisions(
    t: &mut Translator,
    id: usize,
    body: &Body,
    name: &str,
    to_link: &MPose,
) -> Result<Vec<urdf_rs::Collision>, UrdfError> {
    let mut out = Vec::new();
    for (gi, g) in body.geoms.iter().enumerate() {
        if !collides(g) {
            continue;
        }
        let el = geom_element(name, gi, g);
        if let Some((geometry, pose)) = geometry(t, id, &el, g)? {
            out.push(urdf_rs::Collision {
                name: g.name.clone(),
                origin: urdf_pose(&(*to_link * pose)),
                geometry,
            });
        }
    }
    Ok(out)
}

fn geom_element(body: &str, index: usize, g: &Geom) -> String {
    match &g.name {
        Some(n) => format!("body \"{body}\" > geom \"{n}\""),
        None => format!("body \"{body}\" > geom[{index}]"),
    }
}

/// A geom's size and pose after `fromto` (which sets a capsule's, cylinder's or box's
/// half-length along the segment and centres it there).
fn sized(g: &Geom) -> ([f64; 3], MPose) {
    let Some(ft) = g.fromto else {
        return (g.size, g.pose);
    };
    let (p1, p2) = (
        DVec3::new(ft[0], ft[1], ft[2]),
        DVec3::new(ft[3], ft[4], ft[5]),
    );
    let dir = p2 - p1;
    let len = dir.length();
    let rot = if len <= 1e-15 {
        DQuat::IDENTITY
    } else {
        DQuat::from_rotation_arc(DVec3::Z, dir / len)
    };
    let mut size = g.size;
    match g.type_ {
        GeomType::Capsule | GeomType::Cylinder => size[1] = 0.5 * len,
        GeomType::Box => size[2] = 0.5 * len,
        _ => {}
    }
    (size, MPose::from_parts((p1 + p2) * 0.5, rot))
}

/// The URDF geometry of a geom, in the body frame; `None` for what has no collision shape
/// in kestrel (a plane, a height field), with a warning.
fn geometry(
    t: &mut Translator,
    id: usize,
    el: &str,
    g: &Geom,
) -> Result<Option<(urdf_rs::Geometry, MPose)>, UrdfError> {
    let (s, pose) = sized(g);
    let geometry = match g.type_ {
        GeomType::Sphere => urdf_rs::Geometry::Sphere { radius: s[0] },
        GeomType::Capsule => urdf_rs::Geometry::Capsule {
            radius: s[0],
            length: 2.0 * s[1],
        },
        GeomType::Cylinder => urdf_rs::Geometry::Cylinder {
            radius: s[0],
            length: 2.0 * s[1],
        },
        GeomType::Box => urdf_rs::Geometry::Box {
            size: urdf_rs::Vec3([2.0 * s[0], 2.0 * s[1], 2.0 * s[2]]),
        },
        GeomType::Ellipsoid => {
            // The largest sphere inside it: contacts never reach beyond the ellipsoid.
            let r = s[0].min(s[1]).min(s[2]);
            t.warn(format!(
                "{el}: an ellipsoid ({} x {} x {}) collides as the sphere of its smallest \
                 semi-axis {r}",
                s[0], s[1], s[2]
            ));
            urdf_rs::Geometry::Sphere { radius: r }
        }
        GeomType::Mesh => return Ok(mesh(t, el, g).map(|m| (m, pose))),
        GeomType::Plane | GeomType::Hfield | GeomType::Sdf => {
            t.warn(format!(
                "{el}: a {:?} geom on body {id} has no collision shape in kestrel; left out",
                g.type_
            ));
            return Ok(None);
        }
    };
    Ok(Some((geometry, pose)))
}

/// A mesh geom as a URDF mesh with its file found through `meshdir` (or `assetdir`).
fn mesh(t: &mut Translator, el: &str, g: &Geom) -> Option<urdf_rs::Geometry> {
    let asset = g.mesh.as_deref().and_then(|n| t.model().assets.mesh(n));
    let Some(asset) = asset else {
        t.warn(format!(
            "{el}: mesh {:?} is not declared in <asset>; left out",
            g.mesh
        ));
        return None;
    };
    let Some(path) = t.model().resolve_mesh_file(asset, t.base()) else {
        t.warn(format!("{el}: mesh {:?} has no file; left out", g.mesh));
        return None;
    };
    Some(urdf_rs::Geometry::Mesh {
        filename: path.display().to_string(),
        scale: Some(urdf_rs::Vec3(asset.scale)),
    })
}

/// Body's mass properties as a URDF inertial in its link frame: the `<inertial>`, or where
/// there is none (or `inertiafromgeom="true"`) its geoms' at their density or mass.
pub(super) fn inertial(
    t: &mut Translator,
    body: &Body,
    name: &str,
    to_link: &MPose,
) -> Result<urdf_rs::Inertial, UrdfError> {
    let from_geoms = match t.model().compiler.inertia_from_geom {
        InertiaFromGeom::True => true,
        InertiaFromGeom::False => false,
        InertiaFromGeom::Auto => body.inertial.is_none(),
    };
    let (mass, com, tensor) = if from_geoms {
        match geoms_mass(t, body, name) {
            Some(m) => m,
            None => return Ok(urdf_rs::Inertial::default()),
        }
    } else {
        let Some(i) = &body.inertial else {
            return Ok(urdf_rs::Inertial::default());
        };
        let r = DMat3::from_quat(i.pose.rotation);
        let local = match i.inertia {
            InertiaSpec::Diagonal(d) => DMat3::from_diagonal(DVec3::from_array(d)),
            InertiaSpec::Full([xx, yy, zz, xy, xz, yz]) => {
                DMat3::from_cols_array(&[xx, xy, xz, xy, yy, yz, xz, yz, zz])
            }
        };
        (i.mass, i.pose.translation, r * local * r.transpose())
    };
    // A shift of the frame moves the centre of mass, not the tensor about it.
    let com = to_link.transform_point(com);
    let c = tensor.to_cols_array();
    Ok(urdf_rs::Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3(com.to_array()),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: mass },
        inertia: urdf_rs::Inertia {
            ixx: c[0],
            ixy: c[3],
            ixz: c[6],
            iyy: c[4],
            iyz: c[7],
            izz: c[8],
        },
    })
}

/// The mass, centre of mass and inertia about it (body frame) of a body's geoms, as
/// MuJoCo's `inertiafromgeom` computes them: every geom with its `mass`, or its `density`
/// (the compiler's, 1000 kg/m^3, by default) times its volume. Meshes are left out (their
/// volume is not computed here), with a warning; `None` where nothing has mass.
fn geoms_mass(t: &mut Translator, body: &Body, name: &str) -> Option<(f64, DVec3, DMat3)> {
    let density = t.model().compiler.inertia_density;
    let mut total = MassProperties::default();
    for (gi, g) in body.geoms.iter().enumerate() {
        let (s, pose) = sized(g);
        let s = s.map(|v| v as Real);
        use rapier3d::geometry::SharedShape;
        let shape = match g.type_ {
            GeomType::Sphere => SharedShape::ball(s[0]),
            GeomType::Capsule => SharedShape::capsule_z(s[1], s[0]),
            GeomType::Cylinder => SharedShape::cylinder(s[1], s[0]),
            GeomType::Box => SharedShape::cuboid(s[0], s[1], s[2]),
            GeomType::Ellipsoid => SharedShape::ball(s[0].min(s[1]).min(s[2])),
            _ => {
                if g.type_ == GeomType::Mesh && g.mass != Some(0.0) {
                    let el = geom_element(name, gi, g);
                    t.warn(format!(
                        "{el}: the body has no <inertial>; this mesh's mass is not derived \
                         (only primitive geoms' is)"
                    ));
                }
                continue;
            }
        };
        let unit = shape.mass_properties(1.0);
        let mut mp = match (g.mass, g.density) {
            (Some(m), _) if unit.mass() > 0.0 => shape.mass_properties(m as Real / unit.mass()),
            (_, Some(d)) => shape.mass_properties(d as Real),
            _ => shape.mass_properties(density as Real),
        };
        if g.type_ == GeomType::Cylinder {
            // rapier's cylinders are along y, MuJoCo's along z.
            let to_z = rapier3d::math::Rotation::from_axis_angle(
                rapier3d::math::Vector::X,
                std::f32::consts::FRAC_PI_2,
            );
            mp = mp.transform_by(&rapier3d::math::Pose::from_rotation(to_z));
        }
        total += mp.transform_by(&to_rapier(&pose));
    }
    if total.mass() <= 0.0 {
        return None;
    }
    t.warn(format!(
        "body \"{name}\": mass {:.4} kg and inertia derived from its geoms (no <inertial>)",
        total.mass()
    ));
    let m = total.reconstruct_inertia_matrix().to_cols_array();
    Some((
        f64::from(total.mass()),
        DVec3::from_array(total.local_com.to_array().map(f64::from)),
        DMat3::from_cols_array(&m.map(f64::from)),
    ))
}

fn to_rapier(p: &MPose) -> rapier3d::math::Pose {
    let t = p.translation.as_vec3();
    let q = p.rotation.as_quat();
    rapier3d::math::Pose::from_parts(
        rapier3d::math::Vector::new(t.x, t.y, t.z),
        rapier3d::math::Rotation::from_xyzw(q.x, q.y, q.z, q.w),
    )
}
