//! A link's `<inertial>` as written, with the checks that concern the link alone. Whether a
//! zero mass or a degenerate inertia is acceptable depends on the rigid body the link is fixed
//! into, so that is left to [`super::bodies`].

use rapier3d::math::{Matrix, Real};
use rapier3d_urdf::urdf_rs;

use super::super::UrdfError;
use super::super::inertia;
use super::super::model::{Inertial, pose_from};
use super::Ctx;

/// What a link's `<inertial>` says, once the link's own checks passed.
#[derive(Clone, Debug)]
pub(super) enum WrittenMass {
    /// No `<inertial>`, or one of all zeros: a massless frame.
    Massless,
    /// A zero mass with a non-zero (finite) inertia: acceptable as massless inside a rigid
    /// body that has mass, refused (or repaired) on its own.
    ZeroMass,
    /// A positive mass with an inertia (in the link frame) that some mass distribution has.
    Tensor {
        /// The mass properties.
        inertial: Inertial,
        /// Why the inertia is not physical, where it is not: not positive definite (a point
        /// mass, a rod), or missing the triangle inequality. Judged with the rigid body: fine
        /// inside one whose merged inertia is physical, or on a link of negligible mass;
        /// balanced where the body's inertia misses the triangle inequality by a little.
        degenerate: Option<String>,
    },
    /// To be recomputed from the collision geometry at `mass` (repair), because of `why`.
    Recompute {
        /// The mass to give the link.
        mass: Real,
        /// What was wrong.
        why: String,
    },
}

impl WrittenMass {
    /// The mass it gives its link, kg.
    pub(super) fn mass(&self) -> Real {
        match self {
            WrittenMass::Massless | WrittenMass::ZeroMass => 0.0,
            WrittenMass::Tensor { inertial, .. } => inertial.mass,
            WrittenMass::Recompute { mass, .. } => *mass,
        }
    }
}

/// Read and check link `link`'s `<inertial>`.
pub(super) fn read_inertial(ctx: &Ctx, link: &urdf_rs::Link) -> Result<WrittenMass, UrdfError> {
    let el = format!("link \"{}\" > inertial", link.name);
    let i = &link.inertial;
    if is_zero_inertial(i) {
        return Ok(WrittenMass::Massless);
    }
    ctx.finite_pose(&format!("{el} > origin"), &i.origin)?;
    let mass = i.mass.value;
    let values = inertia_values(&i.inertia);
    // A non-finite inertia on a zero mass is refused, unless repair drops it with the mass.
    if mass == 0.0 && (values.iter().all(|v| v.is_finite()) || ctx.options.repair) {
        return Ok(WrittenMass::ZeroMass);
    }
    if !mass.is_finite() || mass <= 0.0 {
        return refuse_or_repair(
            ctx,
            format!("{el} > mass"),
            "a positive mass",
            // Negative or NaN: keep a small positive mass so the link stays a body.
            0.001,
            format!("mass {mass} is not positive"),
        );
    }
    let mass = mass as Real;
    if values.iter().any(|v| !v.is_finite()) {
        return refuse_or_repair(
            ctx,
            format!("{el} > inertia"),
            "a physical inertia",
            mass,
            "inertia is not finite".into(),
        );
    }
    let matrix = symmetric_matrix(&i.inertia);
    let degenerate = inertia::inertia_defect(matrix);
    if let Some(defect) = &degenerate {
        // Only a negative moment is the link's own fault: a miss of the triangle inequality
        // (a camera's CAD slip, the all-1e-6 placeholder) is judged with its rigid body.
        if !inertia::is_positive_semidefinite(matrix) {
            return refuse_or_repair(
                ctx,
                format!("{el} > inertia"),
                "a physical inertia",
                mass,
                defect.clone(),
            );
        }
    }
    Ok(WrittenMass::Tensor {
        inertial: in_link_frame(&i.origin, mass, matrix),
        degenerate,
    })
}

fn is_zero_inertial(i: &urdf_rs::Inertial) -> bool {
    i.mass.value == 0.0 && inertia_values(&i.inertia).iter().all(|v| *v == 0.0)
}

fn inertia_values(t: &urdf_rs::Inertia) -> [f64; 6] {
    [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz]
}

fn symmetric_matrix(t: &urdf_rs::Inertia) -> Matrix {
    Matrix::from_cols_array(&[
        t.ixx as Real,
        t.ixy as Real,
        t.ixz as Real,
        t.ixy as Real,
        t.iyy as Real,
        t.iyz as Real,
        t.ixz as Real,
        t.iyz as Real,
        t.izz as Real,
    ])
}

/// URDF gives the tensor in the inertial frame; express it in the link frame.
fn in_link_frame(origin: &urdf_rs::Pose, mass: Real, matrix: Matrix) -> Inertial {
    let origin = pose_from(origin.xyz.0, origin.rpy.0);
    let r = Matrix::from_quat(origin.rotation);
    Inertial {
        mass,
        com: origin.translation,
        inertia: r * matrix * r.transpose(),
    }
}

/// Refuse a bad value at `element` (expected: `expected`), or with repair have the link's
/// inertia recomputed at `mass`.
fn refuse_or_repair(
    ctx: &Ctx,
    element: String,
    expected: &str,
    mass: Real,
    why: String,
) -> Result<WrittenMass, UrdfError> {
    if !ctx.options.repair {
        return Err(ctx.invalid(
            element,
            format!("{why}; expected {expected} (or use repair)"),
        ));
    }
    Ok(WrittenMass::Recompute { mass, why })
}
