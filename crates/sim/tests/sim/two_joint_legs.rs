//! Legs of two actuated joints (hip pitch and knee, no abduction): found, simulated with
//! their abduction slot absent (no joint, no servo, its target ignored, its observation 0).

use kestrel_config::Validate;
use kestrel_sim::Env;
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedRobot, Servo};
use kestrel_sim::urdf::{self, LoadOptions};

fn fixture() -> String {
    format!(
        "{}/tests/fixtures/two_joint_quadruped.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn legs_of_two_joints_are_four_legs_with_their_joints_named() {
    let report =
        urdf::inspect(fixture(), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let legs: Vec<(String, Vec<String>)> = report
        .legs
        .iter()
        .map(|l| (l.name.clone(), l.joints.clone()))
        .collect();
    let named = |leg: &str, end: &str| {
        (
            leg.to_owned(),
            vec![format!("{end}_hip"), format!("{end}_knee")],
        )
    };
    assert_eq!(
        legs,
        [
            named("front_left", "FL"),
            named("front_right", "FR"),
            named("rear_left", "RL"),
            named("rear_right", "RR"),
        ]
    );
}

#[test]
fn the_absent_abduction_slot_is_a_locked_hinge_with_no_servo() {
    let robot =
        QuadrupedRobot::load(fixture(), &QuadrupedConfig::default().validated().unwrap()).unwrap();
    assert!(!robot.legs.all_have_abduction());
    let slots = robot.legs.actuated_slots();
    for (i, servo) in robot.servos.iter().enumerate() {
        assert_eq!(slots[i], i % 3 != 0, "slot {i}");
        assert_eq!(servo.is_absent(), i % 3 == 0, "slot {i}: {servo:?}");
    }
    assert_eq!(robot.servos[1].effort, 12.0, "the hip pitch's URDF effort");
    for leg in &robot.legs.legs {
        let chain = leg.chain;
        assert!(chain.is_locked(0) && !chain.is_locked(1) && !chain.is_locked(2));
        // The hip is the hip pitch joint's origin, whatever the locked slot's angle.
        let pitch = &robot.model.joints[leg.joints[1].unwrap()];
        assert!(chain.hip().distance(pitch.origin.translation) < 1e-6);
        assert_eq!(chain.clamp([0.7, 0.0, -1.0])[0], 0.0);
    }
    assert_eq!(Servo::ABSENT.effort, 0.0);
}

/// One episode holding the knees bent, with `absent` in every absent slot's target.
fn standing(absent: f32) -> (kestrel_sim::quadruped::EpisodeMetrics, Vec<[f32; 12]>) {
    let config = QuadrupedConfig {
        episode_s: 1.5,
        ..Default::default()
    };
    let mut env = QuadrupedEnv::from_urdf(fixture(), config.validated().unwrap()).unwrap();
    let mut target = [0.0; 12];
    for l in 0..4 {
        target[3 * l] = absent;
        target[3 * l + 1] = 0.6;
        target[3 * l + 2] = -1.2;
    }
    env.set_initial_joints(target);
    let mut obs = vec![env.reset(5).joint_positions];
    while !env.is_done() {
        obs.push(env.step(&target).observation.joint_positions);
    }
    (env.outcome(), obs)
}

#[test]
fn the_robot_stands_and_an_absent_slot_s_target_is_ignored() {
    let (held, joints) = standing(0.0);
    assert!(!held.fell, "{held:?}");
    assert!(held.distance_m.abs() < 0.05, "{held:?}");
    // The knees hold the posture; the absent slots read 0.
    let last = joints.last().unwrap();
    for l in 0..4 {
        assert_eq!(last[3 * l], 0.0);
        assert!((last[3 * l + 2] + 1.2).abs() < 0.1, "{last:?}");
    }
    let (other, joints_other) = standing(1.0);
    assert_eq!(held, other, "an absent slot's target drives nothing");
    assert_eq!(joints, joints_other);
}

#[test]
fn the_simulated_bodies_leave_out_the_absent_slots() {
    let env = QuadrupedEnv::from_urdf(fixture(), QuadrupedConfig::default().validated().unwrap())
        .unwrap();
    let shapes = env.body_shapes();
    assert_eq!(shapes.len(), 13);
    let poses = env.body_poses();
    for l in 0..4 {
        let absent = 1 + 3 * l;
        assert!(shapes[absent].shapes.is_empty());
        assert_eq!(poses[absent], poses[0], "an absent slot sits on the base");
        assert!(!shapes[absent + 1].shapes.is_empty());
    }
    // Base and two bodies per leg on the multibody: 6 base dofs and 8 joint dofs.
    assert_eq!(env.multibody_damping().len(), 14);
}
