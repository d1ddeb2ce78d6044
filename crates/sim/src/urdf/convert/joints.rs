//! One `<joint>`'s values: origin, axis, limits, dynamics, servo limits.

use rapier3d::math::{Real, Vector};
use rapier3d_urdf::urdf_rs;

use super::super::UrdfError;
use super::super::model::{Joint, JointKind, pose_from};
use super::Ctx;

/// A position limit at least this large, yet finite, is the Gazebo/SDF spelling of "no limit"
/// (SDF writes +-1e16), not a travel.
const UNLIMITED: f64 = 1.0e6;

/// Convert and check joint `j`, already attached to the tree between `parent` and `child`.
pub(super) fn read_joint(
    ctx: &mut Ctx,
    j: &urdf_rs::Joint,
    parent: usize,
    child: usize,
) -> Result<Joint, UrdfError> {
    let el = format!("joint \"{}\"", j.name);
    ctx.finite_pose(&format!("{el} > origin"), &j.origin)?;
    let kind = joint_kind(&j.joint_type);
    let axis = axis(ctx, &el, kind, j)?;
    let limits = position_limits(ctx, &el, kind, &j.limit)?;
    let (damping, friction) = dynamics(ctx, &el, j.dynamics.as_ref())?;
    let (effort, velocity) = servo_limits(ctx, &el, kind, &j.limit)?;
    if j.mimic.is_some() {
        ctx.warnings.push(format!(
            "{el}: <mimic> is ignored; the joint moves independently"
        ));
    }
    Ok(Joint {
        name: j.name.clone(),
        kind,
        parent,
        child,
        origin: pose_from(j.origin.xyz.0, j.origin.rpy.0),
        axis,
        limits,
        effort,
        velocity,
        damping,
        friction,
        armature: None,
        position_gains: None,
        home: None,
    })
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

/// Joints that move along or about one axis (or in the plane normal to it).
fn has_axis(kind: JointKind) -> bool {
    matches!(
        kind,
        JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic | JointKind::Planar
    )
}

/// The unit axis of a joint that has one; zero for the others.
fn axis(ctx: &Ctx, el: &str, kind: JointKind, j: &urdf_rs::Joint) -> Result<Vector, UrdfError> {
    if !has_axis(kind) {
        return Ok(Vector::ZERO);
    }
    let xyz = j.axis.xyz.0;
    ctx.finite(&format!("{el} > axis"), &xyz)?;
    let a = Vector::new(xyz[0] as Real, xyz[1] as Real, xyz[2] as Real);
    if a.length() < 1e-6 {
        return Err(ctx.invalid(
            format!("{el} > axis"),
            "zero axis on a moving joint; expected a non-zero xyz",
        ));
    }
    Ok(a.normalize())
}

/// `[lower, upper]` of a revolute or prismatic joint; `None` for other kinds, and for limits
/// written as unlimited.
fn position_limits(
    ctx: &mut Ctx,
    el: &str,
    kind: JointKind,
    l: &urdf_rs::JointLimit,
) -> Result<Option<[Real; 2]>, UrdfError> {
    if !matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
        return Ok(None);
    }
    if spelled_unlimited(l) {
        ctx.warnings.push(format!(
            "{el} > limit: lower {:e}, upper {:e}: a limit this large is the SDF spelling of \
             \"unlimited\"; the joint is treated as unlimited",
            l.lower, l.upper
        ));
        return Ok(None);
    }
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
    Ok(Some([lo, hi]))
}

/// Both limits finite and at least one beyond any real travel. NaN and infinity are no
/// spelling of anything: they stay refused.
fn spelled_unlimited(l: &urdf_rs::JointLimit) -> bool {
    let values = [l.lower, l.upper];
    values.iter().all(|v| v.is_finite()) && values.iter().any(|v| v.abs() >= UNLIMITED)
}

/// `<dynamics>` damping and friction, each >= 0.
fn dynamics(
    ctx: &mut Ctx,
    el: &str,
    d: Option<&urdf_rs::Dynamics>,
) -> Result<(Real, Real), UrdfError> {
    let Some(d) = d else {
        return Ok((0.0, 0.0));
    };
    ctx.finite(&format!("{el} > dynamics"), &[d.damping, d.friction])?;
    if d.damping < 0.0 || d.friction < 0.0 {
        if !ctx.options.repair {
            return Err(ctx.invalid(
                format!("{el} > dynamics"),
                "negative damping or friction; expected >= 0",
            ));
        }
        ctx.warnings.push(format!(
            "{el} > dynamics: negative damping or friction clamped to 0 (repair)"
        ));
    }
    Ok((d.damping.max(0.0) as Real, d.friction.max(0.0) as Real))
}

/// `<limit>` effort and velocity of a joint that has an axis (negative ones read as 0).
fn servo_limits(
    ctx: &Ctx,
    el: &str,
    kind: JointKind,
    l: &urdf_rs::JointLimit,
) -> Result<(Real, Real), UrdfError> {
    if !has_axis(kind) {
        return Ok((0.0, 0.0));
    }
    ctx.finite(&format!("{el} > limit"), &[l.effort, l.velocity])?;
    Ok((l.effort.max(0.0) as Real, l.velocity.max(0.0) as Real))
}
