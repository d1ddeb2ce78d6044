//! A link's `<collision>` elements as shapes: primitives, and meshes as convex hulls
//! ([`meshes`](super::meshes)).

use rapier3d::math::{Real, Vector};
use rapier3d_urdf::urdf_rs;

use super::super::UrdfError;
use super::super::model::{Geometry, Shape, pose_from};
use super::Ctx;
use super::meshes::MeshProblem;

/// The collision shapes of link `li` and the number of meshes skipped.
pub(super) fn read_collisions(
    ctx: &mut Ctx,
    li: usize,
    l: &urdf_rs::Link,
) -> Result<(Vec<Shape>, usize), UrdfError> {
    let mut shapes = Vec::new();
    let mut meshes = 0;
    for (ci, c) in l.collision.iter().enumerate() {
        let el = format!("link \"{}\" > collision[{ci}]", l.name);
        ctx.finite_pose(&format!("{el} > origin"), &c.origin)?;
        let pose = pose_from(c.origin.xyz.0, c.origin.rpy.0);
        if let urdf_rs::Geometry::Mesh { filename, scale } = &c.geometry {
            let hulls = mesh_hulls(ctx, li, &el, filename, scale.map(|s| s.0))?;
            meshes += usize::from(hulls.is_empty());
            shapes.extend(hulls.into_iter().map(|geometry| Shape { geometry, pose }));
            continue;
        }
        if let Some(g) = geometry(ctx, li, &el, &c.geometry)? {
            shapes.push(Shape { geometry: g, pose });
        }
    }
    Ok((shapes, meshes))
}

/// The convex hulls of a `<mesh>`; none (with a warning) where the file is missing, is no
/// mesh kestrel reads, or has no volume. A file that does not parse is refused, or (repair)
/// skipped.
fn mesh_hulls(
    ctx: &mut Ctx,
    li: usize,
    element: &str,
    filename: &str,
    scale: Option<[f64; 3]>,
) -> Result<Vec<Geometry>, UrdfError> {
    let scale = scale.unwrap_or([1.0; 3]);
    ctx.finite(&format!("{element} > geometry > mesh scale"), &scale)?;
    let why = match ctx.meshes.hulls(filename, scale) {
        Ok(hulls) => {
            let hulls = hulls.into_iter().map(|hull| Geometry::ConvexHull { hull });
            return Ok(hulls.collect());
        }
        Err(MeshProblem::Missing(why) | MeshProblem::Unusable(why)) => why,
        Err(MeshProblem::Corrupt(why)) if !ctx.options.repair => {
            return Err(ctx.invalid(
                format!("{element} > geometry > mesh"),
                format!(
                    "mesh \"{filename}\" does not read: {why}; expected an STL, OBJ or COLLADA file"
                ),
            ));
        }
        Err(MeshProblem::Corrupt(why)) => format!("{why} (skipped: repair)"),
    };
    ctx.warn_link(
        li,
        format!(
            "{element}: mesh \"{filename}\" is not loaded ({why}); the link's other shapes, or a fallback, stand in"
        ),
    );
    Ok(Vec::new())
}

/// A primitive, or `None` for an empty `<geometry/>`, a mesh, or (repair) a degenerate size.
fn geometry(
    ctx: &mut Ctx,
    li: usize,
    element: &str,
    g: &urdf_rs::Geometry,
) -> Result<Option<Geometry>, UrdfError> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            // urdf-rs and rapier-urdf use an all-zero box for an empty <geometry/>.
            if size.0 == [0.0; 3] {
                return Ok(None);
            }
            positive_sizes(ctx, li, element, &size.0)?.then_some(Geometry::Box {
                half_extents: Vector::new(size[0] as Real, size[1] as Real, size[2] as Real) * 0.5,
            })
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            positive_sizes(ctx, li, element, &[*radius, *length])?.then_some(Geometry::Cylinder {
                radius: *radius as Real,
                half_length: *length as Real * 0.5,
            })
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            positive_sizes(ctx, li, element, &[*radius, *length])?.then_some(Geometry::Capsule {
                radius: *radius as Real,
                half_length: *length as Real * 0.5,
            })
        }
        urdf_rs::Geometry::Sphere { radius } => positive_sizes(ctx, li, element, &[*radius])?
            .then_some(Geometry::Sphere {
                radius: *radius as Real,
            }),
        urdf_rs::Geometry::Mesh { .. } => None,
    })
}

/// Whether a shape's sizes are all positive; a non-positive one is refused, or (repair) the
/// shape is dropped.
fn positive_sizes(
    ctx: &mut Ctx,
    li: usize,
    element: &str,
    sizes: &[f64],
) -> Result<bool, UrdfError> {
    ctx.finite(element, sizes)?;
    if sizes.iter().all(|v| *v > 0.0) {
        return Ok(true);
    }
    if !ctx.options.repair {
        return Err(ctx.invalid(
            element,
            format!("non-positive size {sizes:?}; expected positive sizes"),
        ));
    }
    ctx.warn_link(
        li,
        format!("{element}: non-positive size {sizes:?}; shape dropped (repair)"),
    );
    Ok(false)
}
