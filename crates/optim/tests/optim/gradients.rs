//! Every estimator checked against gradients known in closed form.

// Coordinate-by-coordinate checks read clearest indexed by the coordinate.
#![allow(clippy::needless_range_loop)]

use kestrel_optim::prelude::*;
use kestrel_optim::study::reference_gradient;
use kestrel_optim::testing::{LinearQuadratic, NoisyQuadratic};

const THETA: [f64; 3] = [0.5, 0.5, 0.0];

fn evaluator() -> LocalEvaluator {
    LocalEvaluator::new(2).unwrap()
}

/// `reps` independent estimates (fresh master seed each).
fn estimates<O: Objective>(
    objective: &O,
    space: &ParamSpace,
    theta: &[f64],
    settings: EstimatorSettings,
    reps: u64,
) -> Vec<Vec<f64>> {
    let eval = evaluator();
    let mut estimator = Estimator::new(settings);
    (0..reps)
        .map(|r| {
            estimator
                .estimate(
                    &eval,
                    objective,
                    space,
                    theta,
                    &SeedStreams::new(1000 + r),
                    0,
                    false,
                )
                .unwrap()
                .gradient
        })
        .collect()
}

/// Per-coordinate mean and standard error.
fn mean_and_se(samples: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let n = samples.len() as f64;
    let dim = samples[0].len();
    let mean: Vec<f64> = (0..dim)
        .map(|j| samples.iter().map(|s| s[j]).sum::<f64>() / n)
        .collect();
    let se = (0..dim)
        .map(|j| {
            let var = samples
                .iter()
                .map(|s| (s[j] - mean[j]).powi(2))
                .sum::<f64>()
                / (n - 1.0);
            (var / n).sqrt()
        })
        .collect();
    (mean, se)
}

fn assert_unbiased(label: &str, samples: &[Vec<f64>], truth: &[f64]) {
    let (mean, se) = mean_and_se(samples);
    for j in 0..truth.len() {
        assert!(
            (mean[j] - truth[j]).abs() <= 3.0 * se[j],
            "{label}: coordinate {j}: mean {} vs true {} (standard error {})",
            mean[j],
            truth[j],
            se[j]
        );
        // The test must have the power to see a bias of a tenth of the gradient.
        assert!(
            se[j] < 0.1 * truth[j].abs(),
            "{label}: coordinate {j}: standard error {} too large for true {}",
            se[j],
            truth[j]
        );
    }
}

#[test]
fn linear_quadratic_closed_form_matches_simulation() {
    let lq = LinearQuadratic;
    let eval = evaluator();
    let seeds = SeedStreams::new(5).held_out_seeds(20_000);
    let sim = eval.evaluate(&lq, &THETA, &seeds).unwrap();
    let sd = (sim
        .returns()
        .iter()
        .map(|r| (r - sim.mean_return).powi(2))
        .sum::<f64>()
        / seeds.len() as f64)
        .sqrt();
    let exact = lq.expected_return(&THETA, 0.0);
    let se = sd / (seeds.len() as f64).sqrt();
    assert!(
        (sim.mean_return - exact).abs() < 4.0 * se,
        "{} vs {exact}",
        sim.mean_return
    );

    // With exploration.
    let sigma = 0.3;
    let mut out = ExploredRollout::default();
    let returns: Vec<f64> = seeds
        .iter()
        .enumerate()
        .map(|(i, &s)| {
            lq.explore(&THETA, s, i as u64, sigma, &mut out);
            out.episode_return()
        })
        .collect();
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    let exact = lq.expected_return(&THETA, sigma);
    assert!((mean - exact).abs() < 4.0 * se * 1.5, "{mean} vs {exact}");

    // The dual-number gradient against differences of the closed form itself.
    for sigma in [0.0, 0.3] {
        let g = lq.gradient(&THETA, sigma);
        for j in 0..3 {
            let h = 1e-5;
            let mut p = THETA;
            let mut m = THETA;
            p[j] += h;
            m[j] -= h;
            let fd = (lq.expected_return(&p, sigma) - lq.expected_return(&m, sigma)) / (2.0 * h);
            assert!(
                (fd - g[j]).abs() < 1e-6 * (1.0 + g[j].abs()),
                "{fd} vs {}",
                g[j]
            );
        }
    }
}

#[test]
fn fixed_seed_finite_differences_converge_as_eps_shrinks() {
    let lq = LinearQuadratic;
    let space = ParamSpace::unit(3);
    let eval = evaluator();
    let seeds = SeedStreams::new(9);
    let episodes = 50;
    let plan = seeds.scenario_plan(Seeding::Fixed, 0, 1, episodes);
    let pathwise = lq.pathwise_gradient(&THETA, plan.seeds_for(0));
    for (method, order) in [(Method::Central, 2.0), (Method::Forward, 1.0)] {
        let mut errors = Vec::new();
        for eps in [0.1, 0.03, 0.01, 0.003] {
            let settings = EstimatorSettings::new(method, Seeding::Fixed, episodes, eps, 0.1, 3);
            let est = Estimator::new(settings)
                .estimate(&eval, &lq, &space, &THETA, &seeds, 7, false)
                .unwrap();
            let err: f64 = est
                .gradient
                .iter()
                .zip(&pathwise)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            errors.push(err);
        }
        for w in errors.windows(2) {
            // Each eps is ~3.3x smaller: the error must fall at roughly the method's order.
            let ratio = w[0] / w[1];
            assert!(
                ratio > 3.3f64.powf(order) * 0.6,
                "{method}: errors {errors:?}"
            );
        }
    }

    // With many fixed scenarios, the fixed-seed gradient is the true gradient up to the
    // scenarios' sampling error.
    let reference = reference_gradient(&eval, &lq, &space, &THETA, 4000, 0.01, 3).unwrap();
    let truth = lq.gradient(&THETA, 0.0);
    for j in 0..3 {
        let err = (reference.gradient[j] - truth[j]).abs();
        assert!(
            err < 4.0 * reference.standard_error[j],
            "coordinate {j}: {err}"
        );
        assert!(
            err < 0.05 * truth[j].abs(),
            "coordinate {j}: {err} vs {}",
            truth[j]
        );
    }
}

#[test]
fn lr_parameter_is_unbiased_under_every_seeding() {
    let q = NoisyQuadratic::new(vec![1.0, -2.0, 0.5], vec![1.0, 0.5, 2.0], 0.3);
    let space = ParamSpace::new(vec![1.0, 2.0, 0.5]).unwrap();
    let theta = [0.2, 0.3, -0.1];
    let truth = q.gradient(&theta);
    for seeding in Seeding::ALL {
        let settings = EstimatorSettings {
            perturbations: 3,
            ..EstimatorSettings::new(Method::LrParameter, seeding, 2, 0.05, 0.3, 3)
        };
        let samples = estimates(&q, &space, &theta, settings, 6000);
        assert_unbiased(&format!("lr-parameter/{seeding}"), &samples, &truth);
    }
}

#[test]
fn lr_action_is_unbiased_under_every_seeding() {
    let lq = LinearQuadratic;
    let space = ParamSpace::unit(3);
    let sigma = 0.3;
    let truth = lq.gradient(&THETA, sigma);
    for seeding in Seeding::ALL {
        let settings = EstimatorSettings {
            perturbations: 4,
            ..EstimatorSettings::new(Method::LrAction, seeding, 8, 0.05, sigma, 3)
        };
        let samples = estimates(&lq, &space, &THETA, settings, 6000);
        assert_unbiased(&format!("lr-action/{seeding}"), &samples, &truth);
    }

    // The bandit form of the quadratic too (one step, independent seeding).
    let q = NoisyQuadratic::new(vec![1.0, -2.0], vec![1.0, 0.5], 0.2);
    let theta = [0.0, 0.0];
    let settings = EstimatorSettings::new(Method::LrAction, Seeding::Independent, 4, 0.05, 0.5, 2);
    let samples = estimates(&q, &ParamSpace::unit(2), &theta, settings, 4000);
    assert_unbiased("lr-action/bandit", &samples, &q.gradient(&theta));
}

#[test]
fn regression_agrees_with_central() {
    let lq = LinearQuadratic;
    let space = ParamSpace::new(vec![1.0, 0.5, 2.0]).unwrap();
    let eval = evaluator();
    let seeds = SeedStreams::new(21);
    let get = |method| {
        let settings = EstimatorSettings {
            perturbations: 12,
            ..EstimatorSettings::new(method, Seeding::Common, 20, 0.001, 0.1, 3)
        };
        Estimator::new(settings)
            .estimate(&eval, &lq, &space, &THETA, &seeds, 3, false)
            .unwrap()
            .gradient
    };
    let central = get(Method::Central);
    let regression = get(Method::Regression);
    let norm = central.iter().map(|g| g * g).sum::<f64>().sqrt();
    for j in 0..3 {
        assert!(
            (central[j] - regression[j]).abs() < 0.02 * norm,
            "central {central:?} vs regression {regression:?}"
        );
    }
}

/// Reports a divergence whenever it is evaluated outside [0, 1]^2.
struct Boxed;
impl Objective for Boxed {
    fn dim(&self) -> usize {
        2
    }
    fn rollout(&self, p: &[f64], seed: u64) -> Rollout {
        let outside = p.iter().any(|v| !(0.0..=1.0).contains(v));
        let r = -(p[0] - 2.0).powi(2) - p[1] * p[1] + 0.01 * ScenarioRng::new(seed).normal();
        let status = if outside {
            RolloutStatus::Diverged
        } else {
            RolloutStatus::Completed
        };
        Rollout::new(r, status, 1)
    }
}

#[test]
fn perturbations_respect_bounds_and_gradients_stay_sensible() {
    let space = ParamSpace::unit(2)
        .with_bounds(vec![0.0, 0.0], vec![1.0, 1.0])
        .unwrap();
    let eval = evaluator();
    // theta on the boundary: every perturbation would cross it without clamping.
    let theta = [1.0, 0.0];
    for method in [
        Method::Forward,
        Method::Central,
        Method::Regression,
        Method::LrParameter,
        Method::KohlStone,
    ] {
        let settings = EstimatorSettings::new(method, Seeding::Common, 2, 0.1, 0.1, 2);
        let est = Estimator::new(settings)
            .estimate(&eval, &Boxed, &space, &theta, &SeedStreams::new(1), 0, true)
            .unwrap();
        assert_eq!(
            est.counts.diverged, 0,
            "{method} evaluated outside the bounds"
        );
        if method != Method::LrParameter {
            // d/dx0 = -2 (1 - 2) = 2 > 0, d/dx1 = 0 at 0 (one-sided: -0.1).
            assert!(est.gradient[0] > 0.5, "{method}: {:?}", est.gradient);
        }
    }
}

#[test]
fn a_fixed_parameter_is_neither_stepped_nor_differenced() {
    // Parameter 1 held at 0.3: every method's gradient is 0 there and the free ones keep
    // their estimate's sign (the ascent direction, +); the differences spend no rollouts on it.
    let q = NoisyQuadratic::new(vec![1.0, -2.0, 0.5], vec![1.0, 0.5, 2.0], 0.0);
    let free = ParamSpace::new(vec![1.0; 3]).unwrap();
    let fixed = free.clone().with_fixed(1, 0.3).unwrap();
    assert!(fixed.is_fixed(1) && !fixed.is_fixed(0) && !free.is_fixed(1));
    let theta = [0.0, 0.3, 0.0];
    let eval = evaluator();
    for method in [
        Method::Forward,
        Method::Central,
        Method::KohlStone,
        Method::LrParameter,
    ] {
        let settings = EstimatorSettings::new(method, Seeding::Common, 2, 0.05, 0.1, 3);
        let run = |space: &ParamSpace| {
            Estimator::new(settings.clone())
                .estimate(&eval, &q, space, &theta, &SeedStreams::new(7), 0, false)
                .unwrap()
        };
        let (with, without) = (run(&fixed), run(&free));
        assert_eq!(with.gradient[1], 0.0, "{method:?}: {:?}", with.gradient);
        assert!(
            without.gradient[1] != 0.0,
            "{method:?}: {:?}",
            without.gradient
        );
        // Three likelihood-ratio pairs are too few for the free coordinates' signs.
        let signs_hold = !matches!(method, Method::LrParameter);
        for j in [0, 2] {
            assert!(
                !signs_hold || with.gradient[j] > 0.0,
                "{method:?}: {:?}",
                with.gradient
            );
        }
        if matches!(method, Method::Central) {
            assert_eq!(without.counts.rollouts - with.counts.rollouts, 2 * 2);
        }
    }
    // A fixed value must lie within the bounds.
    let bounded = free.with_bounds(vec![0.0; 3], vec![1.0; 3]).unwrap();
    assert!(bounded.with_fixed(1, 2.0).is_err());
}
