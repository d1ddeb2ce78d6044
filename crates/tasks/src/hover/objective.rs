//! The hover search objective: the controller of the config's class flying the rapier
//! helicopter.

use kestrel_config::{KeyError, Valid};
use kestrel_optim::{Differentiable, ExploringObjective, Objective, Rollout, RolloutStatus};
use kestrel_policies::{HoverControllerConfig, HoverPolicy};
use kestrel_sim::helicopter::{
    AirborneModel, FlightStatus, HelicopterBody, HoverEnv, HoverEnvConfig, HoverOutcome, Integrator,
};
use kestrel_sim::{EnvPool, Episode, Observer, run_episode};

/// Slots of a hover rollout's [`Rollout::metrics`].
pub mod metric {
    /// Sum over the flown steps of the squared position error, m^2.
    pub const SUM_SQUARED_POSITION_M2: usize = 0;
}

/// The hover objective: parameters and a scenario seed in, the episode return out.
///
/// Its rollouts reuse environments from a pool (one world per concurrent worker, built on
/// first use), which reset restores exactly, so results never depend on which worker or
/// which environment flew them.
pub struct HoverObjective {
    body: HelicopterBody,
    env: Valid<HoverEnvConfig>,
    controller: HoverControllerConfig,
    pool: EnvPool<HoverEnv>,
    /// The same flight over any scalar, for the exact gradient (see hover::gradient).
    pub(crate) airborne: AirborneModel,
}

impl HoverObjective {
    /// `body` flying in `env` with `controller`'s trims and saturations; the error's key is
    /// relative to `[env]`.
    pub fn new(
        body: HelicopterBody,
        env: Valid<HoverEnvConfig>,
        controller: HoverControllerConfig,
    ) -> Result<Self, KeyError> {
        // Building one environment checks what HoverEnv::new checks (the ground against the
        // airframe's reach); it becomes the pool's first.
        let first = HoverEnv::new(&body, env.clone())?;
        let airborne = first.airborne_model();
        let pool = {
            let (body, env) = (body.clone(), env.clone());
            EnvPool::new(move || {
                HoverEnv::new(&body, env.clone()).expect("the same config built an env before")
            })
        };
        pool.put(first);
        Ok(Self {
            body,
            env,
            controller,
            pool,
            airborne,
        })
    }

    /// The airframe.
    pub fn body(&self) -> &HelicopterBody {
        &self.body
    }

    /// The environment's settings.
    pub fn env_config(&self) -> &Valid<HoverEnvConfig> {
        &self.env
    }

    /// The controller of the config's class with parameters `params` (as many as the class
    /// has), its integrators (if any) at rest.
    pub fn controller(&self, params: &[f64]) -> HoverPolicy {
        HoverPolicy::new(params, self.controller.clone(), self.env.control_period_s)
    }

    /// The controller's fixed settings, its class included.
    pub fn controller_config(&self) -> &HoverControllerConfig {
        &self.controller
    }

    /// A fresh environment (the pool's are reused).
    pub fn env(&self) -> HoverEnv {
        HoverEnv::new(&self.body, self.env.clone()).expect("the config built an env before")
    }

    /// Flies one episode of `params` on scenario `seed` on a pooled environment, shown to
    /// `observer`.
    pub fn episode<W: Observer<HoverEnv>>(
        &self,
        params: &[f64],
        seed: u64,
        observer: &mut W,
    ) -> Episode<HoverOutcome> {
        self.pool.with(|env| self.fly(env, params, seed, observer))
    }

    /// [`episode`](Self::episode) on a given environment.
    pub fn fly<W: Observer<HoverEnv>>(
        &self,
        env: &mut HoverEnv,
        params: &[f64],
        seed: u64,
        observer: &mut W,
    ) -> Episode<HoverOutcome> {
        run_episode(env, seed, &mut self.controller(params), observer)
    }

    /// Runs `f` on a pooled environment (which `f` must reset before stepping).
    pub(crate) fn with_env<R>(&self, f: impl FnOnce(&mut HoverEnv) -> R) -> R {
        self.pool.with(f)
    }
}

/// An episode as the search sees it.
pub(crate) fn rollout_of(episode: &Episode<HoverOutcome>) -> Rollout {
    let o = &episode.outcome;
    let status = match o.status {
        FlightStatus::Flying => RolloutStatus::Completed,
        FlightStatus::Crashed => RolloutStatus::Terminated,
        FlightStatus::Diverged => RolloutStatus::Diverged,
    };
    let mut metrics = [0.0; Rollout::METRICS];
    metrics[metric::SUM_SQUARED_POSITION_M2] = o.sum_squared_position_m2;
    Rollout::new(episode.episode_return, status, u64::from(o.flown_steps)).with_metrics(metrics)
}

impl Objective for HoverObjective {
    fn dim(&self) -> usize {
        self.controller.class.dim()
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        rollout_of(&self.episode(params, scenario_seed, &mut ()))
    }

    fn as_exploring(&self) -> Option<&dyn ExploringObjective> {
        Some(self) // lr-action: see hover::explore
    }

    fn as_differentiable(&self) -> Option<&dyn Differentiable> {
        // analytic: see hover::gradient. It differentiates rapier's direct path, which the
        // pipeline integrator does not fly to rounding.
        (self.env.integrator == Integrator::Direct).then_some(self as &dyn Differentiable)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kestrel_config::Validate;
    use kestrel_policies::WEAK_BASELINE;

    #[test]
    fn pooled_episodes_match_fresh_environments_on_any_thread_count() {
        let objective = HoverObjective::new(
            HelicopterBody::bundled(),
            HoverEnvConfig::default().validated().unwrap(),
            HoverControllerConfig::default(),
        )
        .unwrap();
        let seeds: Vec<u64> = (0..8).collect();
        let fresh: Vec<Rollout> = seeds
            .iter()
            .map(|&s| rollout_of(&objective.fly(&mut objective.env(), &WEAK_BASELINE, s, &mut ())))
            .collect();
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let pooled: Vec<Rollout> = pool.install(|| {
                use rayon::prelude::*;
                seeds
                    .par_iter()
                    .map(|&s| objective.rollout(&WEAK_BASELINE, s))
                    .collect()
            });
            assert_eq!(pooled, fresh, "{threads} threads");
        }
    }
}
