//! urdf-rs structures -> [`RobotModel`], with every check and repair the loader makes.

use std::collections::HashMap;
use std::path::Path;

use rapier3d::math::{Matrix, Real, Vector};
use rapier3d_urdf::urdf_rs;

use super::inertia;
use super::model::{Geometry, Inertial, Joint, JointKind, Link, RobotModel, Shape, pose_from};
use super::{LoadOptions, UrdfError};

struct Ctx<'a> {
    file: &'a Path,
    options: &'a LoadOptions,
    warnings: Vec<String>,
}

impl Ctx<'_> {
    fn invalid(&self, element: impl Into<String>, message: impl Into<String>) -> UrdfError {
        UrdfError::Invalid {
            file: self.file.to_path_buf(),
            element: element.into(),
            message: message.into(),
        }
    }

    fn finite(&self, element: &str, values: &[f64]) -> Result<(), UrdfError> {
        // Bounded too: a 1e30 offset is finite but overflows the simulation's f32 inertias.
        if values.iter().all(|v| v.is_finite() && v.abs() < 1.0e6) {
            Ok(())
        } else {
            Err(self.invalid(
                element,
                format!(
                    "non-finite or huge value in {values:?}; expected finite numbers below 1e6"
                ),
            ))
        }
    }
}

fn geometry(
    ctx: &mut Ctx,
    element: &str,
    g: &urdf_rs::Geometry,
) -> Result<Option<Geometry>, UrdfError> {
    let positive = |ctx: &mut Ctx, vals: &[f64]| -> Result<bool, UrdfError> {
        ctx.finite(element, vals)?;
        if vals.iter().all(|v| *v > 0.0) {
            return Ok(true);
        }
        if ctx.options.repair {
            ctx.warnings.push(format!(
                "{element}: non-positive size {vals:?}; shape dropped (repair)"
            ));
            Ok(false)
        } else {
            Err(ctx.invalid(
                element,
                format!("non-positive size {vals:?}; expected positive sizes"),
            ))
        }
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            // urdf-rs and rapier-urdf use an all-zero box for an empty <geometry/>.
            if size.0 == [0.0; 3] {
                return Ok(None);
            }
            positive(ctx, &size.0)?.then_some(Geometry::Box {
                half_extents: Vector::new(size[0] as Real, size[1] as Real, size[2] as Real) * 0.5,
            })
        }
        urdf_rs::Geometry::Cylinder { radius, length } => positive(ctx, &[*radius, *length])?
            .then_some(Geometry::Cylinder {
                radius: *radius as Real,
                half_length: *length as Real * 0.5,
            }),
        urdf_rs::Geometry::Capsule { radius, length } => positive(ctx, &[*radius, *length])?
            .then_some(Geometry::Capsule {
                radius: *radius as Real,
                half_length: *length as Real * 0.5,
            }),
        urdf_rs::Geometry::Sphere { radius } => {
            positive(ctx, &[*radius])?.then_some(Geometry::Sphere {
                radius: *radius as Real,
            })
        }
        urdf_rs::Geometry::Mesh { .. } => None,
    })
}

fn is_zero_inertial(i: &urdf_rs::Inertial) -> bool {
    let t = &i.inertia;
    i.mass.value == 0.0
        && [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz]
            .iter()
            .all(|v| *v == 0.0)
}

/// A link's characteristic size: the farthest of its shapes' extreme points and its child
/// joints' origins from the link origin.
fn link_size(shapes: &[Shape], child_origins: &[Vector]) -> Real {
    let mut r: Real = 0.0;
    for s in shapes {
        for p in s.geometry.extreme_points() {
            r = r.max(s.pose.transform_point(p).length());
        }
    }
    for o in child_origins {
        r = r.max(o.length());
    }
    r.max(0.01)
}

fn inertial(
    ctx: &mut Ctx,
    link: &urdf_rs::Link,
    shapes: &[Shape],
    size: Real,
) -> Result<Option<Inertial>, UrdfError> {
    let el = format!("link \"{}\" > inertial", link.name);
    let i = &link.inertial;
    if is_zero_inertial(i) {
        return Ok(None);
    }
    let t = &i.inertia;
    let o = &i.origin;
    ctx.finite(
        &format!("{el} > origin"),
        &[o.xyz[0], o.xyz[1], o.xyz[2], o.rpy[0], o.rpy[1], o.rpy[2]],
    )?;
    let mass = i.mass.value;
    let values = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    let recompute = |ctx: &mut Ctx, mass: Real, why: String| -> Inertial {
        ctx.warnings.push(format!(
            "{el}: {why}; inertia recomputed from the collision geometry at mass {mass:.4} kg"
        ));
        inertia::from_shapes(shapes, mass, size * 0.5)
    };
    if !mass.is_finite() || mass <= 0.0 {
        let why = format!("mass {mass} is not positive");
        if !ctx.options.repair {
            return Err(ctx.invalid(
                format!("{el} > mass"),
                format!("{why}; expected a positive mass (or use repair)"),
            ));
        }
        if mass == 0.0 {
            ctx.warnings.push(format!(
                "{el}: zero mass with a non-zero inertia; treated as massless (repair)"
            ));
            return Ok(None);
        }
        // Negative or NaN: keep a small positive mass so the link stays a body.
        return Ok(Some(recompute(ctx, 0.001, why)));
    }
    let mass = mass as Real;
    let matrix = Matrix::from_cols_array(&[
        t.ixx as Real,
        t.ixy as Real,
        t.ixz as Real,
        t.ixy as Real,
        t.iyy as Real,
        t.iyz as Real,
        t.ixz as Real,
        t.iyz as Real,
        t.izz as Real,
    ]);
    if let Some(defect) = if values.iter().all(|v| v.is_finite()) {
        inertia::inertia_defect(matrix)
    } else {
        Some("inertia is not finite".to_string())
    } {
        if !ctx.options.repair {
            return Err(ctx.invalid(
                format!("{el} > inertia"),
                format!("{defect}; expected a physical inertia (or use repair)"),
            ));
        }
        return Ok(Some(recompute(ctx, mass, defect)));
    }
    let origin = pose_from(o.xyz.0, o.rpy.0);
    // URDF gives the tensor in the inertial frame; express it in the link frame.
    let r = Matrix::from_quat(origin.rotation);
    let tensor = Inertial {
        mass,
        com: origin.translation,
        inertia: r * matrix * r.transpose(),
    };
    if let Some(why) = inertia::implausibility(&tensor, size) {
        if ctx.options.recompute_inertia {
            return Ok(Some(recompute(ctx, mass, why)));
        }
        ctx.warnings.push(format!(
            "{el}: {why}; load with recompute_inertia to derive it from the collision geometry"
        ));
    }
    Ok(Some(tensor))
}

fn joint_kind(k: &urdf_rs::JointType) -> JointKind {
    match k {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Floating => JointKind::Floating,
        urdf_rs::JointType::Planar => JointKind::Planar,
        urdf_rs::JointType::Spherical => JointKind::Spherical,
    }
}

/// Convert and validate a parsed URDF.
pub(crate) fn convert(
    file: &Path,
    robot: &urdf_rs::Robot,
    options: &LoadOptions,
) -> Result<RobotModel, UrdfError> {
    let mut ctx = Ctx {
        file,
        options,
        warnings: Vec::new(),
    };
    if robot.links.is_empty() {
        return Err(UrdfError::NoLinks {
            file: file.to_path_buf(),
            hint: String::new(),
        });
    }
    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if index.insert(l.name.as_str(), i).is_some() {
            return Err(ctx.invalid(
                format!("link \"{}\"", l.name),
                "duplicate link name; expected unique names",
            ));
        }
    }

    // Joints first: link sizes (for inertia plausibility) need the child joint origins.
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut parent_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    for j in &robot.joints {
        let el = format!("joint \"{}\"", j.name);
        let lookup = |name: &str, role: &str| {
            index.get(name).copied().ok_or_else(|| {
                ctx.invalid(
                    format!("{el} > {role}"),
                    format!("link \"{name}\" does not exist"),
                )
            })
        };
        let parent = lookup(&j.parent.link, "parent")?;
        let child = lookup(&j.child.link, "child")?;
        if parent == child {
            return Err(ctx.invalid(el, "parent and child are the same link"));
        }
        if let Some(prev) = parent_of[child] {
            return Err(ctx.invalid(
                el,
                format!(
                    "link \"{}\" already has parent joint \"{}\"; a URDF must be a tree",
                    j.child.link, robot.joints[prev].name
                ),
            ));
        }
        parent_of[child] = Some(joints.len());
        let o = &j.origin;
        ctx.finite(
            &format!("{el} > origin"),
            &[o.xyz[0], o.xyz[1], o.xyz[2], o.rpy[0], o.rpy[1], o.rpy[2]],
        )?;
        let kind = joint_kind(&j.joint_type);
        let needs_axis = matches!(
            kind,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic | JointKind::Planar
        );
        let axis = if needs_axis {
            ctx.finite(&format!("{el} > axis"), &j.axis.xyz.0)?;
            let a = Vector::new(
                j.axis.xyz[0] as Real,
                j.axis.xyz[1] as Real,
                j.axis.xyz[2] as Real,
            );
            if a.length() < 1e-6 {
                return Err(ctx.invalid(
                    format!("{el} > axis"),
                    "zero axis on a moving joint; expected a non-zero xyz",
                ));
            }
            a.normalize()
        } else {
            Vector::ZERO
        };
        let l = &j.limit;
        let limits = if matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
            ctx.finite(&format!("{el} > limit"), &[l.lower, l.upper])?;
            let (mut lo, mut hi) = (l.lower as Real, l.upper as Real);
            if lo > hi {
                ctx.warnings
                    .push(format!("{el} > limit: lower {lo} > upper {hi}; swapped"));
                std::mem::swap(&mut lo, &mut hi);
            }
            if lo == hi && kind == JointKind::Revolute {
                ctx.warnings.push(format!(
                    "{el} > limit: lower = upper = {lo}; the joint cannot move"
                ));
            }
            Some([lo, hi])
        } else {
            None
        };
        let (damping, friction) = match &j.dynamics {
            Some(d) => {
                ctx.finite(&format!("{el} > dynamics"), &[d.damping, d.friction])?;
                if d.damping < 0.0 || d.friction < 0.0 {
                    if !options.repair {
                        return Err(ctx.invalid(
                            format!("{el} > dynamics"),
                            "negative damping or friction; expected >= 0",
                        ));
                    }
                    ctx.warnings.push(format!(
                        "{el} > dynamics: negative damping or friction clamped to 0 (repair)"
                    ));
                }
                (d.damping.max(0.0) as Real, d.friction.max(0.0) as Real)
            }
            None => (0.0, 0.0),
        };
        let (effort, velocity) = if needs_axis {
            ctx.finite(&format!("{el} > limit"), &[l.effort, l.velocity])?;
            (l.effort.max(0.0) as Real, l.velocity.max(0.0) as Real)
        } else {
            (0.0, 0.0)
        };
        if j.mimic.is_some() {
            ctx.warnings.push(format!(
                "{el}: <mimic> is ignored; the joint moves independently"
            ));
        }
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            origin: pose_from(o.xyz.0, o.rpy.0),
            axis,
            limits,
            effort,
            velocity,
            damping,
            friction,
        });
    }

    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|i| parent_of[*i].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(ctx.invalid(
                "robot",
                "every link has a parent: the joints form a loop; expected a tree",
            ));
        }
        many => {
            let names: Vec<&str> = many.iter().map(|i| robot.links[*i].name.as_str()).collect();
            return Err(ctx.invalid(
                "robot",
                format!("several root links {names:?}; expected one tree"),
            ));
        }
    };
    // With one parent per link and one root, a link is in the tree iff walking up reaches
    // the root; anything else sits on a loop.
    for start in 0..robot.links.len() {
        let (mut l, mut steps) = (start, 0);
        while let Some(j) = parent_of[l] {
            l = joints[j].parent;
            steps += 1;
            if steps > robot.links.len() {
                return Err(ctx.invalid(
                    format!("link \"{}\"", robot.links[start].name),
                    "lies on a kinematic loop; expected a tree",
                ));
            }
        }
    }

    let mut links = Vec::with_capacity(robot.links.len());
    for (li, l) in robot.links.iter().enumerate() {
        let mut shapes = Vec::new();
        let mut meshes = 0;
        for (ci, c) in l.collision.iter().enumerate() {
            let el = format!("link \"{}\" > collision[{ci}]", l.name);
            let o = &c.origin;
            ctx.finite(
                &format!("{el} > origin"),
                &[o.xyz[0], o.xyz[1], o.xyz[2], o.rpy[0], o.rpy[1], o.rpy[2]],
            )?;
            if let urdf_rs::Geometry::Mesh { filename, .. } = &c.geometry {
                meshes += 1;
                ctx.warnings.push(format!(
                    "{el}: mesh \"{filename}\" is not loaded (kestrel uses primitive shapes); the link's other shapes, or a fallback, stand in"
                ));
                continue;
            }
            if let Some(g) = geometry(&mut ctx, &el, &c.geometry)? {
                shapes.push(Shape {
                    geometry: g,
                    pose: pose_from(o.xyz.0, o.rpy.0),
                });
            }
        }
        let child_origins: Vec<Vector> = joints
            .iter()
            .filter(|j| j.parent == li)
            .map(|j| j.origin.translation)
            .collect();
        let size = link_size(&shapes, &child_origins);
        let inertial = inertial(&mut ctx, l, &shapes, size)?;
        links.push(Link {
            name: l.name.clone(),
            inertial,
            shapes,
            mesh_collisions: meshes,
        });
    }

    let model = RobotModel {
        name: robot.name.clone(),
        source: file.to_path_buf(),
        links,
        joints,
        root,
        warnings: ctx.warnings,
    };
    if model.mass().is_nan() || model.mass() <= 0.0 {
        return Err(ctx_unusable(
            file,
            "the robot has no mass: no link has an <inertial> with a positive mass",
        ));
    }
    Ok(model)
}

fn ctx_unusable(file: &Path, message: &str) -> UrdfError {
    UrdfError::Unusable {
        file: file.to_path_buf(),
        message: message.into(),
    }
}
