//! The analytic estimator beside central differences at the same rollout budget: what the
//! study's table, claims and JSON report of the lecture's first row.

use kestrel_optim::study::{StudyReport, StudyRow};
use kestrel_optim::{Method, Seeding};
use serde::Serialize;

/// One budget: the analytic row and the central row of the same seeding nearest to it in
/// rollouts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EqualBudget {
    /// Seeding of both rows.
    pub seeding: Seeding,
    /// The analytic row's budget in rollouts (its gradients at their cost).
    pub analytic_n: usize,
    /// Gradients per analytic estimate.
    pub analytic_gradients: usize,
    /// The analytic row's RMSE against the reference (scale units).
    pub analytic_rmse: f64,
    /// Its mean cosine to the reference.
    pub analytic_cosine: f64,
    /// The central row's rollouts per estimate.
    pub central_n: usize,
    /// Its scenarios.
    pub central_episodes: usize,
    /// Its RMSE against the reference (scale units).
    pub central_rmse: f64,
    /// Its mean cosine to the reference.
    pub central_cosine: f64,
    /// `central_rmse / analytic_rmse`: how many times more accurate analytic is.
    pub central_over_analytic: f64,
}

fn rows_of(report: &StudyReport, method: Method, seeding: Seeding) -> Vec<&StudyRow> {
    report
        .rows
        .iter()
        .filter(|r| r.estimator == method && r.seeding == seeding)
        .collect()
}

/// Every analytic row with the central row of its seeding nearest to it in budget (by
/// ratio), for the seedings that ran both.
pub fn equal_budget(report: &StudyReport) -> Vec<EqualBudget> {
    let mut out = Vec::new();
    for seeding in Seeding::ALL {
        let central = rows_of(report, Method::Central, seeding);
        for a in rows_of(report, Method::Analytic, seeding) {
            let distance = |r: &&StudyRow| (r.n as f64 / a.n as f64).ln().abs();
            let Some(c) = central
                .iter()
                .min_by(|x, y| distance(x).total_cmp(&distance(y)))
            else {
                continue;
            };
            out.push(EqualBudget {
                seeding,
                analytic_n: a.n,
                analytic_gradients: a.episodes,
                analytic_rmse: a.rmse,
                analytic_cosine: a.cosine,
                central_n: c.n,
                central_episodes: c.episodes,
                central_rmse: c.rmse,
                central_cosine: c.cosine,
                central_over_analytic: c.rmse / a.rmse,
            });
        }
    }
    out
}

/// The claim at each seeding's largest common budget: analytic is the more accurate.
pub fn claims(report: &StudyReport) -> Vec<String> {
    let verdict = |ok: bool| if ok { "holds" } else { "DOES NOT HOLD" };
    let rows = equal_budget(report);
    Seeding::ALL
        .iter()
        .filter_map(|&seeding| rows.iter().rfind(|r| r.seeding == seeding))
        .map(|r| {
            format!(
                "analytic vs central, {} seeds, N {} vs {}: rmse {:.4e} < {:.4e} ({:.1}x): {}",
                r.seeding,
                r.analytic_n,
                r.central_n,
                r.analytic_rmse,
                r.central_rmse,
                r.central_over_analytic,
                verdict(r.analytic_rmse < r.central_rmse)
            )
        })
        .collect()
}
