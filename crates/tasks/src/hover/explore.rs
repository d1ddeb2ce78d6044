//! The hover objective as an [`ExploringObjective`]: Gaussian exploration on the four controls,
//! for the action-space likelihood-ratio estimator (`search.method = "lr-action"`).
//!
//! The exploring policy sends `u_t = mu_theta(h_t) + sigma xi_t`, `xi_t ~ N(0, I_4)` drawn
//! from the exploration seed, where `mu_theta` is the controller's *unclipped* output (trims
//! plus `theta_j * features_j`) given the observations so far `h_t`. Both classes are linear
//! in theta given `h_t`: the lecture's features are functions of the current observation,
//! and the `integral15` class's integrals (clamped on their own state, never on theta's
//! contribution) of the observed position errors alone. So
//! `d mu_c / d theta_j = features_j` for the control `c = controls[j]` it drives and zero
//! for the others, and the score is
//! `grad_theta log N(u_t; mu_theta(h_t), sigma^2 I) = (xi_t[c_j] / sigma) features_j`. The
//! observations depend on theta only through the earlier actions, whose density the
//! earlier steps' scores already account for: the likelihood ratio of a trajectory is the
//! product of the policy's per-step densities, the dynamics' cancel.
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
use kestrel_policies::{HoverPolicy, MAX_HOVER_PARAMS};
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
        let controller = self.controller(params);
        out.clear(controller.class().dim());
        // The policy writes each step's score and the observer its reward: one row each per
        // step, as `ExploredRollout::push_step` would.
        let mut policy = Exploring {
            controller,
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
    controller: HoverPolicy,
    sigma: f64,
    xi: ScenarioRng,
    scores: &'a mut Vec<f64>,
}

impl Policy<HoverObservation, HoverAction> for Exploring<'_> {
    fn reset(&mut self) {
        self.controller.reset();
    }

    fn act(&mut self, obs: &HoverObservation) -> HoverAction {
        let mut features = [0.0; MAX_HOVER_PARAMS];
        let mean = self.controller.advance(obs, &mut features);
        let xi: [f64; 4] = std::array::from_fn(|_| self.xi.normal());
        let sigma = self.sigma;
        let controls = self.controller.class().controls();
        self.scores.extend(
            controls
                .iter()
                .zip(features)
                .map(|(&c, feature)| xi[c] / sigma * feature),
        );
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
    use kestrel_config::Validate;
    use kestrel_optim::{ExploredRollout, ExploringObjective, Objective};
    use kestrel_policies::{HoverClass, HoverControllerConfig, INTEGRAL_INITIAL, WEAK_BASELINE};
    use kestrel_sim::helicopter::{HelicopterBody, HoverEnvConfig, WindKind};

    use super::HoverObjective;

    fn objective_of(class: HoverClass) -> HoverObjective {
        let mut env = HoverEnvConfig {
            episode_steps: 50,
            ..HoverEnvConfig::default()
        };
        env.wind.kind = WindKind::Constant;
        let controller = HoverControllerConfig {
            class,
            ..HoverControllerConfig::default()
        };
        HoverObjective::new(
            HelicopterBody::bundled(),
            env.validated().unwrap(),
            controller,
        )
        .unwrap()
    }

    fn objective() -> HoverObjective {
        objective_of(HoverClass::Lecture12)
    }

    #[test]
    fn the_integral_class_explores_with_its_own_exact_score() {
        let objective = objective_of(HoverClass::Integral15);
        assert_eq!(objective.dim(), 15);
        // Tiny exploration flies the deterministic integral controller, episode after
        // episode: the integrators are reset before each.
        let mut out = ExploredRollout::default();
        for _ in 0..2 {
            objective.explore(&INTEGRAL_INITIAL, 7, 11, 1e-9, &mut out);
            let deterministic = objective.rollout(&INTEGRAL_INITIAL, 7).episode_return;
            let gap = (out.episode_return() - deterministic).abs();
            assert!(gap < 1e-6 * deterministic.abs(), "{gap}");
        }
        // A step's score is (xi[c_j] / sigma) features_j. At the first step each integral
        // holds one control period of its position error, and drives the same control (so
        // multiplies the same xi) as that error's proportional gain: its score is dt times
        // the proportional gain's. (From a start off the target, so that there is an error.)
        let mut env = objective.env_config().clone().into_inner();
        env.start_offset_m = [1.0, -0.5, 0.25];
        let controller = objective.controller_config().clone();
        let env = env.validated().unwrap();
        let objective = HoverObjective::new(HelicopterBody::bundled(), env, controller).unwrap();
        objective.explore(&INTEGRAL_INITIAL, 7, 11, 0.1, &mut out);
        assert_eq!(out.dim(), 15);
        assert_eq!(out.scores.len(), 15 * out.steps());
        let first = out.score(0);
        for (integral, proportional) in [(12, 0), (13, 2), (14, 6)] {
            let ratio = first[integral] / first[proportional];
            assert!((ratio - 0.1).abs() < 1e-12, "dt times the error: {ratio}");
        }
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
