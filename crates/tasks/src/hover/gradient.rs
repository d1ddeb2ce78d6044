//! The hover objective as a [`Differentiable`] one: the exact gradient of a scenario's
//! return, by forward-mode dual numbers (one lane per parameter) through the controller, the
//! model's forces and moments, the scenario's gusts and wind and the body's integration
//! (kestrel_sim's generic airborne model), step by step from time 0: the lecture's RTRL.
//!
//! What it does where the return is not differentiable:
//! - a crash: the rollout is a failed one (`Terminated`, the published penalty per remaining
//!   step, a constant), and the gradient is that of the rewards flown before it;
//! - the ground (only reachable with `env.crash.check_altitude = false`): rapier's contacts
//!   take over there, so the return and status are the rapier episode's and the gradient is
//!   that of the rewards flown before the ground came within reach.

use kestrel_optim::{Differentiable, Objective, Rollout, RolloutStatus};
use kestrel_policies::{GenericHoverPolicy, HoverClass};
use kestrel_sim::autodiff::Dual;
use kestrel_sim::helicopter::FlightStatus;

use super::objective::{HoverObjective, metric};

impl HoverObjective {
    /// The exact gradient with `N` dual lanes (`N` = the class's parameter count).
    fn gradient_in<const N: usize>(&self, params: &[f64], seed: u64, out: &mut [f64]) -> Rollout {
        let theta = (0..N).map(|j| Dual::<N>::variable(params[j], j)).collect();
        let period = self.env_config().control_period_s;
        let mut policy = GenericHoverPolicy::new(theta, self.controller_config(), period);
        let episode = self.airborne.fly(seed, |o| policy.unclipped(o));
        out.copy_from_slice(&episode.episode_return.eps);
        if episode.reached_ground {
            return self.rollout(params, seed);
        }
        let status = match episode.status {
            FlightStatus::Flying => RolloutStatus::Completed,
            FlightStatus::Crashed => RolloutStatus::Terminated,
            FlightStatus::Diverged => RolloutStatus::Diverged,
        };
        let mut metrics = [0.0; Rollout::METRICS];
        metrics[metric::SUM_SQUARED_POSITION_M2] = episode.sum_squared_position_m2;
        let steps = u64::from(episode.flown_steps);
        Rollout::new(episode.episode_return.re, status, steps).with_metrics(metrics)
    }
}

impl Differentiable for HoverObjective {
    fn gradient(&self, params: &[f64], scenario_seed: u64, out: &mut [f64]) -> Rollout {
        assert_eq!(params.len(), self.dim(), "parameter count");
        match self.controller_config().class {
            HoverClass::Lecture12 => self.gradient_in::<12>(params, scenario_seed, out),
            HoverClass::Integral15 => self.gradient_in::<15>(params, scenario_seed, out),
        }
    }
}

#[cfg(test)]
mod tests;
