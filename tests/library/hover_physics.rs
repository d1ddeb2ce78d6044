//! The rapier helicopter against an independent integration of the published equations.

use kestrel::policies::HoverController;
use kestrel::sim::Env;
use kestrel::sim::helicopter::{
    FlightState, HelicopterBody, HoverEnv, HoverEnvConfig, Integrator, XCellModel,
};
use nalgebra::{UnitQuaternion, Vector3};

/// The published model integrated on its own (semi-implicit Euler at the substep rate,
/// f64, no rapier): the weak baseline from `config`'s start, noise and wind off.
fn reference_positions(config: &HoverEnvConfig, steps: usize) -> Vec<Vector3<f64>> {
    let model = XCellModel::default();
    let controller = HoverController::weak_baseline();
    let [roll, pitch, yaw] = config.start_rpy_deg.map(f64::to_radians);
    let mut s = FlightState {
        position_error: Vector3::from(config.start_offset_m),
        attitude: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        ..FlightState::hovering()
    };
    let dt = config.substep_s();
    let gravity = Vector3::new(0.0, 0.0, model.gravity);
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let action = controller.action(&s.observe());
        for _ in 0..config.substeps {
            let body_vel = s.attitude.inverse() * s.velocity;
            let (lin, ang) = model.accelerations(
                body_vel.into(),
                s.body_rate.into(),
                [0.0; 3],
                action,
                &[0.0; 6],
            );
            s.velocity += (s.attitude * Vector3::from(lin) + gravity) * dt;
            s.body_rate += Vector3::from(ang) * dt;
            s.position_error += s.velocity * dt;
            s.attitude *= UnitQuaternion::from_scaled_axis(s.body_rate * dt);
        }
        out.push(s.position_error);
    }
    out
}

fn rapier_positions(config: &HoverEnvConfig, steps: usize) -> Vec<Vector3<f64>> {
    let mut env = HoverEnv::new(&HelicopterBody::bundled(), config.clone()).unwrap();
    let controller = HoverController::weak_baseline();
    let mut obs = env.reset(0);
    (0..steps)
        .map(|_| {
            let step = env.step(&controller.action(&obs));
            assert!(!step.terminated);
            obs = step.observation;
            env.state().position_error
        })
        .collect()
}

fn calm_offset_start(integrator: Integrator) -> HoverEnvConfig {
    let mut config = HoverEnvConfig {
        start_offset_m: [2.0, 0.0, 0.0],
        start_rpy_deg: [5.0, 0.0, 0.0],
        integrator,
        ..HoverEnvConfig::default()
    };
    config.gusts.scale = 0.0;
    config
}

#[test]
fn rapier_matches_the_published_equations_within_10_cm_over_60_s() {
    for integrator in [Integrator::Direct, Integrator::Pipeline] {
        let config = calm_offset_start(integrator);
        let steps = config.episode_steps as usize;
        let reference = reference_positions(&config, steps);
        let rapier = rapier_positions(&config, steps);
        let worst = reference
            .iter()
            .zip(&rapier)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        eprintln!("{integrator:?}: worst position difference over 60 s: {worst:.2e} m");
        assert!(worst < 0.1, "{integrator:?}: {worst} m");
        // The flight is not trivial: the controller really moves the helicopter back.
        assert!(reference[0].norm() > 1.9 && reference[steps - 1].norm() < 1.0);
    }
}

#[test]
fn direct_integration_tracks_the_full_pipeline_in_gusts() {
    let run = |integrator| {
        let config = HoverEnvConfig {
            integrator,
            ..HoverEnvConfig::default()
        };
        let mut env = HoverEnv::new(&HelicopterBody::bundled(), config).unwrap();
        let controller = HoverController::weak_baseline();
        let mut obs = env.reset(7);
        let mut total = 0.0;
        let mut positions = Vec::new();
        for _ in 0..600 {
            let step = env.step(&controller.action(&obs));
            total += step.reward;
            obs = step.observation;
            positions.push(env.state().position_error);
        }
        (total, positions)
    };
    let (direct_return, direct) = run(Integrator::Direct);
    let (pipeline_return, pipeline) = run(Integrator::Pipeline);
    let worst = direct
        .iter()
        .zip(&pipeline)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "direct vs pipeline: worst {worst:.2e} m, returns {direct_return} vs {pipeline_return}"
    );
    assert!(worst < 0.01, "{worst}");
    assert!((direct_return / pipeline_return - 1.0).abs() < 0.01);
}
