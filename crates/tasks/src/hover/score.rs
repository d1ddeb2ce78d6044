//! What a hover run reports about held-out episodes.

use std::fmt;

use kestrel_optim::{Evaluation, RolloutStatus};
use serde::Serialize;

use super::objective::metric;
use super::wind::WindRow;

/// The held-out metrics of one parameter vector.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoverScore {
    /// Mean episode return.
    pub objective: f64,
    /// Root mean square position error over every flown control step, m.
    pub rms_position_m: f64,
    /// Episodes that crashed or diverged.
    pub crashes: u32,
}

impl HoverScore {
    /// The score of held-out rollouts, reduced in seed order.
    pub fn of(evaluation: &Evaluation) -> Self {
        let mut steps = 0u64;
        let mut squared = 0.0;
        let mut crashes = 0;
        for r in &evaluation.rollouts {
            steps += r.steps;
            squared += r.metrics[metric::SUM_SQUARED_POSITION_M2];
            crashes += u32::from(r.status != RolloutStatus::Completed);
        }
        Self {
            objective: evaluation.mean_return,
            rms_position_m: if steps == 0 {
                0.0
            } else {
                (squared / steps as f64).sqrt()
            },
            crashes,
        }
    }
}

impl fmt::Display for HoverScore {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "objective {}, rms position {:.4} m, crashes {}",
            self.objective, self.rms_position_m, self.crashes
        )
    }
}

/// summary.json's `eval` for a hover run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoverEvaluation {
    /// Mean held-out return of the final parameters.
    pub objective: f64,
    /// Mean held-out return of the initial parameters, same seeds.
    pub initial_objective: f64,
    /// Held-out episodes.
    pub episodes: usize,
    /// Control steps per episode.
    pub episode_steps: u32,
    /// RMS position error of the final parameters, m.
    pub rms_position_m: f64,
    /// RMS position error of the initial parameters, m.
    pub initial_rms_position_m: f64,
    /// Episodes of the final parameters that crashed.
    pub crashes: u32,
    /// Episodes of the initial parameters that crashed.
    pub initial_crashes: u32,
    /// The initial and final parameters in each wind of the sweep, on the same episodes.
    pub wind: Vec<WindRow>,
}

impl HoverEvaluation {
    /// The block for `initial` and `last` scored on `episodes` episodes of `episode_steps`,
    /// with the `wind` sweep.
    pub fn new(
        initial: &HoverScore,
        last: &HoverScore,
        episodes: usize,
        episode_steps: u32,
        wind: Vec<WindRow>,
    ) -> Self {
        Self {
            objective: last.objective,
            initial_objective: initial.objective,
            episodes,
            episode_steps,
            rms_position_m: last.rms_position_m,
            initial_rms_position_m: initial.rms_position_m,
            crashes: last.crashes,
            initial_crashes: initial.crashes,
            wind,
        }
    }
}

impl crate::Evaluation for HoverEvaluation {
    fn objectives(&self) -> [f64; 2] {
        [self.initial_objective, self.objective]
    }
}

impl fmt::Display for HoverEvaluation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "held-out ({} episodes of {} steps): objective {:.3} (initial {:.3}, ratio of costs \
             {:.3}), rms position {:.3} m (initial {:.3} m), crashes {} (initial {})",
            self.episodes,
            self.episode_steps,
            self.objective,
            self.initial_objective,
            self.objective / self.initial_objective,
            self.rms_position_m,
            self.initial_rms_position_m,
            self.crashes,
            self.initial_crashes
        )?;
        for w in &self.wind {
            write!(
                f,
                "\n  {:<16} objective {:.3} (initial {:.3}, ratio of costs {:.3}), rms position \
                 {:.3} m (initial {:.3} m), crashes {} (initial {})",
                w.setting,
                w.objective,
                w.initial_objective,
                w.objective / w.initial_objective,
                w.rms_position_m,
                w.initial_rms_position_m,
                w.crashes,
                w.initial_crashes
            )?;
        }
        Ok(())
    }
}
