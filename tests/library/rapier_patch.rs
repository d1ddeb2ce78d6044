//! kestrel's patch to rapier3d (vendor/rapier3d/PATCHES.md) changes how many operations a
//! multibody step costs, not what it computes: quadruped episodes give upstream rapier 0.36.1's
//! results to the bit.
//!
//! Each case is a fixed 2 s episode; its digest folds every control step's observation (torso
//! pose and velocities, joint angles and speeds, foot contacts) bit by bit. The expected digests
//! were recorded with upstream rapier 0.36.1 (the `[patch.crates-io]` entry removed from the
//! root Cargo.toml). When kestrel's own simulation changes, record them again that way
//! (PATCHES.md, "Re-recording the digests"): a mismatch prints the digest measured.

use std::path::Path;

use kestrel::config::file::load;
use kestrel::tasks::GaitConfig;
use kestrel::tasks::gait::{GaitObjective, default_gait};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedObservation, QuadrupedRobot};
use kestrel_sim::terrain::TerrainConfig;
use kestrel_sim::{Observer, Step, run_episode};

/// FNV-1a over the bits of every observation.
struct Digest(u64);

impl Digest {
    fn add(&mut self, word: u32) {
        for byte in word.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

impl Observer<QuadrupedEnv> for Digest {
    fn on_step(&mut self, _: &QuadrupedEnv, _: &[f32; 12], step: &Step<QuadrupedObservation>) {
        let o = &step.observation;
        let reals = [
            &o.torso_position[..],
            &o.torso_orientation,
            &o.torso_linvel,
            &o.torso_angvel,
            &o.joint_positions,
            &o.joint_velocities,
        ];
        for x in reals.into_iter().flatten() {
            self.add(x.to_bits());
        }
        for contact in o.foot_contacts {
            self.add(u32::from(contact));
        }
    }
}

fn gait_config() -> GaitConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/gait.toml");
    load::<GaitConfig>(&path, &[]).expect("configs/gait.toml").0
}

/// The digest of a 2 s episode of `urdf` (the bundled Aibo if `None`) trotting `params` (its
/// default gait if `None`) under configs/gait.toml's env on `terrain`.
fn episode_digest(urdf: Option<&str>, params: Option<[f64; 12]>, terrain: TerrainConfig) -> u64 {
    let gait = gait_config();
    let config = QuadrupedConfig {
        episode_s: 2.0,
        terrain,
        friction: [0.85, 0.85],
        ..gait.env
    };
    let robot = match urdf {
        Some(file) => {
            QuadrupedRobot::load(Path::new(env!("CARGO_MANIFEST_DIR")).join(file), &config)
        }
        None => QuadrupedRobot::aibo(&config),
    }
    .expect("the robot loads");
    let objective = GaitObjective::new(robot, config, gait.policy, gait.objective);
    let params = params.map_or_else(|| default_gait(objective.robot()), Vec::from);
    let mut controller = objective.controller(&params).expect("a valid gait");
    let mut env = objective.env();
    env.set_initial_joints(controller.starting_posture());
    let mut digest = Digest(0xcbf2_9ce4_8422_2325);
    let episode = run_episode(&mut env, 7, &mut controller, &mut digest);
    assert!(!episode.outcome.fell, "{:?}", episode.outcome);
    digest.0
}

/// The gait `kestrel gait --config configs/gait.toml` learns (search seed 1).
const LEARNED_GAIT: [f64; 12] = [
    0.017943, 0.016447, -0.010698, 0.010224, -0.028431, 0.009318, 0.058713, -0.043140, 0.115109,
    0.094586, 0.160045, 0.628177,
];

#[test]
fn patched_rapier_steps_quadrupeds_to_upstream_bits() {
    let rough = TerrainConfig::Rough {
        amplitude_m: 0.01,
        cell_m: 0.05,
        size_m: 8.0,
    };
    let cases = [
        (
            "Aibo, default gait",
            None,
            None,
            TerrainConfig::Flat,
            0x466f_917d_b886_f409,
        ),
        (
            "Aibo, learned gait, rough ground",
            None,
            Some(LEARNED_GAIT),
            rough,
            0x55ca_b8df_42f5_307b,
        ),
        (
            "industrial quadruped, default gait",
            Some("assets/industrial_quadruped.urdf"),
            None,
            TerrainConfig::Flat,
            0x568a_24d7_2030_6067,
        ),
    ];
    let mut wrong = Vec::new();
    for (what, urdf, params, terrain, upstream) in cases {
        let measured = episode_digest(urdf, params, terrain);
        if measured != upstream {
            wrong.push(format!(
                "{what}: {measured:#018x}, upstream {upstream:#018x}"
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "not upstream rapier's bits:\n{}",
        wrong.join("\n")
    );
}
