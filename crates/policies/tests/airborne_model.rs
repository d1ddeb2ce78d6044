//! The generic airborne hover (what the analytic gradient differentiates) is the model
//! kestrel integrates: evaluated in f64 it flies the rapier-stepped episode to f32 rounding
//! (measured: about 1e-6 m and 1e-7 rad after 60 s). It follows rapier's direct path; rapier's
//! full pipeline (`env.integrator = "pipeline"`) integrates a lone body slightly differently
//! (1.4e-3 m apart after 60 s), which is why the analytic gradient requires `"direct"`.

use kestrel_config::Validate;
use kestrel_policies::{
    GenericHoverPolicy, HoverClass, HoverControllerConfig, HoverPolicy, INTEGRAL_INITIAL,
    WEAK_BASELINE,
};
use kestrel_sim::helicopter::{
    FlightStatus, HelicopterBody, HoverEnv, HoverEnvConfig, Integrator, WindKind,
};
use kestrel_sim::{Env, run_episode};
use nalgebra::{UnitQuaternion, Vector3};

struct Case {
    class: HoverClass,
    wind: WindKind,
    integrator: Integrator,
    seed: u64,
}

/// Where an episode ended (position error, attitude) and its return.
type Ended = (Vector3<f64>, UnitQuaternion<f64>, f64);

/// The state after the whole 60 s episode: rapier's and the generic model's, the episode's
/// return from each, and how each ended.
fn fly_both(case: &Case) -> (Ended, Ended) {
    let mut env_config = HoverEnvConfig {
        integrator: case.integrator,
        ..HoverEnvConfig::default()
    };
    env_config.wind.kind = case.wind;
    let controller = HoverControllerConfig {
        class: case.class,
        ..HoverControllerConfig::default()
    };
    let params = match case.class {
        HoverClass::Lecture12 => &WEAK_BASELINE[..],
        HoverClass::Integral15 => &INTEGRAL_INITIAL[..],
    };
    let mut env = HoverEnv::new(
        &HelicopterBody::bundled(),
        env_config.clone().validated().unwrap(),
    )
    .unwrap();
    let model = env.airborne_model();
    let mut policy = HoverPolicy::new(params, controller.clone(), env_config.control_period_s);
    let rapier = run_episode(&mut env, case.seed, &mut policy, &mut ());
    assert_eq!(
        rapier.outcome.status,
        FlightStatus::Flying,
        "the case must not crash"
    );
    assert_eq!(rapier.steps, 600);
    let s = env.state();

    let mut generic = GenericHoverPolicy::new(params.to_vec(), &controller, 0.1);
    let episode = model.fly(case.seed, |o| generic.unclipped(o));
    assert_eq!(episode.status, FlightStatus::Flying);
    assert_eq!(episode.flown_steps, 600);
    let g = model.flight_state(&episode.last);
    (
        (s.position_error, s.attitude, rapier.episode_return),
        (g.position_error, g.attitude, episode.episode_return),
    )
}

#[test]
fn after_60_s_the_generic_model_is_where_rapier_is_to_f32_rounding() {
    let cases = [
        Case {
            class: HoverClass::Lecture12,
            wind: WindKind::None,
            integrator: Integrator::Direct,
            seed: 3,
        },
        Case {
            class: HoverClass::Lecture12,
            wind: WindKind::None,
            integrator: Integrator::Direct,
            seed: 4,
        },
        Case {
            class: HoverClass::Integral15,
            wind: WindKind::Constant,
            integrator: Integrator::Direct,
            seed: 5,
        },
        Case {
            class: HoverClass::Integral15,
            wind: WindKind::Sinusoidal,
            integrator: Integrator::Direct,
            seed: 6,
        },
    ];
    for case in &cases {
        let ((p_rapier, q_rapier, r_rapier), (p_generic, q_generic, r_generic)) = fly_both(case);
        let dp = (p_rapier - p_generic).norm();
        let dq = q_rapier.angle_to(&q_generic);
        let tag = format!(
            "{:?} {:?} {:?} seed {}",
            case.class, case.wind, case.integrator, case.seed
        );
        assert!(dp <= 1e-4, "{tag}: position differs by {dp:e} m");
        assert!(dq <= 1e-5, "{tag}: attitude differs by {dq:e} rad");
        assert!(
            (r_rapier - r_generic).abs() <= 1e-4 * r_rapier.abs(),
            "{tag}: return {r_rapier} vs {r_generic}"
        );
        // Rounding, not a model difference: f32 and f64 never agree to the bit over 60 s.
        assert!(dp > 0.0, "{tag}");
    }
}

#[test]
fn a_crash_ends_both_at_the_same_step_with_the_same_penalty() {
    // Full collective from the start: the helicopter climbs out of the crash box.
    let env_config = HoverEnvConfig::default();
    let mut env =
        HoverEnv::new(&HelicopterBody::bundled(), env_config.validated().unwrap()).unwrap();
    let model = env.airborne_model();
    env.reset(9);
    let mut rapier_return = 0.0;
    let mut rapier_steps = 0;
    loop {
        let step = env.step(&[0.0, 0.0, 0.0, -1.0]);
        rapier_return += step.reward;
        rapier_steps += 1;
        if step.terminated || step.truncated {
            break;
        }
    }
    assert_eq!(env.status(), FlightStatus::Crashed);
    let episode = model.fly::<f64>(9, |_| [0.0, 0.0, 0.0, -1.0]);
    assert_eq!(episode.status, FlightStatus::Crashed);
    assert_eq!(episode.flown_steps + 1, rapier_steps);
    assert!((episode.episode_return - rapier_return).abs() < 1e-6 * rapier_return.abs());
}
