//! The gradient study reproduces the lecture's rates on the linear-quadratic system.

// Coordinate-by-coordinate checks read clearest indexed by the coordinate.
#![allow(clippy::needless_range_loop)]

use kestrel_config::Validate;
use kestrel_optim::prelude::*;
use kestrel_optim::study::{
    NOT_DIFFERENTIABLE, StudyConfig, StudyReport, StudyRow, run_study, run_study_with_progress,
};
use kestrel_optim::testing::{LinearQuadratic, NoisyQuadratic};
use std::sync::atomic::{AtomicU64, Ordering};

fn slope(report: &StudyReport, method: Method, seeding: Seeding) -> f64 {
    report
        .fits
        .iter()
        .find(|f| f.estimator == method && f.seeding == seeding)
        .unwrap()
        .slope
}

fn largest(report: &StudyReport, method: Method, seeding: Seeding) -> StudyRow {
    report
        .rows
        .iter()
        .filter(|r| r.estimator == method && r.seeding == seeding)
        .max_by_key(|r| r.n)
        .unwrap()
        .clone()
}

#[test]
fn study_reproduces_the_lectures_rates_on_the_lq_system() {
    let lq = LinearQuadratic;
    let space = ParamSpace::unit(3);
    let theta = [0.5, 0.5, 0.0];
    let config = StudyConfig {
        min_rollouts: 24,
        max_rollouts: 3072,
        budgets: 6,
        repetitions: 16,
        reference_episodes: 20_000,
        action_sigmas: vec![0.03, 0.1],
        eps_grid: (0..13).map(|i| 0.005 * 1.5f64.powi(i)).collect(),
        seed: 4,
        ..StudyConfig::default()
    }
    .validated()
    .unwrap();
    let eval = LocalEvaluator::new(2).unwrap();
    let report = run_study(&eval, &lq, &space, &theta, &config).unwrap();
    for r in &report.rows {
        eprintln!(
            "{:>13} {:>11} n={:>5} eps={:<6.4} rmse={:.4} cos={:.3}",
            r.estimator.name(),
            r.seeding.name(),
            r.n,
            r.eps,
            r.rmse,
            r.cosine
        );
    }
    for f in &report.fits {
        eprintln!("{} {} slope {:.3}", f.estimator, f.seeding, f.slope);
    }

    // The reference is the true gradient up to its stated error.
    let truth = lq.gradient(&theta, 0.0);
    for j in 0..3 {
        assert!(
            (report.reference.gradient[j] - truth[j]).abs()
                < 4.0 * report.reference.standard_error[j]
        );
    }

    // Fixed seeds: N^-1/2 for every finite difference. Fresh scenarios: the best eps must
    // trade bias against noise, and the rate drops towards the lecture's N^-2/5 (central)
    // and N^-1/4 (forward).
    for method in [Method::Forward, Method::Central, Method::Regression] {
        let fixed = slope(&report, method, Seeding::Fixed);
        assert!(
            (-0.6..=-0.4).contains(&fixed),
            "fixed-seed {method} slope {fixed}"
        );
    }
    let fixed = slope(&report, Method::Central, Seeding::Fixed);
    let independent = slope(&report, Method::Central, Seeding::Independent);
    assert!(
        independent > fixed + 0.05,
        "central: independent {independent} vs fixed {fixed}"
    );
    let fixed = slope(&report, Method::Forward, Seeding::Fixed);
    let independent = slope(&report, Method::Forward, Seeding::Independent);
    assert!(
        independent > fixed + 0.15,
        "forward: independent {independent} vs fixed {fixed}"
    );
    let big_fixed = largest(&report, Method::Central, Seeding::Fixed);
    let big_independent = largest(&report, Method::Central, Seeding::Independent);
    assert!(big_independent.rmse > 3.0 * big_fixed.rmse);
    for seeding in Seeding::ALL {
        assert!(largest(&report, Method::LrParameter, seeding).cosine > 0.9);
    }

    // Serialises as the CLI's --json contract.
    let json = serde_json::to_value(&report).unwrap();
    assert!(json["reference"]["gradient"].is_array());
    assert_eq!(json["rows"][0]["estimator"], "forward");
    assert!(json["rows"][0]["cosine"].is_number());
    assert!(json["fits"][0]["slope"].is_number());
}

/// Counts its rollouts (explorations included).
struct Counting(AtomicU64);

impl Objective for Counting {
    fn dim(&self) -> usize {
        3
    }
    fn rollout(&self, params: &[f64], seed: u64) -> Rollout {
        self.0.fetch_add(1, Ordering::Relaxed);
        LinearQuadratic.rollout(params, seed)
    }
    fn as_exploring(&self) -> Option<&dyn ExploringObjective> {
        Some(self)
    }
}

impl ExploringObjective for Counting {
    fn explore(&self, p: &[f64], s: u64, e: u64, sigma: f64, out: &mut ExploredRollout) {
        self.0.fetch_add(1, Ordering::Relaxed);
        LinearQuadratic.explore(p, s, e, sigma, out)
    }
}

#[test]
fn planned_rollouts_is_what_a_study_runs_and_progress_sees_every_row() {
    let objective = Counting(AtomicU64::new(0));
    let config = StudyConfig {
        min_rollouts: 10,
        max_rollouts: 200,
        budgets: 4,
        repetitions: 2,
        eps_grid: vec![0.01, 0.1],
        reference_episodes: 50,
        ..StudyConfig::default()
    }
    .validated()
    .unwrap();
    let eval = LocalEvaluator::new(2).unwrap();
    let mut seen = 0;
    let report = run_study_with_progress(
        &eval,
        &objective,
        &ParamSpace::unit(3),
        &[0.5, 0.5, 0.0],
        &config,
        |_| seen += 1,
    )
    .unwrap();
    assert_eq!(seen, report.rows.len());
    assert_eq!(
        objective.0.load(Ordering::Relaxed) as usize,
        config.planned_rollouts(3, false)
    );
    // The default estimators include analytic; this objective has no exact gradient.
    assert_eq!(report.skipped.len(), 1);
    assert_eq!(report.reference.estimator, Method::Central);
    assert_eq!(report.reference.rollouts, 2 * 3 * 50);

    let bad = StudyConfig {
        estimators: vec![Method::KohlStone],
        ..StudyConfig::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("key `estimators`")
    );
}

/// A study of central differences and the analytic gradient on `objective` at theta, the
/// analytic gradient counted at `cost` rollouts.
fn analytic_study(objective: &dyn Objective, cost: f64) -> StudyReport {
    let config = StudyConfig {
        estimators: vec![Method::Central, Method::Analytic],
        seedings: vec![Seeding::Fixed, Seeding::Independent],
        min_rollouts: 12,
        max_rollouts: 768,
        budgets: 4,
        repetitions: 8,
        eps_grid: vec![0.01, 0.1],
        reference_episodes: 4000,
        analytic_cost: Some(cost),
        seed: 2,
        ..StudyConfig::default()
    }
    .validated()
    .unwrap();
    let eval = LocalEvaluator::new(2).unwrap();
    run_study(
        &eval,
        objective,
        &ParamSpace::unit(3),
        &[0.5, 0.5, 0.0],
        &config,
    )
    .unwrap()
}

fn rows_of(report: &StudyReport, method: Method, seeding: Seeding) -> Vec<StudyRow> {
    report
        .rows
        .iter()
        .filter(|r| r.estimator == method && r.seeding == seeding)
        .cloned()
        .collect()
}

#[test]
fn on_the_lq_system_analytic_beats_central_at_every_equal_budget() {
    // Counted at 2 rollouts a gradient, analytic averages 3 times the scenarios central's
    // 6 rollouts a scenario do, with no truncation error: its RMSE is about sqrt(3) times
    // smaller, and it falls like N^-1/2 under both seedings.
    let report = analytic_study(&LinearQuadratic, 2.0);
    assert_eq!(report.reference.estimator, Method::Analytic);
    assert_eq!(report.reference.eps, 0.0);
    for seeding in [Seeding::Fixed, Seeding::Independent] {
        let analytic = rows_of(&report, Method::Analytic, seeding);
        let central = rows_of(&report, Method::Central, seeding);
        assert_eq!(analytic.len(), central.len());
        for (a, c) in analytic.iter().zip(&central) {
            // The same budgets: 12 rollouts are 6 gradients or 2 scenarios.
            assert_eq!((a.n, a.episodes), (c.n, 3 * c.episodes), "{a:?} {c:?}");
            assert!(a.rmse < c.rmse, "{seeding}: {a:?} vs {c:?}");
        }
        let fit = report
            .fits
            .iter()
            .find(|f| f.estimator == Method::Analytic && f.seeding == seeding)
            .unwrap();
        assert!((-0.65..=-0.35).contains(&fit.slope), "{fit:?}");
    }
    // Central differences of eps 0.01 on the reference's scenarios: the analytic reference
    // to their truncation.
    let agreement = report.reference_agreement.as_ref().unwrap();
    assert!(agreement.cosine > 0.99999, "{agreement:?}");
    assert!(agreement.relative_error < 1e-3, "{agreement:?}");
    let fd = report.finite_difference_reference.as_ref().unwrap();
    assert_eq!((fd.estimator, fd.rollouts), (Method::Central, 6 * 4000));
    let cost = report.analytic_cost.as_ref().unwrap();
    assert_eq!(cost.rollout_equivalents, 2.0);
    assert!(cost.measured_rollout_equivalents > 0.0 && cost.rounds.len() == 5);
}

#[test]
fn where_every_scenario_has_the_same_gradient_analytic_has_no_error_and_central_some() {
    // Additive noise only (the optimum does not move): each scenario's gradient is the
    // closed form, so the analytic estimate is the reference to rounding; central
    // differences see the noise under independent seeding.
    struct Shifted(NoisyQuadratic);
    impl Objective for Shifted {
        fn dim(&self) -> usize {
            3
        }
        fn rollout(&self, p: &[f64], seed: u64) -> Rollout {
            let noise = ScenarioRng::new(seed).normal();
            let r = self.0.rollout(p, 0);
            Rollout::completed(r.episode_return + noise, 1)
        }
        fn as_differentiable(&self) -> Option<&dyn Differentiable> {
            Some(self)
        }
    }
    impl Differentiable for Shifted {
        fn gradient(&self, p: &[f64], seed: u64, out: &mut [f64]) -> Rollout {
            out.copy_from_slice(&self.0.gradient(p));
            self.rollout(p, seed)
        }
    }
    let q = Shifted(NoisyQuadratic::new(
        vec![1.0, -2.0, 0.5],
        vec![1.0, 3.0, 0.5],
        0.0,
    ));
    let report = analytic_study(&q, 6.0);
    let g = report
        .reference
        .scaled_gradient
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt();
    for row in rows_of(&report, Method::Analytic, Seeding::Independent) {
        assert!(row.rmse <= 1e-12 * g, "{row:?}");
        assert!(row.cosine > 1.0 - 1e-12, "{row:?}");
    }
    for row in rows_of(&report, Method::Central, Seeding::Independent) {
        assert!(row.rmse > 1e-3 * g, "{row:?}");
    }
}

#[test]
fn without_an_exact_gradient_analytic_is_skipped_with_the_reason() {
    /// The LQ system with its gradient hidden, as the gait's contacts hide one.
    struct Opaque;
    impl Objective for Opaque {
        fn dim(&self) -> usize {
            3
        }
        fn rollout(&self, p: &[f64], seed: u64) -> Rollout {
            LinearQuadratic.rollout(p, seed)
        }
    }
    let config = StudyConfig {
        estimators: vec![Method::Central, Method::Analytic],
        seedings: vec![Seeding::Fixed],
        min_rollouts: 12,
        max_rollouts: 48,
        budgets: 2,
        repetitions: 2,
        reference_episodes: 50,
        ..StudyConfig::default()
    }
    .validated()
    .unwrap();
    let eval = LocalEvaluator::new(1).unwrap();
    let space = ParamSpace::unit(3);
    let report = run_study(&eval, &Opaque, &space, &[0.5, 0.5, 0.0], &config).unwrap();
    assert_eq!(report.reference.estimator, Method::Central);
    assert!(report.finite_difference_reference.is_none());
    assert!(report.reference_agreement.is_none() && report.analytic_cost.is_none());
    assert!(report.rows.iter().all(|r| r.estimator == Method::Central));
    assert_eq!(report.rows.len(), 2);
    assert_eq!(report.skipped.len(), 1);
    assert_eq!(report.skipped[0].estimator, Method::Analytic);
    assert_eq!(report.skipped[0].reason, NOT_DIFFERENTIABLE);
    assert!(NOT_DIFFERENTIABLE.contains("no exact gradient"));
}
