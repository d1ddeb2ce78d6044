//! The iterate a search ends with: the best it evaluated (or the last), and the scenarios
//! on which "best" is decided.
//!
//! Under `fixed` seeding the search's own scenarios make the objective exact, so every
//! iterate's score there (the history's objective column) is comparable and the best is
//! simply the highest. Under `common` and `independent` seeding each iteration is scored on
//! scenarios of its own, and the highest of those scores is mostly the luckiest draw; so
//! every iterate is also scored on one *selection set*, a common set of scenarios of its own
//! seed stream that the search never estimates on, and the best there is kept.

use serde::{Deserialize, Serialize};

use crate::{
    Evaluator, EvaluatorError, Objective, RolloutCounts, SearchConfig, SeedStreams, Seeding,
};

/// Which iterate a run ends with (the config's `search.keep`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Keep {
    /// The best iterate evaluated: on the search's scenarios under `fixed` seeding, on the
    /// selection set otherwise.
    #[default]
    Best,
    /// The last iterate, whatever it scores.
    Last,
}

impl Keep {
    /// The config name (`best`, `last`).
    pub fn name(self) -> &'static str {
        match self {
            Keep::Best => "best",
            Keep::Last => "last",
        }
    }
}

/// An evaluated iterate: part of the checkpointed [`SearchState`](crate::SearchState).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestIterate {
    /// Its parameters.
    pub theta: Vec<f64>,
    /// Steps the search had taken to reach it: 0 is the initial point, the search's
    /// iteration count the last iterate.
    pub iteration: u64,
    /// Its mean return on the scenarios iterates are compared on ([`Basis`]).
    pub objective: f64,
}

/// The scenarios iterates are compared on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Basis {
    /// The search's own (`fixed` seeding): the history's objective column.
    Search,
    /// The selection set (`common` and `independent` seeding).
    Selection,
}

impl Basis {
    /// The basis of a search with `seeding`.
    pub fn of(seeding: Seeding) -> Self {
        match seeding {
            Seeding::Fixed => Basis::Search,
            Seeding::Common | Seeding::Independent => Basis::Selection,
        }
    }
}

/// The iterate a finished search ends with, and how it was chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct Chosen {
    /// The iterate; its `objective` is NaN under `keep = "last"` (nothing compared).
    pub iterate: BestIterate,
    /// How it was chosen.
    pub keep: Keep,
    /// The scenarios it was compared on (none under `keep = "last"`).
    pub basis: Option<Basis>,
    /// Scenarios compared on.
    pub episodes: usize,
    /// Rollouts spent scoring the final iterate for the choice.
    pub counts: RolloutCounts,
}

/// `candidate` replaces `best` if it scores higher (a NaN score never does; the earlier
/// iterate wins ties, so a search at rest keeps the point it reached first).
pub(crate) fn keep_better(best: &mut Option<BestIterate>, candidate: BestIterate) {
    let better = match best {
        None => !candidate.objective.is_nan(),
        Some(b) => candidate.objective > b.objective,
    };
    if better {
        *best = Some(candidate);
    }
}

/// Scores `theta` on the selection set of `config`'s run.
pub(crate) fn selection_score(
    eval: &dyn Evaluator,
    objective: &dyn Objective,
    config: &SearchConfig,
    seeds: &SeedStreams,
    theta: &[f64],
) -> Result<(f64, RolloutCounts), EvaluatorError> {
    let set = seeds.selection_seeds(config.selection_episodes());
    let e = eval.evaluate(objective, theta, &set)?;
    Ok((e.mean_return, e.counts))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(iteration: u64, objective: f64) -> BestIterate {
        BestIterate {
            theta: vec![iteration as f64],
            iteration,
            objective,
        }
    }

    #[test]
    fn the_first_of_equals_and_never_nan_is_kept() {
        let mut best = None;
        keep_better(&mut best, at(0, f64::NAN));
        assert_eq!(best, None);
        keep_better(&mut best, at(1, -3.0));
        keep_better(&mut best, at(2, -3.0));
        keep_better(&mut best, at(3, f64::NAN));
        assert_eq!(best.as_ref().map(|b| b.iteration), Some(1));
        keep_better(&mut best, at(4, -2.5));
        assert_eq!(best.map(|b| b.iteration), Some(4));
    }
}
