//! The analytic gradient against central differences of the same model.

use kestrel_config::Validate;
use kestrel_optim::{Differentiable, Objective, RolloutStatus};
use kestrel_policies::{
    GenericHoverPolicy, HoverClass, HoverControllerConfig, INTEGRAL_INITIAL, WEAK_BASELINE,
};
use kestrel_sim::helicopter::{HelicopterBody, HoverEnvConfig, WindKind};

use super::HoverObjective;

/// Scenarios the checks are made on (fixed, as PEGASUS fixes them).
const SEEDS: [u64; 3] = [11, 12, 13];

fn objective(class: HoverClass, wind: WindKind, steps: u32) -> HoverObjective {
    let mut env = HoverEnvConfig {
        episode_steps: steps,
        ..HoverEnvConfig::default()
    };
    env.wind.kind = wind;
    let controller = HoverControllerConfig {
        class,
        ..HoverControllerConfig::default()
    };
    HoverObjective::new(
        HelicopterBody::bundled(),
        env.validated().unwrap(),
        controller,
    )
    .unwrap()
}

/// Mean return over `SEEDS` of the airborne model in f64 (the return kestrel integrates, to
/// rounding, without its f32 noise).
fn smooth_return(o: &HoverObjective, params: &[f64]) -> f64 {
    let period = o.env_config().control_period_s;
    SEEDS
        .iter()
        .map(|&seed| {
            let mut policy =
                GenericHoverPolicy::new(params.to_vec(), o.controller_config(), period);
            o.airborne
                .fly(seed, |obs| policy.unclipped(obs))
                .episode_return
        })
        .sum::<f64>()
        / SEEDS.len() as f64
}

fn analytic(o: &HoverObjective, params: &[f64]) -> Vec<f64> {
    let mut mean = vec![0.0; params.len()];
    let mut g = vec![0.0; params.len()];
    for &seed in &SEEDS {
        o.gradient(params, seed, &mut g);
        for (m, gj) in mean.iter_mut().zip(&g) {
            *m += gj / SEEDS.len() as f64;
        }
    }
    mean
}

/// Central differences with step `eps` times each parameter's scale.
fn central(o: &HoverObjective, params: &[f64], scale: &[f64], eps: f64) -> Vec<f64> {
    (0..params.len())
        .map(|j| {
            let h = eps * scale[j];
            let (mut plus, mut minus) = (params.to_vec(), params.to_vec());
            plus[j] += h;
            minus[j] -= h;
            (smooth_return(o, &plus) - smooth_return(o, &minus)) / (2.0 * h)
        })
        .collect()
}

fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    dot / (norm(a) * norm(b))
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn it_matches_central_differences_and_their_error_shrinks_as_eps_squared() {
    for (class, wind, params) in [
        (HoverClass::Lecture12, WindKind::None, &WEAK_BASELINE[..]),
        (
            HoverClass::Integral15,
            WindKind::Constant,
            &INTEGRAL_INITIAL[..],
        ),
    ] {
        let o = objective(class, wind, 150);
        let scale = class.scale();
        let exact = analytic(&o, params);
        let fd = central(&o, params, scale, 1e-3);
        let largest = exact.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        assert!(
            cosine(&exact, &fd) >= 0.9999,
            "{class:?}: {exact:?} vs {fd:?}"
        );
        for j in 0..exact.len() {
            let tolerance = 1e-3 * exact[j].abs().max(1e-3 * largest);
            assert!(
                (exact[j] - fd[j]).abs() <= tolerance,
                "{class:?} {j}: {} vs {}",
                exact[j],
                fd[j]
            );
        }
        // Central differences err by O(eps^2): halving eps quarters their distance.
        let coarse = distance(&exact, &central(&o, params, scale, 0.08));
        let fine = distance(&exact, &central(&o, params, scale, 0.04));
        let ratio = coarse / fine;
        assert!(
            (3.0..5.0).contains(&ratio),
            "{class:?}: error ratio {ratio} ({coarse} / {fine})"
        );
    }
}

#[test]
fn its_return_is_the_rapier_episode_and_it_matches_rapier_central_differences() {
    let o = objective(HoverClass::Lecture12, WindKind::Sinusoidal, 150);
    let mut g = vec![0.0; 12];
    let analytic_rollout = o.gradient(&WEAK_BASELINE, 21, &mut g);
    let rapier = o.rollout(&WEAK_BASELINE, 21);
    assert_eq!(analytic_rollout.status, rapier.status);
    assert_eq!(analytic_rollout.steps, rapier.steps);
    let r = rapier.episode_return;
    assert!(
        (analytic_rollout.episode_return - r).abs() <= 1e-6 * r.abs(),
        "{} vs {r}",
        analytic_rollout.episode_return
    );
    // The search's own central differences (rapier, f32) with its usual eps.
    let scale = HoverClass::Lecture12.scale();
    let fd: Vec<f64> = (0..12)
        .map(|j| {
            let h = 0.05 * scale[j];
            let (mut plus, mut minus) = (WEAK_BASELINE.to_vec(), WEAK_BASELINE.to_vec());
            plus[j] += h;
            minus[j] -= h;
            (o.rollout(&plus, 21).episode_return - o.rollout(&minus, 21).episode_return) / (2.0 * h)
        })
        .collect();
    assert!(cosine(&g, &fd) >= 0.999, "{g:?} vs {fd:?}");
}

#[test]
fn a_crash_is_a_failed_rollout_with_the_gradient_of_the_flight_before_it() {
    // Altitude feedback of the wrong sign: the helicopter leaves the crash box.
    let o = objective(HoverClass::Lecture12, WindKind::None, 600);
    let mut params = WEAK_BASELINE.to_vec();
    params[0] = 0.3; // collective_z
    let mut g = vec![0.0; 12];
    let rollout = o.gradient(&params, SEEDS[0], &mut g);
    let rapier = o.rollout(&params, SEEDS[0]);
    assert_eq!(rollout.status, RolloutStatus::Terminated, "{rollout:?}");
    assert_eq!(rapier.status, RolloutStatus::Terminated);
    assert_eq!(rollout.steps, rapier.steps, "both crash at the same step");
    let r = rapier.episode_return;
    assert!((rollout.episode_return - r).abs() <= 1e-6 * r.abs());
    // Perturbations too small to move the crash to another step change only the flown
    // rewards (the penalty per remaining step is a constant): a central difference of the
    // whole return is then the smooth part's derivative.
    let one_seed = |p: &[f64]| {
        let mut policy = GenericHoverPolicy::new(p.to_vec(), o.controller_config(), 0.1);
        o.airborne.fly(SEEDS[0], |obs| policy.unclipped(obs))
    };
    for j in [2, 5, 9] {
        let h = 1e-6;
        let (mut plus, mut minus) = (params.clone(), params.clone());
        plus[j] += h;
        minus[j] -= h;
        let (up, down) = (one_seed(&plus), one_seed(&minus));
        assert_eq!(up.flown_steps, down.flown_steps);
        let fd = (up.episode_return - down.episode_return) / (2.0 * h);
        assert!(
            (fd - g[j]).abs() <= 1e-4 * g[j].abs().max(1.0),
            "{j}: {fd} vs {}",
            g[j]
        );
    }
}
