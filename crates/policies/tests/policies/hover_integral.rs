//! The integral class holds station in a steady wind, where the lecture's class cannot.

use kestrel_config::Validate;
use kestrel_policies::{
    HoverClass, HoverControllerConfig, HoverPolicy, INTEGRAL_INITIAL, WEAK_BASELINE,
};
use kestrel_sim::helicopter::{
    FlightStatus, HelicopterBody, HoverAction, HoverEnv, HoverEnvConfig, HoverObservation, WindKind,
};
use kestrel_sim::{Observer, Step, run_episode};

/// The mean distance from the target over the steps after `from`, m.
struct LateError {
    from: u32,
    sum: f64,
    steps: u32,
}

impl Observer<HoverEnv> for LateError {
    fn on_step(&mut self, env: &HoverEnv, _: &HoverAction, _: &Step<HoverObservation>) {
        if env.steps_done() > self.from {
            self.sum += env.state().position_error.norm();
            self.steps += 1;
        }
    }
}

/// The mean distance from the target over the last 20 s of a 60 s flight in a constant
/// wind without gusts, for each of `seeds` (each draws its own wind).
fn late_errors(class: HoverClass, params: &[f64], seeds: std::ops::Range<u64>) -> Vec<f64> {
    let mut config = HoverEnvConfig::default();
    config.gusts.scale = 0.0;
    config.wind.kind = WindKind::Constant;
    let mut env = HoverEnv::new(
        &HelicopterBody::bundled(),
        config.clone().validated().unwrap(),
    )
    .unwrap();
    let controller = HoverControllerConfig {
        class,
        ..HoverControllerConfig::default()
    };
    let mut policy = HoverPolicy::new(params, controller, config.control_period_s);
    seeds
        .map(|seed| {
            let mut late = LateError {
                from: 400,
                sum: 0.0,
                steps: 0,
            };
            run_episode(&mut env, seed, &mut policy, &mut late);
            assert_eq!(env.status(), FlightStatus::Flying, "seed {seed}");
            late.sum / f64::from(late.steps)
        })
        .collect()
}

#[test]
fn the_integral_controller_removes_the_steady_offset_of_a_constant_wind() {
    let lecture = late_errors(HoverClass::Lecture12, &WEAK_BASELINE, 0..6);
    // The slow integrators of the class's default initial point, made 4 times faster.
    let mut params = INTEGRAL_INITIAL;
    params[12..].iter_mut().for_each(|k| *k *= 4.0);
    let integral = late_errors(HoverClass::Integral15, &params, 0..6);
    eprintln!("late mean distance, lecture12 {lecture:.3?} m, integral15 {integral:.3?} m");
    for (l, i) in lecture.iter().zip(&integral) {
        assert!(
            *l > 0.3,
            "the wind holds the lecture's class off the target: {l}"
        );
        assert!(*i < 0.1 * l, "{i} vs {l}");
    }
}
