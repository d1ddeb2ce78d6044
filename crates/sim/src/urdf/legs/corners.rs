//! Which way is forward, and which corner of the body each leg sits at.

use rapier3d::math::Vector;

use super::super::model::RobotModel;
use super::candidates::Candidate;
use super::names::named_end;
use super::{BodyFrame, ForwardAxis, Leg, LegPosition, NotAQuadruped};

/// The walking direction in the base frame, as configured or found.
pub(super) fn forward_direction(
    model: &RobotModel,
    forward: ForwardAxis,
    candidates: &[Candidate],
    centre: Vector,
) -> Vector {
    match forward {
        ForwardAxis::PlusX => Vector::X,
        ForwardAxis::MinusX => -Vector::X,
        ForwardAxis::PlusY => Vector::Y,
        ForwardAxis::MinusY => -Vector::Y,
        ForwardAxis::Auto => auto_forward(model, candidates, centre),
    }
}

/// [`ForwardAxis::Auto`]: the long axis of the hips' rectangle, pointing to the legs named
/// front where the names say so, else towards positive x or y.
fn auto_forward(model: &RobotModel, candidates: &[Candidate], centre: Vector) -> Vector {
    // The spread of the hips along x and y: legs are further apart front to back.
    let (mut sx, mut sy) = (0.0f32, 0.0f32);
    for c in candidates {
        let d = c.chain.hip() - centre;
        sx += d.x.abs();
        sy += d.y.abs();
    }
    let axis = if sx >= sy { Vector::X } else { Vector::Y };
    // The sign from the legs' names, where they all say front or rear, two each.
    let ends: Vec<Option<bool>> = candidates
        .iter()
        .map(|c| named_end(model, c.joints))
        .collect();
    let named_front: Vec<Vector> = candidates
        .iter()
        .zip(&ends)
        .filter(|(_, e)| **e == Some(true))
        .map(|(c, _)| c.chain.hip())
        .collect();
    let along = (named_front.iter().fold(Vector::ZERO, |a, b| a + *b) * 0.5 - centre).dot(axis);
    let decisive = ends.iter().all(Option::is_some) && named_front.len() == 2;
    if decisive && along < 0.0 { -axis } else { axis }
}

/// Put each of the four legs at the corner of the body its hip sits at; two at one corner
/// is refused.
pub(super) fn assign_corners(
    candidates: Vec<Candidate>,
    frame: &BodyFrame,
    centre: Vector,
) -> Result<[Leg; 4], NotAQuadruped> {
    let mut slots: [Option<Leg>; 4] = [None, None, None, None];
    for c in candidates {
        let d = c.chain.hip() - centre;
        let front = d.dot(frame.forward) > 0.0;
        let is_left = d.dot(frame.left) > 0.0;
        let position = match (front, is_left) {
            (true, true) => LegPosition::FrontLeft,
            (true, false) => LegPosition::FrontRight,
            (false, true) => LegPosition::RearLeft,
            (false, false) => LegPosition::RearRight,
        };
        let slot = LegPosition::ALL
            .iter()
            .position(|p| *p == position)
            .unwrap_or(0);
        if slots[slot].is_some() {
            return Err(NotAQuadruped(format!(
                "two legs sit at the {} corner; the hips do not form a rectangle around the body",
                position.name()
            )));
        }
        slots[slot] = Some(Leg {
            position,
            joints: c.joints,
            foot_link: c.foot_link,
            foot_radius: c.foot_radius,
            chain: c.chain,
        });
    }
    let [Some(a), Some(b), Some(c), Some(d)] = slots else {
        return Err(NotAQuadruped(
            "the four legs do not occupy the four corners of the body".into(),
        ));
    };
    Ok([a, b, c, d])
}
