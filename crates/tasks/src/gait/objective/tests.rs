//! The gait objective's score, penalties, command and servo limits, and pooled worlds.

use super::*;
use kestrel_config::Validate;
use kestrel_optim::Objective;
use kestrel_policies::GaitParams;

impl GaitObjective {
    /// The max-speed score.
    fn episode_score_max(&self, episode: &GaitEpisode) -> f64 {
        self.episode_score(episode, None)
    }
}

fn objective(env: QuadrupedConfig, section: GaitObjectiveSection) -> GaitObjective {
    let env = env.validated().unwrap();
    let robot = QuadrupedRobot::aibo(&env).unwrap();
    GaitObjective::new(robot, env, GaitPolicySection::default(), section)
}

fn ran(distance_m: f32, fell: bool, saturation: f32) -> GaitEpisode {
    let m = EpisodeMetrics {
        distance_m,
        fell,
        saturation,
        foot_slip_m_s: 0.01,
        ..Default::default()
    };
    GaitEpisode::Ran(m, 0.5)
}

#[test]
fn score_is_distance_over_the_full_episode_minus_penalties() {
    let t = objective(
        QuadrupedConfig::default(),
        GaitObjectiveSection {
            fall_penalty_m_s: 0.5,
            saturation_penalty_m_s: 1.0,
            saturation_allowance: 0.1,
            slip_penalty: 2.0,
            slip_allowance_m_s: 0.03,
            servo_demand_penalty_m_s: 1.0,
            servo_demand_allowance: 0.7,
            search_episode_s: 3.0,
            scale_to_robot: false,
            ..Default::default()
        },
    );
    let s = f64::from(t.env_config().episode_s);
    // 8 s episodes: 2 m is 0.25 m/s, whether or not the episode ran to the end.
    assert!((t.episode_score_max(&ran(2.0, false, 0.05)) - 2.0 / s).abs() < 1e-9);
    assert!((t.episode_score_max(&ran(2.0, true, 0.05)) - (2.0 / s - 0.5)).abs() < 1e-9);
    // Saturation counts only above the allowance.
    let excess = f64::from(0.3f32) - 0.1;
    assert!((t.episode_score_max(&ran(2.0, false, 0.3)) - (2.0 / s - excess)).abs() < 1e-9);
    // So does slip: 0.01 m/s passes, 0.13 m/s costs 2 x 0.1.
    let slipping = EpisodeMetrics {
        distance_m: 2.0,
        foot_slip_m_s: 0.13,
        ..Default::default()
    };
    let slipping = GaitEpisode::Ran(slipping, 0.5);
    let slip = 2.0 * (f64::from(0.13f32) - 0.03);
    assert!((t.episode_score_max(&slipping) - (2.0 / s - slip)).abs() < 1e-9);
    // And a demand on the servos beyond the allowance: 0.9 costs 1 x 0.2.
    let demanding = GaitEpisode::Ran(
        EpisodeMetrics {
            distance_m: 2.0,
            ..Default::default()
        },
        0.9,
    );
    let demand = f64::from(0.9f32) - 0.7;
    assert!((t.episode_score_max(&demanding) - (2.0 / s - demand)).abs() < 1e-9);
    let invalid = GaitEpisode::Invalid(t.controller(&[f64::NAN; 12]).unwrap_err());
    assert_eq!(t.episode_score_max(&invalid), -0.5);
    assert_eq!(
        t.rollout_of(&invalid, None).status,
        RolloutStatus::Terminated
    );
}

#[test]
fn tilt_costs_per_degree_above_its_allowance_and_is_off_by_default() {
    let tilted = GaitEpisode::Ran(
        EpisodeMetrics {
            distance_m: 2.0,
            max_tilt_deg: 10.0,
            ..Default::default()
        },
        0.5,
    );
    let upright = GaitEpisode::Ran(
        EpisodeMetrics {
            distance_m: 2.0,
            max_tilt_deg: 6.0,
            ..Default::default()
        },
        0.5,
    );
    let plain = objective(QuadrupedConfig::default(), GaitObjectiveSection::default());
    assert_eq!(
        plain.episode_score_max(&tilted).to_bits(),
        plain.episode_score_max(&upright).to_bits()
    );
    let t = objective(
        QuadrupedConfig::default(),
        GaitObjectiveSection {
            tilt_penalty_m_s: 0.02,
            tilt_allowance_deg: 7.0,
            scale_to_robot: false,
            ..Default::default()
        },
    );
    let s = f64::from(t.env_config().episode_s);
    assert!((t.episode_score_max(&upright) - 2.0 / s).abs() < 1e-9);
    // 3 degrees over: 0.06 m/s.
    assert!((t.episode_score_max(&tilted) - (2.0 / s - 0.06)).abs() < 1e-9);
}

#[test]
fn the_default_objective_charges_saturation_and_slip_beyond_their_allowances() {
    let t = objective(QuadrupedConfig::default(), GaitObjectiveSection::default());
    let s = f64::from(t.env_config().episode_s);
    // The bundled Aibo's legs are 0.1330 m long: its speeds are the ERS-210's x 1.011.
    let k = t.speed_scale();
    let expected = (f64::from(t.robot().legs.leg_length()) / 0.1301).sqrt();
    assert!(
        (k - expected).abs() < 1e-6 && (k - 1.011).abs() < 1e-3,
        "{k}"
    );
    // Within the allowances (13% saturation, 0.035 m/s slip) a gait scores its speed.
    assert!((t.episode_score_max(&ran(2.0, false, 0.12)) - 2.0 / s).abs() < 1e-9);
    // Beyond them, 1 m/s per unit of saturation and 1 m/s per m/s of slip; a fall 0.5.
    let saturated = k * (f64::from(0.9f32) - 0.13);
    assert!((t.episode_score_max(&ran(2.0, false, 0.9)) - (2.0 / s - saturated)).abs() < 1e-9);
    assert!((t.episode_score_max(&ran(2.0, true, 0.1)) - (2.0 / s - k * 0.5)).abs() < 1e-9);
    let slipping = EpisodeMetrics {
        distance_m: 2.0,
        foot_slip_m_s: 0.15,
        ..Default::default()
    };
    let slip = f64::from(0.15f32) - k * 0.035;
    let score = t.episode_score_max(&GaitEpisode::Ran(slipping, 0.5));
    assert!((score - (2.0 / s - slip)).abs() < 1e-9, "{score}");
}

#[test]
fn penalties_scale_with_the_robot_by_equal_froude_number() {
    let env = QuadrupedConfig::default().validated().unwrap();
    let industrial = format!(
        "{}/../../assets/industrial_quadruped.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let robot = QuadrupedRobot::load(&industrial, &env).unwrap();
    let legs = f64::from(robot.legs.leg_length());
    let scaled = GaitObjective::new(
        robot.clone(),
        env.clone(),
        GaitPolicySection::default(),
        GaitObjectiveSection::default(),
    );
    assert!((scaled.speed_scale() - (legs / 0.1301).sqrt()).abs() < 1e-6);
    assert!(
        scaled.speed_scale() > 1.5,
        "the industrial quadruped's legs are over twice the Aibo's"
    );
    let as_given = GaitObjective::new(
        robot,
        env,
        GaitPolicySection::default(),
        GaitObjectiveSection {
            scale_to_robot: false,
            ..Default::default()
        },
    );
    assert_eq!(as_given.speed_scale(), 1.0);
    let fallen = ran(0.0, true, 0.0);
    assert!((as_given.episode_score_max(&fallen) + 0.5).abs() < 1e-9);
    assert!((scaled.episode_score_max(&fallen) + 0.5 * scaled.speed_scale()).abs() < 1e-9);
}

#[test]
fn the_max_speed_score_ignores_the_velocity_keys_and_a_command_scores_by_its_error() {
    let env = QuadrupedConfig {
        episode_s: 1.0,
        ..QuadrupedConfig::default()
    };
    let plain = objective(env.clone(), GaitObjectiveSection::default());
    let reweighted = objective(
        env.clone(),
        GaitObjectiveSection {
            speed_error_weight: 5.0,
            cost_of_transport_penalty: 7.0,
            yaw_rate_error_weight_m: 9.0,
            turning_radius_error_weight: 4.0,
            initial_period_scale: 2.0,
            ..Default::default()
        },
    );
    let gait = super::super::default_gait(plain.robot());
    // Bit for bit: the max-speed objective's return does not see the velocity weights.
    let (a, b) = (plain.rollout(&gait, 3), reweighted.rollout(&gait, 3));
    assert_eq!(a.episode_return.to_bits(), b.episode_return.to_bits());
    assert_eq!(plain.commanded(&gait), None);
    // The same episode commanded at exactly the speed it walked, straight: its score is
    // that speed less the sideways, yaw-rate and energy terms, never more.
    let episode = plain.episode(&gait, 3, &mut ());
    let GaitEpisode::Ran(m, _) = &episode else {
        panic!("the default gait is valid")
    };
    let walked = f64::from(m.heading_distance_m) / f64::from(env.episode_s);
    let commanded = Commanded {
        speed_m_s: walked,
        yaw_rate_rad_s: 0.0,
    };
    let held = plain.episode_score(&episode, Some(&commanded));
    // The fall, saturation, slip and demand terms are the max-speed score's.
    let penalties = a.episode_return - f64::from(m.distance_m) / f64::from(env.episode_s);
    assert!(held - penalties <= walked + 1e-12, "{held} vs {walked}");
    // Commanded half as fast: it misses by half its speed at K per m/s, on a command worth
    // half as much; its energy term, P v* CoT*, is its mean power over its weight, the same.
    let off = Commanded {
        speed_m_s: 0.5 * walked,
        ..commanded
    };
    let w = plain.velocity_weights();
    let missed = plain.episode_score(&episode, Some(&off));
    let expected = 0.5 * walked * (1.0 + w.speed_error);
    assert!(
        (held - missed - expected).abs() < 1e-9,
        "{held} {missed} {expected}"
    );
    assert!(m.positive_work_j > 0.0, "{m:?}");
}

#[test]
fn the_default_policy_holds_every_target_to_half_the_servo_speed() {
    let env = QuadrupedConfig::default().validated().unwrap();
    let limited = objective(
        QuadrupedConfig::clone(&env),
        GaitObjectiveSection::default(),
    );
    let robot = QuadrupedRobot::aibo(&env).unwrap();
    let free = GaitObjective::new(
        robot,
        env,
        GaitPolicySection {
            target_speed_fraction: 0.0,
        },
        GaitObjectiveSection::default(),
    );
    // A quick, long-strided trot asks several times the servos' no-load speed.
    let mut fast = GaitParams::from_slice(&super::super::default_gait(limited.robot())).unwrap();
    fast.locus_length = 0.08;
    fast.period = 0.16;
    let fast = fast.to_array();
    let demand = |t: &GaitObjective| servo_demand(&t.controller(&fast).unwrap(), t.robot());
    assert!(demand(&free) > 2.0, "{}", demand(&free));
    assert!(demand(&limited) <= 0.5 * 1.0001, "{}", demand(&limited));
}

#[test]
fn pooled_episodes_match_fresh_worlds_on_any_thread_count() {
    let env = QuadrupedConfig {
        episode_s: 1.5,
        ..QuadrupedConfig::default()
    };
    let t = objective(env, GaitObjectiveSection::default());
    // The default gait, and one crouched so low and so fast that it falls: a pooled world
    // must come back clean from either.
    let walk = super::super::default_gait(t.robot());
    let mut stumble = GaitParams::from_slice(&walk).unwrap();
    stumble.front_body_height *= 0.3;
    stumble.rear_body_height *= 0.3;
    stumble.period *= 0.4;
    let stumble = stumble.to_array().to_vec();
    let jobs: Vec<(Vec<f64>, u64)> = (0..6)
        .map(|i| (if i % 2 == 0 { &walk } else { &stumble }.clone(), i))
        .collect();
    let fresh: Vec<Rollout> = jobs
        .iter()
        .map(|(p, s)| t.rollout_of(&t.walk(&mut t.env(), p, *s, &mut ()), None))
        .collect();
    // The stumbling gait falls, and its episode stops at once instead of running on.
    let full = t.env_config().episode_steps() as u64;
    assert!(
        fresh
            .iter()
            .any(|r| r.status == RolloutStatus::Terminated && r.steps > 0 && r.steps < full / 2),
        "no episode fell early: {fresh:?}"
    );
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let pooled: Vec<Rollout> = pool.install(|| {
            use rayon::prelude::*;
            jobs.par_iter().map(|(p, s)| t.rollout(p, *s)).collect()
        });
        assert_eq!(pooled, fresh, "{threads} threads");
    }
    assert!(t.pool.idle() >= 1, "episodes ran on pooled worlds");
}

#[test]
fn a_commanded_turn_turns_the_gait_that_walks_straight_without_one() {
    let env = QuadrupedConfig {
        episode_s: 3.0,
        ..QuadrupedConfig::default()
    };
    let command = |yaw_rate_rad_s: f64| GaitObjectiveSection {
        kind: super::super::config::ObjectiveKind::Velocity,
        speed_m_s: Some(0.1),
        yaw_rate_rad_s: Some(yaw_rate_rad_s),
        ..Default::default()
    };
    let straight = objective(env.clone(), command(0.0));
    let left = objective(env.clone(), command(0.5));
    let right = objective(env, command(-0.5));
    let gait = super::super::default_gait(straight.robot());
    let turned = |t: &GaitObjective| match t.episode(&gait, 1, &mut ()) {
        GaitEpisode::Ran(m, _) => {
            assert!(!m.fell, "{m:?}");
            m.heading_change_rad
        }
        GaitEpisode::Invalid(e) => panic!("{e}"),
    };
    // The same loci, commanded a turn each way: the torso turns that way, by well over
    // what the straight gait drifts.
    let (s, l, r) = (turned(&straight), turned(&left), turned(&right));
    assert!(l > 0.2 && r < -0.2, "left {l} right {r} straight {s}");
    assert!(s.abs() < 0.25 * l.min(-r), "straight {s} vs {l} {r}");
}
