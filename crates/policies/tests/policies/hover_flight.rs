//! The weak baseline flown on the rapier helicopter reproduces the published figures.

use kestrel_config::Validate;
use kestrel_policies::HoverController;
use kestrel_sim::helicopter::{FlightStatus, HelicopterBody, HoverEnv, HoverEnvConfig};
use kestrel_sim::{Env, run_episode};

fn episode_return(env: &mut HoverEnv, controller: &HoverController, seed: u64) -> f64 {
    run_episode(env, seed, &mut controller.clone(), &mut ()).episode_return
}

#[test]
fn weak_baseline_scores_about_minus_101_over_60_s_and_never_crashes() {
    let mut env = HoverEnv::new(
        &HelicopterBody::bundled(),
        HoverEnvConfig::default().validated().unwrap(),
    )
    .unwrap();
    let controller = HoverController::weak_baseline();
    let returns: Vec<f64> = (0..20)
        .map(|seed| {
            let r = episode_return(&mut env, &controller, seed);
            assert_eq!(env.status(), FlightStatus::Flying, "seed {seed} crashed");
            r
        })
        .collect();
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    eprintln!("weak baseline mean return over 20 x 60 s: {mean:.1}");
    assert!((-140.0..=-70.0).contains(&mean), "{mean}");
}

#[test]
fn doing_nothing_crashes_and_pays_the_penalty() {
    let mut env = HoverEnv::new(
        &HelicopterBody::bundled(),
        HoverEnvConfig::default().validated().unwrap(),
    )
    .unwrap();
    env.reset(1);
    let mut total = 0.0;
    loop {
        // Zero collective: the helicopter falls.
        let step = env.step(&[0.0; 4]);
        total += step.reward;
        if step.terminated || step.truncated {
            assert!(step.terminated);
            break;
        }
    }
    assert_eq!(env.status(), FlightStatus::Crashed);
    // Falling 20 m takes about 2 s (terminal-ish velocity cap of 5 m/s crashes sooner).
    let penalty = env.crash_penalty_per_step();
    assert!(total < -penalty * 500.0, "{total}");
}
