//! The rapier helicopter against the published model.
//!
//! Two references, both f64 and without rapier, flying from a 2 m offset with a 5 degree
//! roll in calm air:
//! - the published model *as published*: explicit Euler at the 0.01 s substep (position
//!   advanced with the old velocity, attitude with the old rate) flown by the weak baseline's
//!   own formula (the -2q small-angle form). This is the independent check. kestrel differs
//!   from it by design in three ways: rapier integrates semi-implicitly (the new velocity
//!   moves the body), it adds the gyroscopic term of the airframe's inertia that the crude
//!   model leaves out, and kestrel's controller uses the exact rotation vector where the
//!   baseline uses -2q; and rapier's bodies are f32. Together that is a few millimetres over
//!   60 s, which is what the tolerance allows.
//! - the same equations integrated in rapier's own order (semi-implicit Euler) and flown by
//!   kestrel's controller: not independent, but it shows that the forces are applied as the
//!   model says (what is left, the gyroscopic term and f32, is 4e-5 m here), so the
//!   millimetres above are the order of integration and the controller's mapping.

use kestrel::policies::HoverController;
use kestrel::sim::Env;
use kestrel::sim::helicopter::{
    FlightState, HelicopterBody, HoverAction, HoverEnv, HoverEnvConfig, HoverObservation,
    Integrator, XCellModel,
};
use kestrel_config::Validate;
use nalgebra::{UnitQuaternion, Vector3};

/// How a reference advances the state over one substep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Order {
    /// The published code's: everything from the state at the start of the substep.
    Explicit,
    /// rapier's: velocities first, then positions from the new velocities.
    SemiImplicit,
}

/// The weak baseline's published formula (Abbeel, Coates and Ng), clipped.
fn published_weak_baseline(o: &HoverObservation) -> HoverAction {
    let [u, v, w] = o.body_velocity;
    let [ex, ey, ez] = o.body_position_error;
    let [qx, qy, qz] = o.quaternion_xyz;
    [
        -0.0196 * ey - 0.0367 * v - 0.7475 * qx + 0.02,
        -0.0185 * ex - 0.0322 * u + 0.7904 * qy,
        -0.1969 * qz,
        0.0513 * ez + 0.1348 * w + 0.23,
    ]
    .map(|c| c.clamp(-1.0, 1.0))
}

/// The published model integrated on its own (f64, no rapier) in `order`, flown by
/// `controller` from `config`'s start, noise and wind off.
fn reference_positions(
    config: &HoverEnvConfig,
    steps: usize,
    order: Order,
    controller: impl Fn(&HoverObservation) -> HoverAction,
) -> Vec<Vector3<f64>> {
    let model = XCellModel::default();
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
        let action = controller(&s.observe());
        for _ in 0..config.substeps {
            let body_vel = s.attitude.inverse() * s.velocity;
            let (lin, ang) = model.accelerations(
                body_vel.into(),
                s.body_rate.into(),
                [0.0; 3],
                action,
                &[0.0; 6],
            );
            let acceleration = s.attitude * Vector3::from(lin) + gravity;
            let (velocity, rate) = (s.velocity, s.body_rate);
            s.velocity += acceleration * dt;
            s.body_rate += Vector3::from(ang) * dt;
            let (moving, turning) = match order {
                Order::Explicit => (velocity, rate),
                Order::SemiImplicit => (s.velocity, s.body_rate),
            };
            s.position_error += moving * dt;
            s.attitude *= UnitQuaternion::from_scaled_axis(turning * dt);
        }
        out.push(s.position_error);
    }
    out
}

fn rapier_positions(config: &HoverEnvConfig, steps: usize) -> Vec<Vector3<f64>> {
    let mut env = HoverEnv::new(
        &HelicopterBody::bundled(),
        config.clone().validated().unwrap(),
    )
    .unwrap();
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

/// The largest distance between two position histories, m.
fn worst_difference(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max)
}

#[test]
fn rapier_matches_the_published_model_as_published_within_2_cm_over_60_s() {
    for integrator in [Integrator::Direct, Integrator::Pipeline] {
        let config = calm_offset_start(integrator);
        let steps = config.episode_steps as usize;
        let published =
            reference_positions(&config, steps, Order::Explicit, published_weak_baseline);
        let rapier = rapier_positions(&config, steps);
        let worst = worst_difference(&published, &rapier);
        // Printed for the book (`--nocapture`).
        println!("{integrator:?}: worst difference from the published model: {worst:.2e} m");
        assert!(worst < 0.02, "{integrator:?}: {worst} m");
        // The flight is not trivial: the controller really moves the helicopter back.
        assert!(published[0].norm() > 1.9 && published[steps - 1].norm() < 1.0);
    }
}

#[test]
fn rapier_integrates_the_model_as_a_semi_implicit_euler_does() {
    let config = calm_offset_start(Integrator::Direct);
    let steps = config.episode_steps as usize;
    let controller = HoverController::weak_baseline();
    let same_order = reference_positions(&config, steps, Order::SemiImplicit, |o| {
        controller.action(o)
    });
    let worst = worst_difference(&same_order, &rapier_positions(&config, steps));
    println!("worst difference from the semi-implicit reference: {worst:.2e} m");
    // What is left: the gyroscopic term and f32.
    assert!(worst < 1e-3, "{worst} m");
}

#[test]
fn direct_integration_tracks_the_full_pipeline_in_gusts() {
    let run = |integrator| {
        let config = HoverEnvConfig {
            integrator,
            ..HoverEnvConfig::default()
        };
        let mut env =
            HoverEnv::new(&HelicopterBody::bundled(), config.validated().unwrap()).unwrap();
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
