//! The wind sweep of a hover run's held-out evaluation: the initial and the final controller
//! in each of the competition's winds, on the same held-out scenarios, so that a controller
//! tuned in calm air shows how it fares in wind (and one tuned in wind how it fares in the
//! other wind).

use kestrel_config::{KeyError, Valid};
use kestrel_sim::helicopter::{HoverEnvConfig, WindKind};
use serde::Serialize;

use super::score::HoverScore;

/// The winds of the sweep, in the order their objectives follow the search objective in
/// `HoverTask::objectives()`: the 2008 competition's constant wind, then the 2009
/// competition's sinusoidal wind.
pub const WIND_SWEEP: [WindKind; 2] = [WindKind::Constant, WindKind::Sinusoidal];

/// The sweep's environments: `base` (the run's own, gusts and wind scales included) with
/// each wind of [`WIND_SWEEP`], named `wind=KIND`.
///
/// Each is checked here, where it is derived; the error's key is relative to `[env]`, and it
/// names the setting.
pub fn wind_settings(
    base: &Valid<HoverEnvConfig>,
) -> Result<Vec<(String, Valid<HoverEnvConfig>)>, KeyError> {
    WIND_SWEEP
        .iter()
        .map(|&kind| {
            let mut env = HoverEnvConfig::clone(base);
            env.wind.kind = kind;
            let setting = format!("wind={}", kind_name(kind));
            let env = Valid::new(env).map_err(|e| KeyError {
                expected: format!("{} in the wind sweep's setting {setting}", e.expected),
                ..e
            })?;
            Ok((setting, env))
        })
        .collect()
}

/// The config name of a wind kind.
fn kind_name(kind: WindKind) -> &'static str {
    match kind {
        WindKind::None => "none",
        WindKind::Constant => "constant",
        WindKind::Sinusoidal => "sinusoidal",
    }
}

/// One wind of the sweep: the initial and the final parameters on the held-out scenarios.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WindRow {
    /// Which wind, e.g. `wind=constant`.
    pub setting: String,
    /// Mean held-out return of the final parameters in this wind.
    pub objective: f64,
    /// The same for the initial parameters.
    pub initial_objective: f64,
    /// RMS position error of the final parameters, m.
    pub rms_position_m: f64,
    /// RMS position error of the initial parameters, m.
    pub initial_rms_position_m: f64,
    /// Episodes of the final parameters that crashed.
    pub crashes: u32,
    /// Episodes of the initial parameters that crashed.
    pub initial_crashes: u32,
}

impl WindRow {
    /// The row of `setting` from the `initial` and `last` scores.
    pub fn new(setting: &str, initial: &HoverScore, last: &HoverScore) -> Self {
        Self {
            setting: setting.to_owned(),
            objective: last.objective,
            initial_objective: initial.objective,
            rms_position_m: last.rms_position_m,
            initial_rms_position_m: initial.rms_position_m,
            crashes: last.crashes,
            initial_crashes: initial.crashes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::{HoverConfig, HoverTask};
    use crate::{Evaluation, Task};
    use kestrel_config::Validate;
    use kestrel_optim::LocalEvaluator;

    fn short_task(configure: impl FnOnce(&mut HoverConfig)) -> HoverTask {
        let mut config = HoverConfig::default();
        config.env.episode_steps = 150;
        configure(&mut config);
        HoverTask::new(config.validated().unwrap()).unwrap()
    }

    #[test]
    fn the_sweep_is_bit_identical_on_one_and_three_threads() {
        let task = short_task(|_| {});
        let seeds = task.held_out_seeds(5);
        // A gain too high for wind, so that the sweep has crashes to count as well.
        let mut theta = task.initial().to_vec();
        theta[6] *= 12.0;
        let one = task
            .evaluate(
                &LocalEvaluator::new(1).unwrap(),
                task.initial(),
                &theta,
                &seeds,
            )
            .unwrap();
        let three = task
            .evaluate(
                &LocalEvaluator::new(3).unwrap(),
                task.initial(),
                &theta,
                &seeds,
            )
            .unwrap();
        assert_eq!(one, three);
        let bits = |e: &super::super::HoverEvaluation| {
            e.wind
                .iter()
                .map(|w| (w.objective.to_bits(), w.rms_position_m.to_bits(), w.crashes))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&one), bits(&three));
        assert_eq!(one.wind.len(), 2);
        assert_eq!(one.objectives(), [one.initial_objective, one.objective]);
    }

    #[test]
    fn each_wind_scores_as_a_task_built_in_that_wind() {
        let calm = short_task(|_| {});
        let seeds = calm.held_out_seeds(3);
        let eval = LocalEvaluator::new(2).unwrap();
        let sweep = calm
            .wind_sweep(&eval, calm.initial(), calm.initial(), &seeds)
            .unwrap();
        for (row, kind) in sweep.iter().zip(WIND_SWEEP) {
            let windy = short_task(|c| c.env.wind.kind = kind);
            let score = windy.score(&eval, windy.initial(), &seeds).unwrap();
            assert_eq!(row.objective, score.objective, "{}", row.setting);
            assert_eq!(row.initial_objective, score.objective);
            assert_eq!(row.rms_position_m, score.rms_position_m);
            // Wind costs the weak baseline: it scores worse than in calm air.
            assert!(row.objective < calm.score(&eval, calm.initial(), &seeds).unwrap().objective);
        }
        // Objectives: the search's first, then the sweep's in WIND_SWEEP's order.
        let all = calm.objectives();
        assert_eq!(all.len(), 1 + WIND_SWEEP.len());
        assert!(std::ptr::addr_eq(all[0], calm.objective()));
        let settings = wind_settings(&calm.config().part()).unwrap();
        for (objective, (_, env)) in all[1..].iter().zip(settings) {
            let direct = objective.rollout(calm.initial(), seeds[0]);
            let windy = short_task(|c| c.env = env.into_inner());
            assert_eq!(direct, windy.objective().rollout(calm.initial(), seeds[0]));
        }
    }

    #[test]
    fn the_sweep_changes_the_wind_and_nothing_else() {
        let mut base = HoverEnvConfig::default();
        base.wind.max_speed_m_s = 3.0;
        base.episode_steps = 77;
        let settings = wind_settings(&base.clone().validated().unwrap()).unwrap();
        let names: Vec<&str> = settings.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["wind=constant", "wind=sinusoidal"]);
        for ((_, env), kind) in settings.iter().zip(WIND_SWEEP) {
            let mut back = env.clone().into_inner();
            assert_eq!(back.wind.kind, kind);
            back.wind.kind = base.wind.kind;
            assert_eq!(back, base);
        }
    }
}
