//! The quadruped's shipped simulator settings against a fine reference.
//!
//! `configs/gait.toml` (and `QuadrupedConfig::default()`) step rapier at dt 0.005 with one
//! solver iteration: 1.8x fewer instructions per step than two iterations (README
//! "Performance"). These tests are what makes that honest: standing height and 10 s trot
//! distance must stay within 5% of a reference at dt 0.002 with 4 solver iterations (control
//! period, servo model and everything else the same). The comparison is of one deterministic
//! scenario each, so the tests cannot flake; they fail only when the physics changes.

use std::path::Path;

use kestrel::config::file::load;
use kestrel::tasks::GaitConfig;
use kestrel_policies::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedObservation};
use kestrel_sim::terrain::TerrainConfig;
use kestrel_sim::{Observer, Step, run_episode};

const TOLERANCE: f32 = 0.05;

/// A fast gait an earlier `kestrel gait --config configs/gait.toml` run learned (0.48 m/s
/// held out): it stresses the contacts more than the slow default gait does.
const LEARNED_GAIT: [f32; 12] = [
    0.020270, 0.009137, 0.006875, 0.023205, -0.034809, 0.019588, 0.103651, 0.065548, 0.109801,
    0.092921, 0.323276, 0.586784,
];

/// The env section users run: configs/gait.toml's, on one fixed scenario.
fn shipped(episode_s: f32, terrain: TerrainConfig) -> QuadrupedConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/gait.toml");
    let (config, _) = load::<GaitConfig>(&path, &[]).expect("configs/gait.toml");
    QuadrupedConfig {
        episode_s,
        terrain,
        friction: [0.85, 0.85],
        ..config.env
    }
}

/// The same at dt 0.002 (control period kept) with 4 solver iterations.
fn reference(shipped: &QuadrupedConfig) -> QuadrupedConfig {
    let control_dt = shipped.control_dt();
    QuadrupedConfig {
        dt: 0.002,
        control_substeps: (control_dt / 0.002).round() as usize,
        solver_iterations: 4,
        ..shipped.clone()
    }
}

struct Outcome {
    distance_m: f32,
    final_height_m: f32,
}

/// The torso height after the last step.
struct FinalHeight(f32);

impl Observer<QuadrupedEnv> for FinalHeight {
    fn on_step(&mut self, _: &QuadrupedEnv, _: &[f32; 12], step: &Step<QuadrupedObservation>) {
        self.0 = step.observation.torso_position[2];
    }
}

/// One episode on the project's Aibo: the gait trotting, or holding its first posture.
fn run(config: &QuadrupedConfig, locus: Option<GaitLocus>, trot: bool) -> Outcome {
    let aibo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aibo.urdf");
    let mut env = QuadrupedEnv::from_urdf(aibo, config.clone()).expect("aibo loads");
    let legs = env.robot().legs.clone();
    let locus = locus.unwrap_or_else(|| GaitLocus::default_for(&legs));
    let mut gait = GaitController::new(&legs, locus).expect("a valid gait");
    let posture = gait.starting_posture();
    env.set_initial_joints(posture);
    let mut height = FinalHeight(f32::NAN);
    let episode = if trot {
        run_episode(&mut env, 1, &mut gait, &mut height)
    } else {
        run_episode(
            &mut env,
            1,
            &mut |_: &QuadrupedObservation| posture,
            &mut height,
        )
    };
    let m = episode.outcome;
    assert!(!m.fell, "{m:?} under {config:?}");
    Outcome {
        distance_m: m.distance_m,
        final_height_m: height.0,
    }
}

fn assert_close(what: &str, shipped: f32, reference: f32) {
    let error = (shipped - reference) / reference;
    // Printed for README "Performance" (`--nocapture`).
    println!(
        "{what}: {shipped:.4} vs {reference:.4} ({:+.1}%)",
        100.0 * error
    );
    assert!(
        error.abs() < TOLERANCE,
        "{what}: shipped settings {shipped:.4}, reference {reference:.4} ({:+.1}%, allowed {}%)",
        100.0 * error,
        100.0 * TOLERANCE
    );
}

#[test]
fn the_shipped_settings_are_cheaper_than_the_reference() {
    let s = shipped(10.0, TerrainConfig::Flat);
    let r = reference(&s);
    assert!(s.dt > r.dt && s.solver_iterations < r.solver_iterations);
    assert!((s.control_dt() - r.control_dt()).abs() < 1e-6);
    assert!(
        s.servo.enabled,
        "the fidelity claim is with the servo model on"
    );
    assert_eq!(
        (s.dt, s.solver_iterations),
        (
            QuadrupedConfig::default().dt,
            QuadrupedConfig::default().solver_iterations
        ),
        "configs/gait.toml and QuadrupedConfig::default() must agree on what is tested here"
    );
}

#[test]
fn standing_height_matches_the_reference() {
    let s = shipped(3.0, TerrainConfig::Flat);
    let shipped = run(&s, None, false);
    let reference = run(&reference(&s), None, false);
    assert_close(
        "standing height after 3 s",
        shipped.final_height_m,
        reference.final_height_m,
    );
    // Standing still, it must not creep either way.
    assert!(shipped.distance_m.abs() < 0.01, "{}", shipped.distance_m);
}

#[test]
fn ten_second_trot_distance_matches_the_reference() {
    let s = shipped(10.0, TerrainConfig::Flat);
    let r = reference(&s);
    for (name, locus) in [
        ("default gait", None),
        ("learned gait", Some(GaitLocus::from_array(LEARNED_GAIT))),
    ] {
        let shipped = run(&s, locus, true);
        let reference = run(&r, locus, true);
        assert!(reference.distance_m > 1.0, "{name} hardly walks");
        assert_close(
            &format!("{name}: 10 s trot distance"),
            shipped.distance_m,
            reference.distance_m,
        );
    }
}

#[test]
fn rough_ground_trot_distance_matches_the_reference() {
    let s = shipped(
        10.0,
        TerrainConfig::Rough {
            amplitude_m: 0.01,
            cell_m: 0.05,
            size_m: 12.0,
        },
    );
    let locus = Some(GaitLocus::from_array(LEARNED_GAIT));
    let shipped = run(&s, locus, true);
    let reference = run(&reference(&s), locus, true);
    assert_close(
        "learned gait on rough ground: 10 s trot distance",
        shipped.distance_m,
        reference.distance_m,
    );
}
