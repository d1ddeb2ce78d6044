//! The hover objective as an [`ExploringObjective`]: Gaussian exploration on the four controls,
//! for the action-space likelihood-ratio estimator (`search.method = "lr-action"`).
//!
//! The exploring policy sends `u_t = mu_theta(s_t) + sigma xi_t`, `xi_t ~ N(0, I_4)` drawn
//! from the exploration seed, where `mu_theta` is the controller's *unclipped* output (trims
//! plus `theta_j * features_j`). The controller is linear in theta, so
//! `d mu_c / d theta_j = features_j` for the control `c = HOVER_PARAM_CONTROL[j]` it drives
//! and zero for the others, and the score is
//! `grad_theta log N(u_t; mu_theta(s_t), sigma^2 I) = (xi_t[c_j] / sigma) features_j`.
//!
//! # The clip
//! The helicopter clips every control to [-1, 1] (the environment's `step` does it). The
//! likelihood used here is that of the *pre-clip* Gaussian action: the clip is treated as
//! part of the environment, a fixed function of the action the policy drew. This keeps the
//! score exact and the estimator unbiased for the exploring policy's expected return, at the
//! price that a control pinned at its limit still contributes score noise without changing
//! the flight. The alternative (the likelihood of the clipped action, with point masses at
//! +-1) would need the Gaussian tail probabilities and gains nothing near hover, where the
//! weak baseline's controls are far from their limits. With `sigma -> 0` the exploring
//! policy becomes exactly the deterministic controller `clip(mu_theta(s))` that `rollout`
//! flies.

use kestrel_optim::{ExploredRollout, ExploringObjective, RolloutStatus, ScenarioRng};
use kestrel_policies::{HOVER_PARAM_CONTROL, HoverController};
use kestrel_sim::helicopter::{FlightStatus, HoverAction, HoverEnv, HoverObservation};
use kestrel_sim::{Observer, Policy, Step, run_episode};

use super::objective::HoverObjective;

impl ExploringObjective for HoverObjective {
    fn explore(
        &self,
        params: &[f64],
        scenario_seed: u64,
        exploration_seed: u64,
        sigma: f64,
        out: &mut ExploredRollout,
    ) {
        out.clear(HOVER_PARAM_CONTROL.len());
        // The policy writes each step's score and the observer its reward: one row each per
        // step, as `ExploredRollout::push_step` would.
        let mut policy = Exploring {
            controller: self.controller(params),
            sigma,
            xi: ScenarioRng::new(exploration_seed),
            scores: &mut out.scores,
        };
        let mut rewards = Rewards(&mut out.rewards);
        // On a pooled world, like `rollout`: a reset restores everything an episode uses.
        let episode =
            self.with_env(|env| run_episode(env, scenario_seed, &mut policy, &mut rewards));
        out.status = match episode.outcome.status {
            FlightStatus::Flying => RolloutStatus::Completed,
            FlightStatus::Diverged => RolloutStatus::Diverged,
            FlightStatus::Crashed => RolloutStatus::Terminated,
        };
    }
}

/// The controller with Gaussian noise on its pre-clip controls, recording each step's score.
struct Exploring<'a> {
    controller: HoverController,
    sigma: f64,
    xi: ScenarioRng,
    scores: &'a mut Vec<f64>,
}

impl Policy<HoverObservation, HoverAction> for Exploring<'_> {
    fn act(&mut self, obs: &HoverObservation) -> HoverAction {
        let features = self.controller.features(obs);
        let mean = self.controller.unclipped(obs);
        let xi: [f64; 4] = std::array::from_fn(|_| self.xi.normal());
        let sigma = self.sigma;
        self.scores
            .extend((0..12).map(|j| xi[HOVER_PARAM_CONTROL[j]] / sigma * features[j]));
        // The pre-clip Gaussian action; the environment clips it (see the module docs).
        std::array::from_fn(|c| mean[c] + sigma * xi[c])
    }
}

/// Records each step's reward.
struct Rewards<'a>(&'a mut Vec<f64>);

impl Observer<HoverEnv> for Rewards<'_> {
    fn on_step(&mut self, _env: &HoverEnv, _action: &HoverAction, step: &Step<HoverObservation>) {
        self.0.push(step.reward);
    }
}

#[cfg(test)]
mod tests {
    use kestrel_optim::{ExploredRollout, ExploringObjective, Objective};
    use kestrel_policies::{HoverControllerConfig, WEAK_BASELINE};
    use kestrel_sim::helicopter::{HelicopterBody, HoverEnvConfig};

    use super::HoverObjective;

    fn objective() -> HoverObjective {
        let env = HoverEnvConfig {
            episode_steps: 50,
            ..HoverEnvConfig::default()
        };
        HoverObjective::new(
            HelicopterBody::bundled(),
            env,
            HoverControllerConfig::default(),
        )
        .unwrap()
    }

    #[test]
    fn tiny_exploration_flies_the_deterministic_controller() {
        let objective = objective();
        assert!(objective.as_exploring().is_some());
        let mut out = ExploredRollout::default();
        objective.explore(&WEAK_BASELINE, 7, 11, 1e-9, &mut out);
        assert_eq!(out.steps(), 50);
        let deterministic = objective.rollout(&WEAK_BASELINE, 7).episode_return;
        assert!((out.episode_return() - deterministic).abs() < 1e-5);
    }

    #[test]
    fn exploration_is_a_pure_function_of_its_seeds() {
        let objective = objective();
        let (mut a, mut b) = (ExploredRollout::default(), ExploredRollout::default());
        objective.explore(&WEAK_BASELINE, 3, 5, 0.1, &mut a);
        objective.explore(&WEAK_BASELINE, 3, 5, 0.1, &mut b);
        assert_eq!(a, b);
        objective.explore(&WEAK_BASELINE, 3, 6, 0.1, &mut b);
        assert_ne!(a.rewards, b.rewards);
    }
}
