//! The gradient study reproduces the lecture's rates on the linear-quadratic system.

// Coordinate-by-coordinate checks read clearest indexed by the coordinate.
#![allow(clippy::needless_range_loop)]

use kestrel_optim::prelude::*;
use kestrel_optim::study::{
    StudyConfig, StudyReport, StudyRow, run_study, run_study_with_progress,
};
use kestrel_optim::testing::LinearQuadratic;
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
    };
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
    };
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
        config.planned_rollouts(3)
    );
    assert_eq!(report.reference.rollouts, 2 * 3 * 50);

    let bad = StudyConfig {
        estimators: vec![Method::KohlStone],
        ..StudyConfig::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("key `gradient.estimators`")
    );
}
