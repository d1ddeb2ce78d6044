//! A commanded turn bends every foot's stance along the turn's arc: the inner feet stride
//! shorter, the front and rear feet push sideways in opposite directions, and no turn leaves
//! the controller as it was, to the bit.

use kestrel_config::Validate;
use kestrel_policies::gait::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedRobot};
use kestrel_sim::urdf::Legs;
use rapier3d::math::{Real, Vector};

fn aibo_legs() -> Legs {
    let config = QuadrupedConfig::default().validated().unwrap();
    QuadrupedRobot::aibo(&config).unwrap().legs
}

/// Leg `l`'s foot moves this much (forward, left) in the walking frame over its stance,
/// from touch-down (phase 0: the leg's trot pair is half a period late) to just before
/// lift-off.
fn stance_sweep(c: &GaitController, legs: &Legs, l: usize) -> [Real; 2] {
    let locus = c.locus();
    let offset = 0.5 * legs.legs[l].position.trot_pair() as Real;
    let touch_down = (1.0 - offset).rem_euclid(1.0) * locus.period;
    let lift_off = touch_down + 0.999 * locus.duty_factor * locus.period;
    let a = legs.frame.from_base(c.foot_target(l, touch_down));
    let b = legs.frame.from_base(c.foot_target(l, lift_off));
    [b.x - a.x, b.y - a.y]
}

#[test]
fn no_turn_is_the_straight_controller_to_the_bit() {
    let legs = aibo_legs();
    let straight = GaitController::new(&legs, GaitLocus::default_for(&legs)).unwrap();
    let unturned = straight.clone().with_turn(0.0);
    for k in 0..200 {
        let t = k as Real * 0.0137;
        for l in 0..4 {
            let (a, b): (Vector, Vector) = (straight.foot_target(l, t), unturned.foot_target(l, t));
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits)
            );
        }
    }
}

#[test]
fn a_left_turn_shortens_the_left_strides_and_pushes_front_and_rear_apart() {
    let legs = aibo_legs();
    let mut locus = GaitLocus::default_for(&legs);
    locus.locus_length = 0.05;
    let straight = GaitController::new(&legs, locus).unwrap();
    // 2.5 / m: the 0.4 m circle of 0.2 m/s at 0.5 rad/s, counter-clockwise.
    let turning = straight.clone().with_turn(2.5);
    for l in 0..4 {
        let position = legs.legs[l].position;
        let [ahead0, left0] = stance_sweep(&straight, &legs, l);
        let [ahead, left] = stance_sweep(&turning, &legs, l);
        // Straight: back along the walking direction, no sideways motion to speak of.
        assert!(
            ahead0 < -0.04 && left0.abs() < 1e-4,
            "{position:?} {ahead0} {left0}"
        );
        // The inner (left) feet sweep less far back, the outer more.
        if position.is_left() {
            assert!(ahead > ahead0 + 1e-3, "{position:?} {ahead} vs {ahead0}");
        } else {
            assert!(ahead < ahead0 - 1e-3, "{position:?} {ahead} vs {ahead0}");
        }
        // The ground under the front feet moves right relative to a body turning left, and
        // under the rear feet left.
        if position.is_front() {
            assert!(left < -1e-3, "{position:?} {left}");
        } else {
            assert!(left > 1e-3, "{position:?} {left}");
        }
    }
    // A right turn mirrors it.
    let right = straight.clone().with_turn(-2.5);
    let [_, front_left] = stance_sweep(&right, &legs, 0);
    assert!(front_left > 1e-3, "{front_left}");
}
