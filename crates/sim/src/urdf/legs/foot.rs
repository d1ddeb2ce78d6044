//! Where a leg's foot is: the link, the point and the contact radius.

use rapier3d::math::{Pose, Real, Vector};

use super::super::model::{Geometry, RobotModel};

/// Find the foot of a leg ending in the group whose head link `h` is the knee's child:
/// the foot link, the foot point in the knee frame and the contact radius. `hip` is the hip
/// in the knee frame.
pub(super) fn find_foot(
    model: &RobotModel,
    head: &[usize],
    pose: &[Pose],
    h: usize,
    hip: Vector,
    warnings: &mut Vec<String>,
) -> (usize, Vector, Real) {
    let members: Vec<usize> = (0..model.links.len()).filter(|l| head[*l] == h).collect();
    let foot_link = deepest_link(model, &members, pose, h);
    let (mut point, radius) = foot_sphere(model, pose, foot_link);
    // A foot at the knee (as in some third-party Aibo files) would make the knee useless:
    // take the end of the group's collision shapes farthest from the hip instead.
    if point.length() < 0.01 {
        let far = far_end(model, &members, pose, point, hip);
        warnings.push(format!(
            "leg ending at link \"{}\": the foot \"{}\" sits at the knee; the foot point is taken at the far end of the leg's collision shapes, {:.3} m from the knee",
            model.links[h].name,
            model.links[foot_link].name,
            far.length()
        ));
        point = far;
    }
    (foot_link, point, radius)
}

/// The member of a group farthest from its head link's origin (a leaf on ties): the foot.
fn deepest_link(model: &RobotModel, members: &[usize], pose: &[Pose], h: usize) -> usize {
    let is_leaf = |l: usize| model.child_joints(l).next().is_none();
    let mut foot_link = h;
    let mut best = -1.0;
    for &m in members {
        let d = pose[m].translation.length();
        if d > best + 1e-6 || (d > best - 1e-6 && is_leaf(m) && !is_leaf(foot_link)) {
            best = d.max(best);
            foot_link = m;
        }
    }
    foot_link
}

/// The foot point and contact radius: the centre of the foot link's (last) sphere, else
/// the link origin with a 1 cm contact.
fn foot_sphere(model: &RobotModel, pose: &[Pose], foot_link: usize) -> (Vector, Real) {
    let mut point = pose[foot_link].translation;
    let mut radius = 0.01;
    for s in &model.links[foot_link].shapes {
        if let Geometry::Sphere { radius: r } = s.geometry {
            point = pose[foot_link].transform_point(s.pose.translation);
            radius = r;
        }
    }
    (point, radius)
}

/// The extreme point of the group's collision shapes farthest from `hip` (`from` if none is
/// farther).
fn far_end(
    model: &RobotModel,
    members: &[usize],
    pose: &[Pose],
    from: Vector,
    hip: Vector,
) -> Vector {
    let mut far = from;
    for &m in members {
        for s in &model.links[m].shapes {
            for e in s.geometry.extreme_points() {
                let p = pose[m].transform_point(s.pose.transform_point(e));
                if p.distance(hip) > far.distance(hip) + 1e-6 {
                    far = p;
                }
            }
        }
    }
    far
}
