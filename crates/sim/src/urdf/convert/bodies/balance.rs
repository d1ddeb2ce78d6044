//! The two repairs made by default, because what they change is below what the file can
//! mean: the placeholder inertia of a link of negligible mass inside a rigid body (the KDL
//! root's all-`1e-6` tensor), and a body's inertia that misses the triangle inequality by a
//! CAD export's rounding (MuJoCo's `balanceinertia` exists for it).

use rapier3d::math::{Matrix, Real};

use super::super::super::UrdfError;
use super::super::super::inertia::{self, BALANCE_MARGIN};
use super::super::Ctx;
use super::super::mass::WrittenMass;
use super::{Body, Member};

/// A link lighter than this fraction of its rigid body is a frame with a placeholder mass:
/// its mass is kept, its inertia (often not physical) is not simulated.
pub(super) const NEGLIGIBLE_MASS_FRACTION: Real = 1e-4;

impl Body<'_> {
    /// Links of negligible mass whose inertia is not physical, in a body of several links:
    /// point masses, with a warning each. A physical inertia on such a link is kept as it is.
    pub(super) fn settle_negligible(&self, ctx: &mut Ctx, members: &mut [Member]) {
        if self.members.len() < 2 {
            return;
        }
        let body_mass: Real = members
            .iter()
            .filter_map(|m| m.inertial)
            .map(|i| i.mass)
            .sum();
        for m in members.iter_mut().filter(|m| !m.settled) {
            let WrittenMass::Tensor {
                degenerate: Some(defect),
                ..
            } = &self.links[m.link].mass
            else {
                continue;
            };
            let Some(inertial) = m.inertial.as_mut() else {
                continue;
            };
            if inertial.mass >= NEGLIGIBLE_MASS_FRACTION * body_mass {
                continue;
            }
            inertial.inertia = Matrix::ZERO;
            m.settled = true;
            ctx.warn_link(
                m.link,
                format!(
                    "link \"{}\" > inertial > inertia: {defect}; accepted as a point mass: its \
                     mass {:.3e} kg is below {NEGLIGIBLE_MASS_FRACTION:e} of the {body_mass:.4} kg \
                     rigid body of links fixed to \"{}\", so it contributes its mass and none of \
                     this inertia",
                    self.links[m.link].name, inertial.mass, self.links[self.head].name
                ),
            );
        }
    }

    /// The body's merged inertia, where it misses the triangle inequality: moved to the
    /// nearest physical inertia when the miss is at most [`BALANCE_MARGIN`], with a warning
    /// naming the link that carries the change and how large it is; beyond it refused, or
    /// (repair) the links at fault recomputed from their geometry.
    pub(super) fn balance_triangle(
        &self,
        ctx: &mut Ctx,
        members: &mut [Member],
    ) -> Result<(), UrdfError> {
        let merged = self.merged(members).reconstruct_inertia_matrix();
        let miss = inertia::triangle_miss(merged);
        // The same relative tolerance as the check that flagged it.
        if miss <= 3e-6 {
            return Ok(());
        }
        let culprits = self.culprits(members);
        let Some(&carrier) = culprits.first() else {
            return Ok(());
        };
        let name = &self.links[members[carrier].link].name;
        let el = format!("link \"{name}\" > inertial > inertia");
        let p = inertia::principal_moments(merged);
        let of_body = if self.members.len() > 1 {
            format!(
                " of the rigid body of links fixed to \"{}\"",
                self.links[self.head].name
            )
        } else {
            String::new()
        };
        let what = format!(
            "principal moments {:.3e}, {:.3e}, {:.3e}{of_body} miss the triangle inequality by {:.1}%",
            p.x,
            p.y,
            p.z,
            100.0 * miss
        );
        if miss <= BALANCE_MARGIN {
            let change = inertia::nearest_physical(merged);
            let to_link = Matrix::from_quat(self.pose[members[carrier].link].rotation);
            if let Some(i) = members[carrier].inertial.as_mut() {
                i.inertia += to_link.transpose() * change * to_link;
            }
            let relative = frobenius(change) / frobenius(merged);
            ctx.warn_link(
                members[carrier].link,
                format!(
                    "{el}: {what}; moved to the nearest physical inertia (relative change {:.2}%; \
                     misses up to {:.0}% are balanced, as MuJoCo's balanceinertia does)",
                    100.0 * relative,
                    100.0 * BALANCE_MARGIN
                ),
            );
            return Ok(());
        }
        if !ctx.options.repair {
            return Err(ctx.invalid(
                el,
                format!(
                    "{what}, beyond the {:.0}% the loader balances; expected a physical inertia \
                     (or use repair)",
                    100.0 * BALANCE_MARGIN
                ),
            ));
        }
        for c in culprits {
            let m = &mut members[c];
            let mass = m.inertial.map_or(0.0, |i| i.mass);
            m.inertial = Some(self.recompute(ctx, m.link, &m.extent, mass, &what));
            m.settled = true;
        }
        Ok(())
    }

    /// The members (indices into `members`) whose own written inertia misses the triangle
    /// inequality, heaviest first: a sum of physical inertias is physical, so the body's miss
    /// is theirs.
    fn culprits(&self, members: &[Member]) -> Vec<usize> {
        let mut out: Vec<usize> = (0..members.len())
            .filter(|&i| {
                !members[i].settled
                    && members[i]
                        .inertial
                        .is_some_and(|x| inertia::triangle_miss(x.inertia) > 3e-6)
            })
            .collect();
        let mass = |i: usize| members[i].inertial.map_or(0.0, |x| x.mass);
        out.sort_by(|a, b| mass(*b).total_cmp(&mass(*a)));
        out
    }
}

fn frobenius(m: Matrix) -> Real {
    m.to_cols_array().iter().map(|v| v * v).sum::<Real>().sqrt()
}
