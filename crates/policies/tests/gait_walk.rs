//! The default gait walking in simulation, on the project's Aibo and the corpus ERS-7.

use kestrel_policies::gait::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{EpisodeMetrics, QuadrupedConfig, QuadrupedEnv, run_episode};

fn aibo() -> String {
    format!("{}/../../assets/aibo.urdf", env!("CARGO_MANIFEST_DIR"))
}

fn ers7() -> String {
    format!(
        "{}/../../../shared/urdf-corpus/aibo_ers7_dkotfis.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The ERS-7 file's servo values are placeholders (1000 N m, 0.5 rad/s, damping 10000) and its
/// inertias 1 kg m^2 on 0.1 kg links: walk it with recomputed inertias and stated servos.
fn ers7_config() -> QuadrupedConfig {
    let mut c = QuadrupedConfig {
        recompute_inertia: true,
        ..Default::default()
    };
    c.servo.effort_nm = Some(2.0);
    c.servo.velocity_rad_s = Some(6.0);
    c.servo.damping_nms = Some(0.02);
    c
}

fn walk(
    path: &str,
    config: QuadrupedConfig,
    locus: Option<GaitLocus>,
    seed: u64,
) -> EpisodeMetrics {
    let mut env = QuadrupedEnv::from_urdf(path, config).unwrap();
    let legs = env.robot().legs.clone();
    let locus = locus.unwrap_or_else(|| GaitLocus::default_for(&legs));
    let mut gait = GaitController::new(&legs, locus).unwrap();
    env.set_initial_joints(gait.targets(0.0));
    gait.reset();
    let m = run_episode(&mut env, seed, |obs| gait.act(obs));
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
    let m = walk(&ers7(), ers7_config(), None, 0);
    println!("ers7: {m:?}");
    assert!(!m.fell, "{m:?}");
    assert!(m.speed_m_s > 0.03, "{m:?}");
}
