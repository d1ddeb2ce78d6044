//! Mass properties from collision geometry, and plausibility checks on URDF inertials.

use rapier3d::geometry::SharedShape;
use rapier3d::math::{Matrix, Pose, Real, Rotation, Vector};
use rapier3d::prelude::MassProperties;

use super::model::{Geometry, Inertial, Shape};

/// A rapier shape for a URDF collision geometry, and the extra rotation that makes parry's
/// y-aligned cylinders and capsules z-aligned as URDF wants.
pub(crate) fn shared_shape(g: &Geometry) -> (SharedShape, Pose) {
    let z_up = Pose::from_rotation(Rotation::from_axis_angle(
        Vector::X,
        std::f32::consts::FRAC_PI_2,
    ));
    match g {
        Geometry::Box { half_extents } => (
            SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z),
            Pose::IDENTITY,
        ),
        Geometry::Cylinder {
            radius,
            half_length,
        } => (SharedShape::cylinder(*half_length, *radius), z_up),
        Geometry::Capsule {
            radius,
            half_length,
        } => (
            SharedShape::capsule_z(*half_length, *radius),
            Pose::IDENTITY,
        ),
        Geometry::Sphere { radius } => (SharedShape::ball(*radius), Pose::IDENTITY),
        Geometry::ConvexHull { hull } => (SharedShape(hull.clone()), Pose::IDENTITY),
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

/// Whether the (symmetric) inertia has no negative principal moment. Such a tensor may still
/// miss the triangle inequality (a sensor's CAD slip, a placeholder): whether that matters is
/// judged on the rigid body it belongs to. A negative moment is no mass distribution's.
pub(crate) fn is_positive_semidefinite(inertia: Matrix) -> bool {
    // Every principal minor non-negative (Sylvester's criterion for semi-definiteness), each
    // to a tolerance of its degree: the eigen decomposition clamps negative moments to zero,
    // so it cannot tell.
    let a = inertia.to_cols_array_2d();
    let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
    let tol = 1e-6;
    let minor = |i: usize, j: usize| a[i][i] * a[j][j] - a[i][j] * a[j][i];
    (0..3).all(|i| a[i][i] >= -tol * scale)
        && [(0, 1), (0, 2), (1, 2)]
            .iter()
            .all(|&(i, j)| minor(i, j) >= -tol * scale * scale)
        && inertia.determinant() >= -tol * scale * scale * scale
}

/// The largest relative miss of the triangle inequality the loader balances by default:
/// `(largest - (sum of the other two)) / largest` up to 10%. CAD exports miss it by a few
/// percent (rounded products of inertia, a part's density changed after export); a miss
/// beyond this is a different tensor, not a rounding slip, and is refused.
pub(crate) const BALANCE_MARGIN: Real = 0.10;

/// How far a positive semi-definite inertia misses the triangle inequality, relative to its
/// largest principal moment: 0 where it holds.
pub(crate) fn triangle_miss(inertia: Matrix) -> Real {
    let p = principal_moments(inertia);
    let largest = p.max_element();
    if largest <= 0.0 {
        return 0.0;
    }
    ((largest - (p.x + p.y + p.z - largest)) / largest).max(0.0)
}

/// The nearest inertia (in the Frobenius norm) whose principal moments satisfy the triangle
/// inequality, and the change made to get there (add it to the tensor).
///
/// The set of such tensors depends on the principal moments alone and is convex, so the
/// nearest one keeps the principal axes (Lewis, on spectral sets) and its moments are the
/// Euclidean projection of `(a, b, c)`, `c` the largest, onto `c <= a + b`: each moment moves
/// by a third of the excess, `a` and `b` up, `c` down. Mass and centre of mass are unchanged.
pub(crate) fn nearest_physical(inertia: Matrix) -> Matrix {
    let props = MassProperties::with_inertia_matrix(Vector::ZERO, 1.0, inertia);
    let p = props.principal_inertia();
    let largest = p.max_element();
    let excess = largest - (p.x + p.y + p.z - largest);
    if excess <= 0.0 {
        return Matrix::ZERO;
    }
    let third = excess / 3.0;
    let shift = |moment: Real| if moment == largest { -third } else { third };
    let delta = Vector::new(shift(p.x), shift(p.y), shift(p.z));
    let r = Matrix::from_quat(props.principal_inertia_local_frame);
    r * Matrix::from_diagonal(delta) * r.transpose()
}
