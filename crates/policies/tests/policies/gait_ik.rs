//! Leg IK from URDF chains: the foot reaches its target within 1 mm across the workspace.

use kestrel_config::Validate;
use kestrel_policies::gait::{GaitController, GaitLocus};
use kestrel_policies::ik::LegIk;
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedRobot};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn robot(path: &str) -> QuadrupedRobot {
    let config = QuadrupedConfig::default();
    let mut c = config.clone();
    // Corpus files carry placeholder or zero servo limits; IK does not care.
    c.servo.effort_nm = Some(1.0);
    c.servo.velocity_rad_s = Some(6.0);
    QuadrupedRobot::load(path, &c.validated().unwrap()).unwrap()
}

fn aibo() -> String {
    format!("{}/../../assets/aibo.urdf", env!("CARGO_MANIFEST_DIR"))
}

fn industrial() -> String {
    format!(
        "{}/../../assets/industrial_quadruped.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Third-party quadrupeds of the URDF corpus, from the test-data directory; none (the skip
/// printed) where `KESTREL_TEST_DATA` is unset.
fn corpus(names: &[&str]) -> Vec<String> {
    let relative: Vec<String> = names.iter().map(|n| format!("urdf-corpus/{n}")).collect();
    let relative: Vec<&str> = relative.iter().map(String::as_str).collect();
    let paths = kestrel_test_data::files(&relative).unwrap_or_default();
    paths.iter().map(|p| p.display().to_string()).collect()
}

/// Targets are the feet of random configurations in the middle of the joint ranges, so they
/// are reachable; IK starts from a different random configuration nearby.
fn check_workspace(path: &str) {
    let r = robot(path);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for leg in &r.legs.legs {
        let ik = LegIk::new(leg.chain);
        let mut worst = 0.0f32;
        for _ in 0..500 {
            let mut q = [0.0; 3];
            let mut warm = [0.0; 3];
            for k in 0..3 {
                let [lo, hi] = leg.chain.limits[k];
                let (lo, hi) = (lo.max(-1.5), hi.min(1.5));
                let mid = 0.5 * (lo + hi);
                let half = 0.4 * (hi - lo);
                q[k] = mid + half * (rng.random::<f32>() * 2.0 - 1.0);
                warm[k] = (q[k] + 0.3 * (rng.random::<f32>() * 2.0 - 1.0)).clamp(lo, hi);
            }
            let target = leg.chain.foot_position(q);
            let sol = ik.solve(target, warm);
            let reached = leg.chain.foot_position(sol.q).distance(target);
            assert!((reached - sol.error_m).abs() < 1e-4);
            worst = worst.max(reached);
        }
        assert!(worst < 1e-3, "{path} {:?}: worst {worst}", leg.position);
    }
}

#[test]
fn ik_reaches_targets_within_a_millimetre_on_aibo() {
    check_workspace(&aibo());
}

#[test]
fn ik_reaches_targets_within_a_millimetre_on_other_robots() {
    check_workspace(&industrial());
    for path in corpus(&["unitree_a1.urdf", "aibo_ers7_dkotfis.urdf"]) {
        check_workspace(&path);
    }
}

#[test]
fn ik_solution_respects_joint_limits() {
    let r = robot(&aibo());
    let leg = &r.legs.legs[0];
    let ik = LegIk::new(leg.chain);
    // Far out of reach: the best effort stays within limits.
    let sol = ik.solve(
        leg.chain.hip() + rapier3d::math::Vector::new(0.0, 0.0, -1.0),
        [0.0; 3],
    );
    for k in 0..3 {
        assert!(
            sol.q[k] >= leg.chain.limits[k][0] - 1e-6 && sol.q[k] <= leg.chain.limits[k][1] + 1e-6
        );
    }
    assert!(sol.error_m > 0.5);
}

#[test]
fn default_gait_is_within_the_workspace_of_each_robot() {
    let mut robots = vec![aibo(), industrial()];
    robots.extend(corpus(&[
        "aibo_ers7_dkotfis.urdf",
        "unitree_a1.urdf",
        "unitree_go2.urdf",
    ]));
    for path in robots {
        let r = robot(&path);
        let locus = GaitLocus::default_for(&r.legs);
        feet_reach_their_targets(&r, locus, 200, &path);
    }
}

/// Drives `r` with `locus` for `samples` control instants 1/100 of a period apart and
/// asserts every foot reaches its target within 1 mm; the joint targets of each instant.
fn feet_reach_their_targets(
    r: &QuadrupedRobot,
    locus: GaitLocus,
    samples: usize,
    label: &str,
) -> Vec<[f32; 12]> {
    let mut g = GaitController::new(&r.legs, locus).unwrap();
    (0..samples)
        .map(|i| {
            let t = locus.period * i as f32 / 100.0;
            let q = g.targets(t);
            for (l, leg) in r.legs.legs.iter().enumerate() {
                let foot = leg
                    .chain
                    .foot_position([q[3 * l], q[3 * l + 1], q[3 * l + 2]]);
                let err = foot.distance(g.foot_target(l, t));
                assert!(err < 1e-3, "{label} leg {l} t {t}: {err}");
            }
            q
        })
        .collect()
}

#[test]
fn trot_pairs_are_half_a_period_apart() {
    let r = robot(&aibo());
    let locus = GaitLocus::default();
    let g = GaitController::new(&r.legs, locus).unwrap();
    // front_left (0) with rear_right (3); front_right (1) with rear_left (2).
    for i in 0..50 {
        let t = locus.period * i as f32 / 50.0;
        let rel = |l: usize, t: f32| g.foot_target(l, t) - r.legs.legs[l].chain.hip();
        let fl = rel(0, t);
        let fr_later = rel(1, t + 0.5 * locus.period);
        assert!((fl.z - fr_later.z).abs() < 1e-5 && (fl.x - fr_later.x).abs() < 1e-5);
        let rr = rel(3, t);
        let rl_later = rel(2, t + 0.5 * locus.period);
        assert!((rr.z - rl_later.z).abs() < 1e-5);
        assert!((fl.z - rr.z).abs() < 1e-5, "diagonal pair in phase");
    }
}

#[test]
fn speed_limited_targets_never_outrun_the_limits_and_follow_slow_loci_exactly() {
    let r = robot(&aibo());
    let fast = GaitLocus {
        period: 0.16,
        locus_length: 0.07,
        ..GaitLocus::default_for(&r.legs)
    };
    // The default gait at 2.5 times its period asks at most 2.4 rad/s of any joint.
    let slow = GaitLocus {
        period: 1.25,
        ..GaitLocus::default_for(&r.legs)
    };
    let limits = [3.0; 12];
    let control_dt = 0.01;
    for (locus, should_bind) in [(fast, true), (slow, false)] {
        let mut free = GaitController::new(&r.legs, locus).unwrap();
        let mut limited = free.clone().with_target_speed_limits(limits);
        // The episode starts in the unlimited posture.
        assert_eq!(limited.starting_posture(), free.starting_posture());
        let mut previous = limited.targets(0.0);
        let _ = free.targets(0.0);
        let mut largest_gap: f32 = 0.0;
        for k in 1..=100 {
            let t = k as f32 * control_dt;
            let (q, q_free) = (limited.targets(t), free.targets(t));
            for i in 0..12 {
                let speed = (q[i] - previous[i]).abs() / control_dt;
                assert!(
                    speed <= limits[i] * 1.0001,
                    "joint {i} at {speed} rad/s, t {t}"
                );
                largest_gap = largest_gap.max((q[i] - q_free[i]).abs());
            }
            previous = q;
        }
        if should_bind {
            assert!(
                largest_gap > 0.05,
                "the fast locus was not slowed: {largest_gap}"
            );
        } else {
            assert_eq!(
                largest_gap, 0.0,
                "a locus within the limits must be followed exactly"
            );
        }
        let peak = limited.peak_target_speeds(50);
        assert!(peak.iter().all(|v| *v <= 3.0 * 1.0001), "{peak:?}");
    }
}

fn two_joint() -> String {
    format!(
        "{}/../sim/tests/fixtures/two_joint_quadruped.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn ik_solves_a_two_joint_leg_in_its_sagittal_plane() {
    // Hip pitch and knee: the foot reaches any reachable point of the leg's plane, the
    // absent abduction slot staying at 0.
    check_workspace(&two_joint());
    let r = robot(&two_joint());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for leg in &r.legs.legs {
        let ik = LegIk::new(leg.chain);
        let hip = leg.chain.hip();
        for _ in 0..200 {
            // A point of the leg's plane (through the hip, across its lateral axis) that
            // hip pitch and knee reach within their limits.
            let q = [
                0.0,
                rng.random::<f32>() * 2.0 - 1.0,
                -0.4 - 1.6 * rng.random::<f32>(),
            ];
            let target = leg.chain.foot_position(q);
            assert!((target.y - hip.y).abs() < 1e-5, "in the plane: {target:?}");
            let sol = ik.solve(target, [0.0, 0.0, -1.0]);
            assert_eq!(sol.q[0], 0.0, "the absent slot stays at 0");
            let reached = leg.chain.foot_position(sol.q).distance(target);
            assert!(
                reached < 1e-3,
                "{:?} {target:?}: {reached} {sol:?}",
                leg.position
            );
        }
    }
}

#[test]
fn the_default_gait_of_legs_without_abduction_keeps_the_feet_in_their_planes() {
    let r = robot(&two_joint());
    let locus = GaitLocus::default_for(&r.legs);
    assert_eq!(locus.locus_skew, 0.0);
    let fixed = GaitLocus::lateral_fixed(&r.legs).expect("no abduction: lateral fixed");
    assert_eq!(fixed[0], ("front_locus_y", locus.front_locus_y));
    assert_eq!(fixed[1], ("rear_locus_y", locus.rear_locus_y));
    assert!(GaitLocus::lateral_fixed(&robot(&aibo()).legs).is_none());
    for q in feet_reach_their_targets(&r, locus, 100, "two-joint") {
        for l in 0..4 {
            assert_eq!(q[3 * l], 0.0, "the absent abduction slot stays at 0");
        }
    }
}
