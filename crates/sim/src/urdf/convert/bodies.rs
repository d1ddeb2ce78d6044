//! Mass and inertia judged per rigid body: the links joined by fixed joints, merged as every
//! simulator merges them. Whether a zero mass or a point-mass inertia is a problem depends on
//! the body, not on the link that happens to carry it: the KDL idiom puts a body's geometry on
//! a massless root link and its mass on a child fixed to it.

use rapier3d::math::{Pose, Real, Vector};
use rapier3d::prelude::MassProperties;

use super::super::UrdfError;
use super::super::inertia;
use super::super::model::{Inertial, Joint, JointKind, Shape, groups_joined_by};
use super::mass::WrittenMass;
use super::{Ctx, LinkDraft};

mod balance;

/// Each link's mass properties, judged with the rigid body it belongs to.
pub(super) fn judge(
    ctx: &mut Ctx,
    links: &[LinkDraft],
    joints: &[Joint],
    root: usize,
) -> Result<Vec<Option<Inertial>>, UrdfError> {
    let (head, pose) = groups_joined_by(joints, links.len(), root, |j| j.kind == JointKind::Fixed);
    let mut out = vec![None; links.len()];
    for h in (0..links.len()).filter(|l| head[*l] == *l) {
        let members = (0..links.len()).filter(|l| head[*l] == h).collect();
        let body = Body::new(links, joints, &pose, h, members);
        for (link, inertial) in body.judge(ctx)? {
            out[link] = inertial;
        }
    }
    Ok(out)
}

/// One rigid body of the tree.
struct Body<'a> {
    links: &'a [LinkDraft],
    joints: &'a [Joint],
    /// Each link's pose in its body's head frame.
    pose: &'a [Pose],
    /// The head link: the root, or the child of a joint that is not fixed.
    head: usize,
    /// Its links, in file order.
    members: Vec<usize>,
    /// Every member's collision shapes, in the head frame.
    shapes: Vec<Shape>,
}

/// The geometry a link's inertia is judged (and if need be recomputed) against, in the link
/// frame, and the size it gives the link.
struct Extent {
    shapes: Vec<Shape>,
    size: Real,
    /// The shapes are the body's: the link has none of its own.
    borrowed: bool,
}

/// A member link while it is judged.
struct Member {
    link: usize,
    extent: Extent,
    inertial: Option<Inertial>,
    /// Recomputed already: judged no further.
    settled: bool,
}

impl<'a> Body<'a> {
    fn new(
        links: &'a [LinkDraft],
        joints: &'a [Joint],
        pose: &'a [Pose],
        head: usize,
        members: Vec<usize>,
    ) -> Self {
        let shapes = members
            .iter()
            .flat_map(|&m| {
                links[m].shapes.iter().map(move |s| Shape {
                    geometry: s.geometry.clone(),
                    pose: pose[m] * s.pose,
                })
            })
            .collect();
        Body {
            links,
            joints,
            pose,
            head,
            members,
            shapes,
        }
    }

    /// The mass properties of each member link.
    fn judge(&self, ctx: &mut Ctx) -> Result<Vec<(usize, Option<Inertial>)>, UrdfError> {
        let mut members = self.written(ctx);
        self.settle_zero_masses(ctx)?;
        self.settle_negligible(ctx, &mut members);
        self.settle_degenerate_inertias(ctx, &mut members)?;
        self.balance_triangle(ctx, &mut members)?;
        for m in members.iter_mut().filter(|m| !m.settled) {
            if let Some(inertial) = m.inertial {
                m.inertial = Some(self.judge_plausibility(ctx, m, inertial));
            }
        }
        Ok(members.into_iter().map(|m| (m.link, m.inertial)).collect())
    }

    /// The members with their inertias as written, those to be repaired recomputed.
    fn written(&self, ctx: &mut Ctx) -> Vec<Member> {
        self.members
            .iter()
            .map(|&link| {
                let extent = self.extent(link);
                let (inertial, settled) = match &self.links[link].mass {
                    WrittenMass::Tensor { inertial, .. } => (Some(*inertial), false),
                    WrittenMass::Recompute { mass, why } => {
                        (Some(self.recompute(ctx, link, &extent, *mass, why)), true)
                    }
                    WrittenMass::Massless | WrittenMass::ZeroMass => (None, true),
                };
                Member {
                    link,
                    extent,
                    inertial,
                    settled,
                }
            })
            .collect()
    }

    /// A link's own shapes, or the body's where it has no collision element at all (a mesh
    /// is geometry of its own, if unseen); its size reaches its child joints too.
    ///
    /// A link whose body has no shapes either keeps its own reach (1 cm at least): its
    /// extent is unknown, but a placeholder such as 1 kg m^2 on 0.1 kg is still caught.
    fn extent(&self, link: usize) -> Extent {
        let own = &self.links[link].shapes;
        let shapeless = own.is_empty() && self.links[link].mesh_collisions == 0;
        let borrowed = shapeless && !self.shapes.is_empty();
        let shapes = if borrowed {
            let to_link = self.pose[link].inverse();
            self.shapes
                .iter()
                .map(|s| Shape {
                    geometry: s.geometry.clone(),
                    pose: to_link * s.pose,
                })
                .collect()
        } else {
            own.clone()
        };
        let child_origins: Vec<Vector> = self
            .joints
            .iter()
            .filter(|j| j.parent == link)
            .map(|j| j.origin.translation)
            .collect();
        Extent {
            size: link_size(&shapes, &child_origins),
            shapes,
            borrowed,
        }
    }

    /// Zero masses written with an inertia: massless where the body has mass from its other
    /// links, else refused (or, repair, made massless).
    fn settle_zero_masses(&self, ctx: &mut Ctx) -> Result<(), UrdfError> {
        let body_mass: Real = self
            .members
            .iter()
            .map(|&l| self.links[l].mass.mass())
            .sum();
        for &link in &self.members {
            if !matches!(self.links[link].mass, WrittenMass::ZeroMass) {
                continue;
            }
            let el = format!("link \"{}\" > inertial", self.links[link].name);
            let how = if body_mass > 0.0 {
                format!(
                    "treated as massless, as the rigid body of links fixed to \"{}\" has mass",
                    self.links[self.head].name
                )
            } else if ctx.options.repair {
                "treated as massless (repair)".to_string()
            } else {
                return Err(ctx.invalid(
                    format!("{el} > mass"),
                    "mass 0 is not positive; expected a positive mass (or use repair)",
                ));
            };
            ctx.warn_link(
                link,
                format!("{el}: zero mass with a non-zero inertia; {how}"),
            );
        }
        Ok(())
    }

    /// Inertias that are not physical (a point mass, a rod, a sensor's CAD slip): accepted
    /// where the merged body's inertia is physical; left to [`Self::balance_triangle`] where
    /// what is wrong with the body is the triangle inequality alone; else refused (or,
    /// repair, recomputed).
    fn settle_degenerate_inertias(
        &self,
        ctx: &mut Ctx,
        members: &mut [Member],
    ) -> Result<(), UrdfError> {
        let merged = self.merged(members);
        let merged_moments = merged.principal_inertia();
        let merged_definite = merged_moments.min_element()
            > 1e-6 * (merged_moments.x + merged_moments.y + merged_moments.z);
        let merged_physical = merged_definite
            && inertia::inertia_defect(merged.reconstruct_inertia_matrix()).is_none();
        let several = self.members.len() > 1;
        for m in members.iter_mut().filter(|m| !m.settled) {
            let WrittenMass::Tensor {
                inertial,
                degenerate: Some(defect),
            } = &self.links[m.link].mass
            else {
                continue;
            };
            let el = format!("link \"{}\" > inertial > inertia", self.links[m.link].name);
            let own = inertia::principal_moments(inertial.inertia);
            let own_definite = own.min_element() > 1e-6 * (own.x + own.y + own.z);
            if several && merged_physical {
                ctx.warn_link(
                    m.link,
                    format!(
                        "{el}: {defect}; accepted, as the rigid body of links fixed to \"{}\" has a physical inertia",
                        self.links[self.head].name
                    ),
                );
                // What is simulated is the body's inertia: the link is judged no further.
                m.settled = true;
            } else if own_definite || (several && merged_definite) {
                // Only the triangle inequality is missed: judged on the body, next.
            } else if !ctx.options.repair {
                let note = (!merged_definite).then(|| {
                    format!(
                        "principal moments {:.3e}, {:.3e}, {:.3e}",
                        merged_moments.x, merged_moments.y, merged_moments.z
                    )
                });
                return Err(ctx.invalid(
                    el,
                    format!(
                        "{defect}{}; expected a physical inertia (or use repair)",
                        self.merged_note(note.as_deref())
                    ),
                ));
            } else {
                let recomputed = self.recompute(ctx, m.link, &m.extent, inertial.mass, defect);
                m.inertial = Some(recomputed);
                m.settled = true;
            }
        }
        Ok(())
    }

    /// The merged mass properties of the members, in the head frame.
    fn merged(&self, members: &[Member]) -> MassProperties {
        let mut total = MassProperties::default();
        for m in members {
            if let Some(i) = m.inertial {
                total += MassProperties::with_inertia_matrix(i.com, i.mass, i.inertia)
                    .transform_by(&self.pose[m.link]);
            }
        }
        total
    }

    /// For a refusal: that merging did not help, where there was something to merge.
    fn merged_note(&self, merged: Option<&str>) -> String {
        match merged {
            Some(moments) if self.members.len() > 1 => {
                let names: Vec<&str> = self
                    .members
                    .iter()
                    .map(|&l| self.links[l].name.as_str())
                    .collect();
                format!(
                    ", nor is the merged inertia of the rigid body {names:?} it is fixed into ({moments})"
                )
            }
            _ => String::new(),
        }
    }

    /// A written inertia, or (`recompute_inertia`) one from the geometry where the written
    /// one is implausible for the link's extent.
    fn judge_plausibility(&self, ctx: &mut Ctx, m: &Member, inertial: Inertial) -> Inertial {
        let what = if m.extent.borrowed {
            "a link without geometry of its own, in a rigid body"
        } else {
            "a link"
        };
        let Some(why) = inertia::implausibility(&inertial, m.extent.size, what) else {
            return inertial;
        };
        if ctx.options.recompute_inertia {
            return self.recompute(ctx, m.link, &m.extent, inertial.mass, &why);
        }
        let el = format!("link \"{}\" > inertial", self.links[m.link].name);
        ctx.warn_link(
            m.link,
            format!(
                "{el}: {why}; load with recompute_inertia to derive it from the collision geometry"
            ),
        );
        inertial
    }

    /// The inertia of the link's extent at `mass`, with a warning saying why.
    fn recompute(
        &self,
        ctx: &mut Ctx,
        link: usize,
        extent: &Extent,
        mass: Real,
        why: &str,
    ) -> Inertial {
        let geometry = if extent.borrowed {
            "the collision geometry of the rigid body it is fixed into"
        } else {
            "the collision geometry"
        };
        ctx.warn_link(
            link,
            format!(
                "link \"{}\" > inertial: {why}; inertia recomputed from {geometry} at mass {mass:.4} kg",
                self.links[link].name
            ),
        );
        inertia::from_shapes(&extent.shapes, mass, extent.size * 0.5)
    }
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
