//! The study's rows: for each estimator and seeding, the best eps of the grid at each budget,
//! its RMSE and mean cosine against the reference over fresh-seeded repetitions.

use super::budget::{analytic_layout, geometric_range, layout};
use super::{Reference, StudyConfig, StudyRow};
use crate::linalg::cosine;
use crate::{
    Estimator, EstimatorSettings, Evaluator, Method, Objective, OptimError, ParamSpace,
    SeedStreams, Seeding,
};

/// What every row of one study shares.
pub(super) struct Study<'a> {
    pub eval: &'a dyn Evaluator,
    pub objective: &'a dyn Objective,
    pub space: &'a ParamSpace,
    pub theta: &'a [f64],
    pub config: &'a StudyConfig,
    pub seeds: SeedStreams,
    pub reference: &'a Reference,
    /// Rollouts one analytic gradient counts for (`None`: the study has no analytic rows).
    pub analytic_cost: Option<f64>,
}

/// One layout of a budget: scenarios, perturbations and the rollouts it counts for.
struct Layout {
    episodes: usize,
    perturbations: usize,
    n: usize,
}

impl Study<'_> {
    /// The distinct layouts of the budgets for `method`, in budget order.
    fn layouts(&self, method: Method) -> Vec<Layout> {
        let config = self.config;
        let dim = self.space.dim();
        let budgets = geometric_range(config.min_rollouts, config.max_rollouts, config.budgets);
        let mut out: Vec<Layout> = Vec::new();
        for b in budgets {
            let layout = match (method, self.analytic_cost) {
                (Method::Analytic, Some(cost)) => {
                    let (episodes, n) = analytic_layout(b, cost);
                    Layout {
                        episodes,
                        perturbations: 0,
                        n,
                    }
                }
                _ => {
                    let (episodes, perturbations) = layout(method, dim, b, config.perturbations);
                    let n = method.rollouts_per_estimate(dim, episodes, perturbations);
                    Layout {
                        episodes,
                        perturbations,
                        n,
                    }
                }
            };
            let repeated = out.last().is_some_and(|l| {
                (l.episodes, l.perturbations) == (layout.episodes, layout.perturbations)
            });
            if !repeated {
                out.push(layout);
            }
        }
        out
    }

    /// The best row of each budget for one estimator and seeding, in budget order, each
    /// passed to `progress` as it is finished.
    pub fn series(
        &self,
        method: Method,
        seeding: Seeding,
        progress: &mut dyn FnMut(&StudyRow),
    ) -> Result<Vec<StudyRow>, OptimError> {
        let config = self.config;
        // The analytic gradient perturbs nothing: one "eps", reported as 0.
        let grid: &[f64] = match method {
            Method::LrAction => &config.action_sigmas,
            Method::Analytic => &[0.0],
            _ => &config.eps_grid,
        };
        let layouts = self.layouts(method);
        let mut rows = Vec::with_capacity(layouts.len());
        for l in layouts {
            let mut best: Option<StudyRow> = None;
            for &eps in grid {
                let settings = EstimatorSettings {
                    method,
                    seeding,
                    episodes: l.episodes,
                    eps,
                    perturbations: l.perturbations,
                    sigma: eps,
                };
                let row = self.row(settings, l.n)?;
                if best.as_ref().is_none_or(|b| row.rmse < b.rmse) {
                    best = Some(row);
                }
            }
            let best = best.expect("grids are non-empty");
            progress(&best);
            rows.push(best);
        }
        Ok(rows)
    }

    /// One estimator setting's RMSE and mean cosine against the reference over the
    /// repetitions, each with fresh seeds; `n` is the rollouts it counts for.
    fn row(&self, settings: EstimatorSettings, n: usize) -> Result<StudyRow, OptimError> {
        let reference = &self.reference.scaled_gradient;
        let (method, seeding, episodes, eps) = (
            settings.method,
            settings.seeding,
            settings.episodes,
            settings.eps,
        );
        let mut estimator = Estimator::new(settings);
        let mut sq = 0.0;
        let mut cos = 0.0;
        for r in 0..self.config.repetitions {
            let seeds = self.seeds.repetition(r as u64);
            let est = estimator.estimate(
                self.eval,
                self.objective,
                self.space,
                self.theta,
                &seeds,
                0,
                false,
            )?;
            let scaled = self.space.to_scaled(&est.gradient);
            sq += scaled
                .iter()
                .zip(reference)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>();
            cos += cosine(&scaled, reference);
        }
        let repetitions = self.config.repetitions as f64;
        Ok(StudyRow {
            estimator: method,
            seeding,
            n,
            episodes,
            eps,
            rmse: (sq / repetitions).sqrt(),
            cosine: cos / repetitions,
        })
    }
}
