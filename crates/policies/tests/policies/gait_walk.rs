//! The default gait walking in simulation, on the project's Aibo and the corpus ERS-7 (a
//! third-party file: that test skips, saying so, where `KESTREL_TEST_DATA` is unset).

use kestrel_config::Validate;
use kestrel_policies::gait::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv};
use kestrel_sim::run_episode;

fn aibo() -> String {
    format!("{}/../../assets/aibo.urdf", env!("CARGO_MANIFEST_DIR"))
}

fn walk(
    path: &str,
    config: QuadrupedConfig,
    locus: Option<GaitLocus>,
    seed: u64,
) -> EpisodeMetrics {
    let mut env = QuadrupedEnv::from_urdf(path, config.validated().unwrap()).unwrap();
    let legs = env.robot().legs.clone();
    let locus = locus.unwrap_or_else(|| GaitLocus::default_for(&legs));
    let mut gait = GaitController::new(&legs, locus).unwrap();
    env.set_initial_joints(gait.starting_posture());
    let m = run_episode(&mut env, seed, &mut gait, &mut ()).outcome;
    assert!(
        gait.worst_ik_error_m() < 0.002,
        "IK error {}",
        gait.worst_ik_error_m()
    );
    m
}

#[test]
fn default_gait_walks_forward_on_aibo() {
    for seed in 0..3 {
        let m = walk(&aibo(), QuadrupedConfig::default(), None, seed);
        println!("aibo seed {seed}: {m:?}");
        assert!(!m.fell, "{m:?}");
        assert!(m.speed_m_s > 0.05 && m.speed_m_s < 0.2, "{m:?}");
    }
}

#[test]
fn default_gait_walks_forward_on_ers7() {
    // The third-party ERS-7 description, from the test-data directory.
    let Some(ers7) = kestrel_test_data::file("urdf-corpus/aibo_ers7_dkotfis.urdf") else {
        return;
    };
    // Its servo values (1000 N m, 0.5 rad/s, damping 10000) and inertias (1 kg m^2 on 0.1 kg
    // links) are placeholders: the default config replaces them, with warnings.
    let env =
        QuadrupedEnv::from_urdf(&ers7, QuadrupedConfig::default().validated().unwrap()).unwrap();
    let w = env.warnings().join("\n");
    assert!(w.contains("placeholder") && w.contains("recomputed"), "{w}");
    let m = walk(ers7.to_str().unwrap(), QuadrupedConfig::default(), None, 0);
    println!("ers7: {m:?}");
    assert!(!m.fell, "{m:?}");
    assert!(m.speed_m_s > 0.03, "{m:?}");
}

#[test]
fn default_gait_walks_on_rough_terrain() {
    let config = QuadrupedConfig {
        terrain: kestrel_sim::terrain::TerrainConfig::Rough {
            amplitude_m: 0.01,
            cell_m: 0.05,
            size_m: 6.0,
        },
        ..Default::default()
    };
    for seed in 0..2 {
        let m = walk(&aibo(), config.clone(), None, seed);
        println!("aibo rough seed {seed}: {m:?}");
        assert!(!m.fell, "{m:?}");
        assert!(m.speed_m_s > 0.03, "{m:?}");
    }
}
