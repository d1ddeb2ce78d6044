//! The quadruped env on the project's Aibo: standing, damping, falls, divergence, config.

use kestrel_config::Validate;
use kestrel_sim::Env;
use kestrel_sim::quadruped::{
    EpisodeMetrics, Gain, QuadrupedConfig, QuadrupedEnv, QuadrupedObservation,
};
use kestrel_sim::terrain::TerrainConfig;
use kestrel_sim::urdf::ForwardAxis;

fn aibo() -> String {
    format!("{}/../../assets/aibo.urdf", env!("CARGO_MANIFEST_DIR"))
}

/// One episode of `policy` from `seed`, through the crate's episode loop.
fn run_episode(
    env: &mut QuadrupedEnv,
    seed: u64,
    mut policy: impl FnMut(&QuadrupedObservation) -> [f32; 12],
) -> EpisodeMetrics {
    kestrel_sim::run_episode(env, seed, &mut policy, &mut ()).outcome
}

fn env(config: QuadrupedConfig) -> QuadrupedEnv {
    QuadrupedEnv::from_urdf(aibo(), config.validated().unwrap()).unwrap()
}

#[test]
fn aibo_stands_still_with_zero_targets() {
    let mut e = env(QuadrupedConfig {
        episode_s: 2.0,
        ..Default::default()
    });
    assert!(e.warnings().is_empty(), "{:?}", e.warnings());
    let start = e.reset(1);
    let m = run_episode(&mut e, 1, |_| [0.0; 12]);
    assert!(!m.fell, "{m:?}");
    assert!(m.distance_m.abs() < 0.02, "{m:?}");
    let obs = e.step(&[0.0; 12]).observation;
    // Standing on straight legs: hips about a leg length above the ground.
    assert!(obs.torso_position[2] > 0.1, "{obs:?} (start {start:?})");
}

#[test]
fn floating_base_damping_stays_zero() {
    let mut e = env(QuadrupedConfig::default());
    let d = e.multibody_damping();
    assert_eq!(d.len(), 18);
    assert!(d[..6].iter().all(|v| *v == 0.0), "{d:?}");
    assert!(d[6..].iter().all(|v| (*v - 0.02).abs() < 1e-6), "{d:?}");
    e.reset(3);
    for _ in 0..50 {
        e.step(&[0.1; 12]);
    }
    let d = e.multibody_damping();
    assert!(d[..6].iter().all(|v| *v == 0.0), "{d:?}");
}

#[test]
fn tipped_past_sixty_degrees_is_a_fall() {
    for (roll, pitch) in [(61f32, 0f32), (0.0, 61.0), (0.0, -61.0), (-61.0, 0.0)] {
        let mut e = env(QuadrupedConfig::default());
        e.reset(0);
        e.tilt_torso(roll.to_radians(), pitch.to_radians());
        let s = e.step(&[0.0; 12]);
        assert!(
            s.terminated,
            "roll {roll} pitch {pitch}: {:?}",
            s.observation
        );
        assert!(e.outcome().fell);
    }
    // 30 degrees is not a fall.
    let mut e = env(QuadrupedConfig::default());
    e.reset(0);
    e.tilt_torso(30f32.to_radians(), 0.0);
    let s = e.step(&[0.0; 12]);
    assert!(!s.terminated, "{:?}", s.observation);
}

#[test]
fn nan_targets_do_not_panic_and_huge_gains_end_as_failures() {
    let mut e = env(QuadrupedConfig {
        episode_s: 1.0,
        ..Default::default()
    });
    let m = run_episode(&mut e, 0, |_| [f32::NAN; 12]);
    assert!(m.time_s > 0.0);
    let mut e = env(QuadrupedConfig {
        kp: Gain::Value(1e6),
        kd: Gain::Value(1e6),
        episode_s: 1.0,
        ..Default::default()
    });
    let m = run_episode(&mut e, 0, |obs| {
        let mut a = [0.0; 12];
        for (i, v) in a.iter_mut().enumerate() {
            *v = if ((obs.time * 50.0) as usize).is_multiple_of(2) {
                1.0
            } else {
                -1.0
            } * (i as f32 * 0.1);
        }
        a
    });
    assert!(m.time_s > 0.0, "{m:?}");
    if m.diverged {
        assert!(m.fell && m.distance_m == 0.0, "{m:?}");
    }
}

#[test]
fn reset_is_deterministic() {
    let mut e = env(QuadrupedConfig {
        episode_s: 1.0,
        terrain: TerrainConfig::Rough {
            amplitude_m: 0.01,
            cell_m: 0.05,
            size_m: 4.0,
        },
        ..Default::default()
    });
    let ctl = |o: &kestrel_sim::quadruped::QuadrupedObservation| {
        let s = (o.time * 10.0).sin() * 0.2;
        [s, 0.0, s, -s, 0.0, -s, -s, 0.0, -s, s, 0.0, s]
    };
    let a = run_episode(&mut e, 7, ctl);
    let b = run_episode(&mut e, 7, ctl);
    assert_eq!(a, b);
}

#[test]
fn config_rejects_bad_values_naming_the_key() {
    let bad = QuadrupedConfig {
        dt: -1.0,
        ..Default::default()
    };
    assert_eq!(bad.validate().unwrap_err().key, "dt");
    let bad = QuadrupedConfig {
        friction: [1.0, 0.5],
        ..Default::default()
    };
    assert_eq!(bad.validate().unwrap_err().key, "friction");
    let bad = QuadrupedConfig {
        terrain: TerrainConfig::Rough {
            amplitude_m: 0.01,
            cell_m: -0.05,
            size_m: 4.0,
        },
        ..Default::default()
    };
    assert_eq!(bad.validate().unwrap_err().key, "terrain.cell_m");
}

#[test]
fn config_deserialises_with_defaults_and_denies_unknown_keys() {
    let c: QuadrupedConfig =
        serde_json::from_str(r#"{"dt": 0.0025, "servo": {"effort_nm": 2.0}}"#).unwrap();
    assert_eq!(c.dt, 0.0025);
    assert_eq!(c.servo.effort_nm, Some(2.0));
    assert!(c.servo.enabled);
    assert_eq!(
        c.solver_iterations,
        QuadrupedConfig::default().solver_iterations
    );
    let e = serde_json::from_str::<QuadrupedConfig>(r#"{"dtt": 0.0025}"#).unwrap_err();
    assert!(e.to_string().contains("dtt"), "{e}");
    let t: QuadrupedConfig =
        serde_json::from_str(r#"{"terrain": {"kind": "rough", "amplitude_m": 0.02}}"#).unwrap();
    assert!(matches!(t.terrain, TerrainConfig::Rough { .. }));
    // configs/gait.toml documents "x" and "y" as well as the signed spellings.
    for (text, axis) in [
        ("x", ForwardAxis::PlusX),
        ("+x", ForwardAxis::PlusX),
        ("-x", ForwardAxis::MinusX),
        ("y", ForwardAxis::PlusY),
        ("-y", ForwardAxis::MinusY),
        ("auto", ForwardAxis::Auto),
    ] {
        let c: QuadrupedConfig =
            serde_json::from_str(&format!(r#"{{"forward": "{text}"}}"#)).unwrap();
        assert_eq!(c.forward, axis, "{text}");
    }
}

#[test]
fn env_can_move_to_a_worker_thread() {
    fn assert_send<T: Send>() {}
    assert_send::<QuadrupedEnv>();
    let mut e = env(QuadrupedConfig {
        episode_s: 0.5,
        ..Default::default()
    });
    let here = run_episode(&mut e, 5, |_| [0.0; 12]);
    let there = std::thread::spawn(move || run_episode(&mut e, 5, |_| [0.0; 12]))
        .join()
        .unwrap();
    assert_eq!(here, there);
}

#[test]
fn body_shapes_and_poses_follow_the_simulated_bodies() {
    let mut e = env(QuadrupedConfig::default());
    let shapes = e.body_shapes();
    assert_eq!(shapes.len(), 13);
    assert!(
        shapes.iter().all(|b| !b.shapes.is_empty()),
        "a body with nothing to draw"
    );
    let obs = e.reset(3);
    let poses = e.body_poses();
    assert!(poses.iter().all(|p| p.is_finite()));
    // The base pose places the hip centre where the observation says the torso is.
    let hips = e
        .robot()
        .legs
        .legs
        .iter()
        .map(|l| l.chain.hip())
        .fold(rapier3d::math::Vector::ZERO, |a, b| a + b)
        * 0.25;
    let centre = poses[0].transform_point(hips);
    let torso = rapier3d::math::Vector::from_array(obs.torso_position);
    assert!(centre.distance(torso) < 1e-5, "{centre:?} vs {torso:?}");
    // Each lower leg carries its foot: the foot point is near the ground at reset.
    for (l, leg) in e.robot().legs.legs.iter().enumerate() {
        let foot = poses[3 + 3 * l].transform_point(leg.chain.foot);
        assert!(foot.z - leg.foot_radius < 0.01, "leg {l}: foot at {foot:?}");
    }
}

#[test]
#[ignore]
fn print_derived_servos() {
    let mut robots = vec![
        aibo(),
        format!(
            "{}/../../assets/industrial_quadruped.urdf",
            env!("CARGO_MANIFEST_DIR")
        ),
    ];
    let corpus = kestrel_test_data::files(&[
        "urdf-corpus/unitree_a1.urdf",
        "urdf-corpus/unitree_go2.urdf",
        "urdf-corpus/stanford_pupper_v2b_floating.urdf",
        "urdf-corpus/aibo_ers7_dkotfis.urdf",
    ]);
    robots.extend(corpus.iter().flatten().map(|p| p.display().to_string()));
    for urdf in robots {
        let config = QuadrupedConfig {
            kp: Gain::Auto,
            kd: Gain::Auto,
            ..Default::default()
        }
        .validated()
        .unwrap();
        let robot = kestrel_sim::quadruped::QuadrupedRobot::load(&urdf, &config).unwrap();
        println!(
            "{urdf}: mass {:.2} leg {:.3}",
            robot.model.mass(),
            robot.legs.leg_length()
        );
        for s in &robot.servos[..3] {
            println!(
                "   effort {:.2} vel {:.2} damp {:.4} kp {:.2} kd {:.3}",
                s.effort, s.velocity, s.damping, s.kp, s.kd
            );
        }
    }
}

/// Mean absolute tracking error of the front-left hip joint, and the saturation, while it
/// swings through a 2 Hz, 0.3 rad sine (3.8 rad/s at its fastest) with the others still.
fn swing_tracking(velocity_feedforward: bool) -> (f32, f32) {
    let mut config = QuadrupedConfig {
        episode_s: 2.0,
        ..Default::default()
    };
    config.servo.velocity_feedforward = velocity_feedforward;
    let mut e = env(config);
    let target = |t: f32| 0.3 * (std::f32::consts::TAU * 2.0 * t).sin();
    let mut obs = e.reset(2);
    let (mut error, mut samples) = (0.0, 0);
    while !e.is_done() {
        let mut q = [0.0; 12];
        q[0] = target(obs.time);
        obs = e.step(&q).observation;
        if obs.time > 0.5 {
            error += (obs.joint_positions[0] - target(obs.time - 0.01)).abs();
            samples += 1;
        }
    }
    (error / samples as f32, e.outcome().saturation)
}

#[test]
fn velocity_feedforward_tracks_a_moving_target_closer() {
    let (tracking, tracking_saturation) = swing_tracking(true);
    let (position_only, position_only_saturation) = swing_tracking(false);
    // Without the reference, the damping brakes the motion and the joint lags by about
    // kd / kp times its speed; with it, only the servo's own dynamics remain.
    assert!(
        tracking < 0.6 * position_only,
        "{tracking} rad vs {position_only} rad"
    );
    assert!(tracking_saturation <= position_only_saturation);
}

#[test]
fn standing_still_costs_almost_no_work_and_walks_nowhere_on_its_heading() {
    let mut e = env(QuadrupedConfig {
        episode_s: 2.0,
        ..Default::default()
    });
    let mass = e.robot().model.mass();
    let settle = run_episode(&mut e, 1, |_| [0.0; 12]);
    // Holding a posture the servos push against gravity but barely move: under a
    // millimetre's lift of work per second.
    assert!(
        settle.positive_work_j < mass * 9.81 * 0.001 * 2.0,
        "{settle:?}"
    );
    assert!(settle.heading_distance_m.abs() < 0.02, "{settle:?}");
    assert!(settle.sideways_m.abs() < 0.02, "{settle:?}");
    assert!(settle.heading_change_rad.abs() < 0.02, "{settle:?}");
}

#[test]
fn placeholder_servos_get_a_quadruped_servos_speed_and_the_aibos_torque() {
    use kestrel_sim::quadruped::{AIBO_URDF, QuadrupedRobot, STAND_IN_SPEED};
    let config = QuadrupedConfig::default().validated().unwrap();
    let real = QuadrupedRobot::aibo(&config).unwrap();
    // The ERS-7 file's idiom: absurd torque at 0.5 rad/s on every leg joint.
    let text = AIBO_URDF.replace(
        r#"effort="1.2" velocity="6.0""#,
        r#"effort="1000" velocity="0.5""#,
    );
    let model = kestrel_sim::urdf::load_str("placeholders.urdf", &text, &config.load_options(&[]));
    let stand_in = QuadrupedRobot::from_model(model.unwrap(), &config).unwrap();
    let leg = stand_in.legs.leg_length();
    let weight_leg = stand_in.model.mass() * leg;
    for (s, r) in stand_in.servos.iter().zip(&real.servos) {
        // The file's own servo is kept; the placeholder's speed is STAND_IN_SPEED in units
        // of sqrt(g / leg length), its torque the Aibo's per weight x leg length.
        assert_eq!((r.effort, r.velocity), (1.2, 6.0));
        let speed = s.velocity / (9.81 / leg).sqrt();
        assert!((speed - STAND_IN_SPEED).abs() < 1e-4, "{s:?}");
        assert!(
            (s.effort / weight_leg - 1.2 / (1.51 * 0.1301)).abs() < 1e-3,
            "{s:?}"
        );
        assert!(s.velocity > 2.0 * r.velocity, "{s:?}");
    }
    let w = stand_in.warnings.join("\n");
    assert!(w.contains("looks like a placeholder"), "{w}");
}

#[test]
fn a_speed_no_servo_has_is_a_placeholder_too_and_a_fast_servo_is_kept() {
    use kestrel_sim::quadruped::{AIBO_URDF, MAX_PLAUSIBLE_SPEED, QuadrupedRobot, STAND_IN_SPEED};
    let config = QuadrupedConfig::default().validated().unwrap();
    let load = |velocity: &str| {
        let text = AIBO_URDF.replace(
            r#"effort="1.2" velocity="6.0""#,
            &format!(r#"effort="1.2" velocity="{velocity}""#),
        );
        let model = kestrel_sim::urdf::load_str("fast.urdf", &text, &config.load_options(&[]));
        QuadrupedRobot::from_model(model.unwrap(), &config).unwrap()
    };
    // Solo's files: 1000 rad/s (beside 1000 N m), far past any servo.
    let solo = load("1000");
    let unit = (9.81 / solo.legs.leg_length()).sqrt();
    for s in &solo.servos {
        assert!((s.velocity / unit - STAND_IN_SPEED).abs() < 1e-4, "{s:?}");
        assert_eq!(s.effort, 1.2);
    }
    let w = solo.warnings.join("\n");
    assert!(
        w.contains("velocity 1000 rad/s looks like a placeholder"),
        "{w}"
    );
    // Just inside the bound, the file's speed is the servo's.
    let fast = 0.99 * MAX_PLAUSIBLE_SPEED * unit;
    let kept = load(&fast.to_string());
    assert!(
        kept.servos.iter().all(|s| s.velocity == fast),
        "{:?}",
        kept.servos
    );
    // Without stand-ins the placeholder is refused, naming the joint and the key.
    let mut strict = QuadrupedConfig::default();
    strict.servo.replace_placeholders = false;
    let strict = strict.validated().unwrap();
    let text = AIBO_URDF.replace(
        r#"effort="1.2" velocity="6.0""#,
        r#"effort="1.2" velocity="1000""#,
    );
    let model = kestrel_sim::urdf::load_str("fast.urdf", &text, &strict.load_options(&[]));
    let err = QuadrupedRobot::from_model(model.unwrap(), &strict)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("> limit: velocity 1000 rad/s") && err.contains("servo.velocity_rad_s"),
        "{err}"
    );
}
