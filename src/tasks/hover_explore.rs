//! The hover task as an [`ExploringObjective`]: Gaussian exploration on the four controls,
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
use kestrel_policies::HOVER_PARAM_CONTROL;
use kestrel_sim::Env;
use kestrel_sim::helicopter::FlightStatus;

use crate::tasks::hover::HoverTask;

impl ExploringObjective for HoverTask {
    fn explore(
        &self,
        params: &[f64],
        scenario_seed: u64,
        exploration_seed: u64,
        sigma: f64,
        out: &mut ExploredRollout,
    ) {
        out.clear(HOVER_PARAM_CONTROL.len());
        let controller = self.controller(params);
        // On a pooled world, like `rollout`: a reset restores everything an episode uses.
        self.with_env(|env| {
            let mut xi_rng = ScenarioRng::new(exploration_seed);
            let mut obs = env.reset(scenario_seed);
            let mut score = [0.0; 12];
            loop {
                let features = controller.features(&obs);
                let mean = controller.unclipped(&obs);
                let xi: [f64; 4] = std::array::from_fn(|_| xi_rng.normal());
                // The pre-clip Gaussian action; the environment clips it (see the module docs).
                let action: [f64; 4] = std::array::from_fn(|c| mean[c] + sigma * xi[c]);
                for (j, s) in score.iter_mut().enumerate() {
                    *s = xi[HOVER_PARAM_CONTROL[j]] / sigma * features[j];
                }
                let step = env.step(&action);
                out.push_step(step.reward, &score);
                obs = step.observation;
                if step.terminated || step.truncated {
                    break;
                }
            }
            out.status = match env.status() {
                FlightStatus::Flying => RolloutStatus::Completed,
                FlightStatus::Diverged => RolloutStatus::Diverged,
                FlightStatus::Crashed => RolloutStatus::Terminated,
            };
        });
    }
}

#[cfg(test)]
mod tests {
    use kestrel_optim::{ExploredRollout, ExploringObjective, Objective};
    use kestrel_policies::WEAK_BASELINE;

    use crate::tasks::hover::HoverRunConfig;

    fn task() -> crate::tasks::hover::HoverTask {
        let config: HoverRunConfig = toml::from_str(
            r#"
            task = "hover"
            [env]
            episode_steps = 50
            "#,
        )
        .unwrap();
        config.task_instance().unwrap()
    }

    #[test]
    fn tiny_exploration_flies_the_deterministic_controller() {
        let task = task();
        assert!(task.as_exploring().is_some());
        let mut out = ExploredRollout::default();
        task.explore(&WEAK_BASELINE, 7, 11, 1e-9, &mut out);
        assert_eq!(out.steps(), 50);
        let deterministic = task.rollout(&WEAK_BASELINE, 7).episode_return;
        assert!((out.episode_return() - deterministic).abs() < 1e-5);
    }

    #[test]
    fn exploration_is_a_pure_function_of_its_seeds() {
        let task = task();
        let (mut a, mut b) = (ExploredRollout::default(), ExploredRollout::default());
        task.explore(&WEAK_BASELINE, 3, 5, 0.1, &mut a);
        task.explore(&WEAK_BASELINE, 3, 5, 0.1, &mut b);
        assert_eq!(a, b);
        task.explore(&WEAK_BASELINE, 3, 6, 0.1, &mut b);
        assert_ne!(a.rewards, b.rewards);
    }
}
