//! The search's configuration: a plain struct read from the `[search]` table of a task
//! config.

use crate::{AdamParams, EstimatorSettings, Keep, Method, Seeding, StepRule};
use kestrel_config::{KeyError, check};
use serde::{Deserialize, Serialize};

/// Search configuration. Every key has a default; unknown keys are rejected.
///
/// ```
/// use kestrel_optim::{Method, SearchConfig};
/// let config: SearchConfig = toml::from_str(r#"
///     method = "kohl-stone"
///     iterations = 20
/// "#).unwrap();
/// assert_eq!(config.method, Method::KohlStone);
/// assert_eq!(config.step_size(), 2.0); // Kohl & Stone's eta, in units of eps
/// config.validate().unwrap();
///
/// let bad: Result<SearchConfig, _> = toml::from_str("epsilon = 0.1");
/// assert!(bad.is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchConfig {
    /// Gradient estimator. Default `central`.
    pub method: Method,
    /// Scenario seeding. Default `common`.
    pub seeding: Seeding,
    /// Iterations to run. Default 50.
    pub iterations: u64,
    /// Scenarios per evaluated point (lr-action: scenarios, each explored `perturbations`
    /// times). Default 4.
    pub episodes: usize,
    /// Finite-difference and Kohl & Stone perturbation, in scale units. Default 0.05.
    pub eps: f64,
    /// Step rule. Default `normalised`.
    pub step_rule: StepRule,
    /// Step size in scale units; for `kohl-stone` in units of eps (the paper's eta).
    /// Default 0.1, and 2.0 for `kohl-stone`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_size: Option<f64>,
    /// Regression points m (default 2n), Kohl & Stone policies t (default 15), lr-parameter
    /// antithetic pairs (default n), lr-action explorations per scenario (default 4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perturbations: Option<usize>,
    /// Exploration standard deviation: scale units for `lr-parameter`, action units for
    /// `lr-action`. Default 0.1.
    pub sigma: f64,
    /// Master seed of every random stream. Default 0.
    pub seed: u64,
    /// Adam's first-moment decay. Default 0.9.
    pub adam_beta1: f64,
    /// Adam's second-moment decay. Default 0.999.
    pub adam_beta2: f64,
    /// Adam's denominator guard. Default 1e-8.
    pub adam_epsilon: f64,
    /// Which iterate a run ends with: the best it evaluated (default) or the last.
    pub keep: Keep,
    /// Scenarios of the selection set on which `keep = "best"` compares iterates under
    /// `common` and `independent` seeding (under `fixed` the search's own scenarios decide).
    /// Default: `episodes`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub selection_episodes: Option<usize>,
    /// Halvings of a step that made theta's objective worse on the scenarios it was scored
    /// on, before the step is given up; 0 (default) never checks a step.
    pub backtracks: u32,
    /// The first step is shortened, and every later step with it, until the gain the
    /// gradient predicts for it is at most this fraction of |objective|. Unset (default):
    /// steps are as the step rule makes them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_step_gain: Option<f64>,
    /// The step shrinks geometrically over the run, from the step rule's to this fraction
    /// of it at the last iteration: long steps while far from a good policy, short ones to
    /// settle in one at the end. Default 1 (a constant step).
    pub final_step_fraction: f64,
    /// The fraction of the run, in [0, 1), done before the step starts to shrink (with
    /// `final_step_fraction` below 1). Default 0.
    pub step_decay_start: f64,
}

impl Default for SearchConfig {
    fn default() -> Self {
        let adam = AdamParams::default();
        Self {
            method: Method::default(),
            seeding: Seeding::default(),
            iterations: 50,
            episodes: 4,
            eps: 0.05,
            step_rule: StepRule::default(),
            step_size: None,
            perturbations: None,
            sigma: 0.1,
            seed: 0,
            adam_beta1: adam.beta1,
            adam_beta2: adam.beta2,
            adam_epsilon: adam.epsilon,
            keep: Keep::default(),
            selection_episodes: None,
            backtracks: 0,
            first_step_gain: None,
            final_step_fraction: 1.0,
            step_decay_start: 0.0,
        }
    }
}

/// More halvings than this shrink a step below any useful length (2^-30 of it).
const MAX_BACKTRACKS: u32 = 30;

fn unit_interval(key: &str, v: f64) -> Result<(), KeyError> {
    check::require((0.0..1.0).contains(&v), key, || {
        format!("must be in [0, 1) (got {v})")
    })
}

impl SearchConfig {
    /// The step size in effect (see [`SearchConfig::step_size`](field@SearchConfig::step_size)).
    pub fn step_size(&self) -> f64 {
        self.step_size.unwrap_or(match self.method {
            Method::KohlStone => 2.0,
            _ => 0.1,
        })
    }

    /// The step size in scale units: for `kohl-stone`, `step_size * eps`.
    pub fn scaled_step_size(&self) -> f64 {
        match self.method {
            Method::KohlStone => self.step_size() * self.eps,
            _ => self.step_size(),
        }
    }

    /// The perturbation count in effect for `dim` parameters.
    pub fn perturbations(&self, dim: usize) -> usize {
        self.perturbations
            .unwrap_or_else(|| self.method.default_perturbations(dim))
    }

    /// The multiplier on the step rule's step at `iteration` (0-based): 1 until the fraction
    /// `step_decay_start` of the run is done, then `final_step_fraction` raised to the
    /// fraction of the rest done, `final_step_fraction` at the last iteration.
    ///
    /// ```
    /// use kestrel_optim::SearchConfig;
    /// let config = SearchConfig { iterations: 3, final_step_fraction: 0.25, ..SearchConfig::default() };
    /// assert_eq!([0, 1, 2].map(|i| config.step_fraction(i)), [1.0, 0.5, 0.25]);
    /// let later = SearchConfig { iterations: 5, step_decay_start: 0.5, ..config };
    /// assert_eq!([0, 1, 2, 3, 4].map(|i| later.step_fraction(i)), [1.0, 1.0, 1.0, 0.5, 0.25]);
    /// ```
    pub fn step_fraction(&self, iteration: u64) -> f64 {
        let last = self.iterations.saturating_sub(1);
        if last == 0 {
            return 1.0;
        }
        let done = iteration.min(last) as f64 / last as f64;
        let shrinking =
            ((done - self.step_decay_start) / (1.0 - self.step_decay_start)).clamp(0.0, 1.0);
        self.final_step_fraction.powf(shrinking)
    }

    /// Scenarios of the selection set in effect (see
    /// [`SearchConfig::selection_episodes`](field@SearchConfig::selection_episodes)).
    pub fn selection_episodes(&self) -> usize {
        self.selection_episodes.unwrap_or(self.episodes)
    }

    /// Adam's hyper-parameters.
    pub fn adam(&self) -> AdamParams {
        AdamParams {
            beta1: self.adam_beta1,
            beta2: self.adam_beta2,
            epsilon: self.adam_epsilon,
        }
    }

    /// The estimator settings for an objective of `dim` parameters.
    pub fn estimator_settings(&self, dim: usize) -> EstimatorSettings {
        EstimatorSettings {
            method: self.method,
            seeding: self.seeding,
            episodes: self.episodes,
            eps: self.eps,
            perturbations: self.perturbations(dim),
            sigma: self.sigma,
        }
    }

    /// Check every value that does not depend on the task; the error names the key relative
    /// to the section (`eps must be > 0 (got 0)`), which the caller that knows the section's
    /// place prefixes (`within("search")`).
    pub fn validate(&self) -> Result<(), KeyError> {
        if self.iterations == 0 {
            return Err(KeyError::new("iterations", "must be at least 1 (got 0)"));
        }
        if self.episodes == 0 {
            return Err(KeyError::new("episodes", "must be at least 1"));
        }
        check::positive("eps", self.eps)?;
        check::positive("sigma", self.sigma)?;
        check::positive("step_size", self.step_size())?;
        check::positive("adam_epsilon", self.adam_epsilon)?;
        unit_interval("adam_beta1", self.adam_beta1)?;
        unit_interval("adam_beta2", self.adam_beta2)?;
        if self.perturbations == Some(0) {
            return Err(KeyError::new("perturbations", "must be at least 1"));
        }
        if self.selection_episodes == Some(0) {
            return Err(KeyError::new("selection_episodes", "must be at least 1"));
        }
        if self.backtracks > MAX_BACKTRACKS {
            return Err(KeyError::new(
                "backtracks",
                format!(
                    "must be at most {MAX_BACKTRACKS} (got {}): each halves the step",
                    self.backtracks
                ),
            ));
        }
        if let Some(gain) = self.first_step_gain {
            check::positive("first_step_gain", gain)?;
        }
        let fraction = self.final_step_fraction;
        check::require(
            fraction > 0.0 && fraction <= 1.0,
            "final_step_fraction",
            || format!("must be in (0, 1] (got {fraction})"),
        )?;
        let start = self.step_decay_start;
        check::require((0.0..1.0).contains(&start), "step_decay_start", || {
            format!("must be in [0, 1) (got {start})")
        })?;
        Ok(())
    }

    /// [`validate`](Self::validate), plus the checks that need the parameter count
    /// (regression needs `perturbations >= dim`).
    pub fn validate_for(&self, dim: usize) -> Result<(), KeyError> {
        self.validate()?;
        self.estimator_settings(dim).validate(dim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{OptimError, ParamSpace, Search};

    /// A library user's `iterations = 0` is refused by the search itself, at the key the
    /// config file has it, not only by the CLI.
    #[test]
    fn zero_iterations_are_refused_at_search_iterations() {
        let config: SearchConfig = toml::from_str("iterations = 0").unwrap();
        assert_eq!(config.validate().unwrap_err().key, "iterations");
        let err = Search::new(config, ParamSpace::unit(2), vec![0.0; 2]).unwrap_err();
        let OptimError::Invalid(e) = err else {
            panic!("not a key error: {err}");
        };
        assert_eq!(e.key, "search.iterations");
        assert_eq!(e.expected, "must be at least 1 (got 0)");
        let one = SearchConfig {
            iterations: 1,
            ..SearchConfig::default()
        };
        assert!(Search::new(one, ParamSpace::unit(2), vec![0.0; 2]).is_ok());
    }
}
