//! Mass properties from collision geometry, and plausibility checks on URDF inertials.

use rapier3d::geometry::SharedShape;
use rapier3d::math::{Matrix, Pose, Real, Rotation, Vector};
use rapier3d::prelude::MassProperties;

use super::model::{Geometry, Inertial, Shape};

/// A rapier shape for a URDF primitive, and the extra rotation that makes parry's
/// y-aligned cylinders and capsules z-aligned as URDF wants.
pub(crate) fn shared_shape(g: &Geometry) -> (SharedShape, Pose) {
    let z_up = Pose::from_rotation(Rotation::from_axis_angle(
        Vector::X,
        std::f32::consts::FRAC_PI_2,
    ));
    match *g {
        Geometry::Box { half_extents } => (
            SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z),
            Pose::IDENTITY,
        ),
        Geometry::Cylinder {
            radius,
            half_length,
        } => (SharedShape::cylinder(half_length, radius), z_up),
        Geometry::Capsule {
            radius,
            half_length,
        } => (SharedShape::capsule_z(half_length, radius), Pose::IDENTITY),
        Geometry::Sphere { radius } => (SharedShape::ball(radius), Pose::IDENTITY),
    }
}

/// Mass properties of `shapes` (in the link frame) at uniform density, rescaled to `mass`.
/// With no shape, a solid sphere of `fallback_radius` at the link origin stands in.
pub(crate) fn from_shapes(shapes: &[Shape], mass: Real, fallback_radius: Real) -> Inertial {
    let mut total = MassProperties::default();
    for s in shapes {
        let (shape, extra) = shared_shape(&s.geometry);
        total += shape
            .mass_properties(1000.0)
            .transform_by(&(s.pose * extra));
    }
    if total.mass() <= 0.0 || !total.mass().is_finite() {
        total = SharedShape::ball(fallback_radius.max(0.005)).mass_properties(1000.0);
    }
    total.set_mass(mass, true);
    Inertial {
        mass,
        com: total.local_com,
        inertia: total.reconstruct_inertia_matrix(),
    }
}

/// The principal moments of a symmetric inertia matrix (via parry's eigen decomposition).
pub(crate) fn principal_moments(inertia: Matrix) -> Vector {
    MassProperties::with_inertia_matrix(Vector::ZERO, 1.0, inertia).principal_inertia()
}

/// Why an inertia tensor is not physical, if it is not: positive definite, and each
/// principal moment at most the sum of the other two (a real mass distribution).
pub(crate) fn inertia_defect(inertia: Matrix) -> Option<String> {
    let cols = inertia.to_cols_array();
    if cols.iter().any(|v| !v.is_finite()) {
        return Some("inertia is not finite".into());
    }
    let asym = (inertia - inertia.transpose()).abs().to_cols_array();
    if asym.iter().any(|v| *v > 1e-9) {
        return Some("inertia is not symmetric".into());
    }
    let p = principal_moments(inertia);
    if p.x <= 0.0 || p.y <= 0.0 || p.z <= 0.0 {
        return Some(format!(
            "inertia is not positive definite (principal moments {:.3e}, {:.3e}, {:.3e})",
            p.x, p.y, p.z
        ));
    }
    let tol = 1e-6 * (p.x + p.y + p.z);
    if p.x > p.y + p.z + tol || p.y > p.x + p.z + tol || p.z > p.x + p.y + tol {
        return Some(format!(
            "principal moments {:.3e}, {:.3e}, {:.3e} violate the triangle inequality",
            p.x, p.y, p.z
        ));
    }
    None
}

/// Why a (physical) inertia is implausible for `what` (`a link`) of characteristic size `size`
/// (m): a radius of gyration far beyond its extent, as with placeholder `1 kg m^2` on a
/// 0.1 kg part.
pub(crate) fn implausibility(inertial: &Inertial, size: Real, what: &str) -> Option<String> {
    let p = principal_moments(inertial.inertia);
    let largest = p.x.max(p.y).max(p.z);
    let gyration = (largest / inertial.mass).sqrt();
    let bound = 3.0 * size + 0.05;
    (gyration > bound).then(|| {
        format!(
            "radius of gyration {gyration:.3} m for {what} about {size:.3} m across \
             (inertia {largest:.3e} kg m^2 on {:.3} kg) is implausible",
            inertial.mass
        )
    })
}

/// Whether some mass distribution has this (symmetric) inertia: principal moments
/// non-negative, each at most the sum of the other two. Point masses, rods and plates
/// qualify although their inertia is not positive definite.
pub(crate) fn is_mass_distribution(inertia: Matrix) -> bool {
    let p = principal_moments(inertia);
    let tol = 1e-6 * (p.x.abs() + p.y.abs() + p.z.abs());
    p.min_element() >= -tol
        && p.x <= p.y + p.z + tol
        && p.y <= p.x + p.z + tol
        && p.z <= p.x + p.y + tol
}
