//! The analytic estimator against gradients in closed form: exact to rounding.

use kestrel_optim::prelude::*;
use kestrel_optim::testing::{LinearQuadratic, NoisyQuadratic};

const THETA: [f64; 3] = [0.5, 0.5, 0.0];

fn analytic(seeding: Seeding, episodes: usize) -> Estimator {
    Estimator::new(EstimatorSettings::new(
        Method::Analytic,
        seeding,
        episodes,
        0.0,
        0.0,
        3,
    ))
}

#[test]
fn on_fixed_scenarios_it_is_the_exact_pathwise_gradient() {
    let seeds = SeedStreams::new(7);
    let eval = LocalEvaluator::new(2).unwrap();
    let space = ParamSpace::unit(3);
    let est = analytic(Seeding::Fixed, 16)
        .estimate(&eval, &LinearQuadratic, &space, &THETA, &seeds, 0, false)
        .unwrap();
    let plan = seeds.scenario_plan(Seeding::Fixed, 0, 1, 16);
    let exact = LinearQuadratic.pathwise_gradient(&THETA, plan.seeds_for(0));
    for (a, e) in est.gradient.iter().zip(&exact) {
        assert!((a - e).abs() <= 1e-12 * e.abs().max(1.0), "{a} vs {e}");
    }
    // One dual-number episode per scenario, and theta's return on them comes with it.
    assert_eq!(est.counts.rollouts, 16);
    let mean = eval
        .evaluate(&LinearQuadratic, &THETA, plan.seeds_for(0))
        .unwrap()
        .mean_return;
    assert_eq!(est.center_return, Some(mean));
}

#[test]
fn without_noise_it_is_the_closed_form_gradient_under_every_seeding() {
    let objective = NoisyQuadratic::new(vec![1.0, -2.0, 0.5], vec![1.0, 3.0, 0.5], 0.0);
    let eval = LocalEvaluator::new(1).unwrap();
    for seeding in [Seeding::Fixed, Seeding::Common, Seeding::Independent] {
        let est = analytic(seeding, 3)
            .estimate(
                &eval,
                &objective,
                &ParamSpace::unit(3),
                &THETA,
                &SeedStreams::new(1),
                4,
                true,
            )
            .unwrap();
        assert_eq!(est.gradient, objective.gradient(&THETA), "{seeding:?}");
    }
}

#[test]
fn with_independent_scenarios_it_is_unbiased_for_the_expected_gradient() {
    let eval = LocalEvaluator::new(2).unwrap();
    let space = ParamSpace::unit(3);
    let mut estimator = analytic(Seeding::Independent, 8);
    let reps = 200;
    let mut mean = [0.0; 3];
    let mut square = [0.0; 3];
    for r in 0..reps {
        let g = estimator
            .estimate(
                &eval,
                &LinearQuadratic,
                &space,
                &THETA,
                &SeedStreams::new(r),
                0,
                false,
            )
            .unwrap()
            .gradient;
        for j in 0..3 {
            mean[j] += g[j] / reps as f64;
            square[j] += g[j] * g[j] / reps as f64;
        }
    }
    let truth = LinearQuadratic.gradient(&THETA, 0.0);
    for j in 0..3 {
        let se = ((square[j] - mean[j] * mean[j]) / reps as f64).sqrt();
        assert!(
            (mean[j] - truth[j]).abs() < 4.0 * se + 1e-9,
            "{j}: {} vs {} (se {se})",
            mean[j],
            truth[j]
        );
    }
}

#[test]
fn results_are_identical_for_any_thread_count() {
    let space = ParamSpace::unit(3);
    let run = |threads| {
        analytic(Seeding::Common, 9)
            .estimate(
                &LocalEvaluator::new(threads).unwrap(),
                &LinearQuadratic,
                &space,
                &THETA,
                &SeedStreams::new(3),
                2,
                false,
            )
            .unwrap()
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn an_objective_without_a_gradient_is_refused_by_name() {
    struct Opaque;
    impl Objective for Opaque {
        fn dim(&self) -> usize {
            1
        }
        fn rollout(&self, p: &[f64], _seed: u64) -> Rollout {
            Rollout::completed(-p[0] * p[0], 1)
        }
    }
    let err = Estimator::new(EstimatorSettings::new(
        Method::Analytic,
        Seeding::Fixed,
        1,
        0.0,
        0.0,
        1,
    ))
    .estimate(
        &LocalEvaluator::new(1).unwrap(),
        &Opaque,
        &ParamSpace::unit(1),
        &[0.0],
        &SeedStreams::new(0),
        0,
        false,
    )
    .unwrap_err();
    assert_eq!(err, OptimError::NotDifferentiable);
    assert!(
        err.to_string().contains("search.method `analytic`"),
        "{err}"
    );
}
