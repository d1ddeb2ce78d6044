//! A link's `<collision>` elements as primitive shapes.

use rapier3d::math::{Real, Vector};
use rapier3d_urdf::urdf_rs;

use super::super::UrdfError;
use super::super::model::{Geometry, Shape, pose_from};
use super::Ctx;

/// The primitive collision shapes of link `li` and the number of meshes skipped.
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
        if let urdf_rs::Geometry::Mesh { filename, .. } = &c.geometry {
            meshes += 1;
            ctx.warn_link(li, format!(
                "{el}: mesh \"{filename}\" is not loaded (kestrel uses primitive shapes); the link's other shapes, or a fallback, stand in"
            ));
            continue;
        }
        if let Some(g) = geometry(ctx, li, &el, &c.geometry)? {
            shapes.push(Shape {
                geometry: g,
                pose: pose_from(c.origin.xyz.0, c.origin.rpy.0),
            });
        }
    }
    Ok((shapes, meshes))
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
