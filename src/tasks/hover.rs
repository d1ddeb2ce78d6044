//! The hover task: its config, its objective for the search, its evaluation metrics.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use kestrel_optim::{Objective, Rollout, RolloutStatus, SearchConfig};
use kestrel_policies::{
    HOVER_PARAM_NAMES, HOVER_PARAM_SCALE, HoverController, HoverControllerConfig, Policy,
    WEAK_BASELINE,
};
use kestrel_sim::helicopter::{FlightStatus, HelicopterBody, HoverEnv, HoverEnvConfig};
use kestrel_sim::{Env, EnvPool};
use serde::{Deserialize, Serialize};

use crate::config::{RunConfig, Task, resolve};
use crate::error::InputError;
use crate::tasks::{EvalSection, check_initial};

/// `[robot]`: which airframe.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HoverRobotSection {
    /// The helicopter's URDF; unset means the bundled `assets/helicopter.urdf`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
}

/// A whole `kestrel hover` config (`configs/hover.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoverRunConfig {
    /// Must be `"hover"`.
    pub task: Task,
    /// The airframe.
    #[serde(default)]
    pub robot: HoverRobotSection,
    /// The environment: model constants, gusts, wind, crash rule, episode length.
    #[serde(default)]
    pub env: HoverEnvConfig,
    /// The controller's trims and saturations.
    #[serde(default)]
    pub policy: HoverControllerConfig,
    /// Initial parameters by name; any not given take the published weak baseline's value.
    #[serde(default)]
    pub initial: BTreeMap<String, f64>,
    /// The search.
    #[serde(default)]
    pub search: SearchConfig,
    /// The held-out evaluation.
    #[serde(default)]
    pub eval: EvalSection,
}

impl RunConfig for HoverRunConfig {
    const TASK: Task = Task::Hover;

    fn task(&self) -> Task {
        self.task
    }

    fn resolve_paths(&mut self, base: &Path, is_overridden: &dyn Fn(&str) -> bool) {
        if let Some(urdf) = &mut self.robot.urdf {
            resolve(urdf, "robot.urdf", base, is_overridden);
        }
    }

    fn validate(&self) -> Result<(), (String, String)> {
        self.env
            .validate()
            .map_err(|e| (format!("env.{}", e.key), format!("must be {}", e.expected)))?;
        let p = &self.policy;
        for (key, v) in [
            ("trim_collective", p.trim_collective),
            ("trim_aileron", p.trim_aileron),
            ("trim_elevator", p.trim_elevator),
            ("trim_rudder", p.trim_rudder),
        ] {
            if !(-1.0..=1.0).contains(&v) {
                return Err((
                    format!("policy.{key}"),
                    format!("must be in [-1, 1] (got {v})"),
                ));
            }
        }
        for (key, v) in [
            ("position_limit_m", p.position_limit_m),
            ("velocity_limit_m_s", p.velocity_limit_m_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err((format!("policy.{key}"), format!("must be > 0 (got {v})")));
            }
        }
        check_initial(&self.initial, &HOVER_PARAM_NAMES, "hover")?;
        self.search.validate_for(12).map_err(split_optim_error)?;
        self.eval.validate()
    }
}

/// Splits optim's "search.key must ..." error into (key, expected).
pub(crate) fn split_optim_error(e: kestrel_optim::OptimError) -> (String, String) {
    match e {
        kestrel_optim::OptimError::Invalid { key, expected } => (key, expected),
        other => ("search".into(), other.to_string()),
    }
}

impl HoverRunConfig {
    /// The initial parameter vector: the weak baseline with `[initial]`'s values applied.
    pub fn initial_params(&self) -> Vec<f64> {
        HOVER_PARAM_NAMES
            .iter()
            .zip(WEAK_BASELINE)
            .map(|(name, default)| self.initial.get(*name).copied().unwrap_or(default))
            .collect()
    }

    /// Builds the task this config describes, loading the URDF.
    pub fn task_instance(&self) -> Result<HoverTask, InputError> {
        let body = match &self.robot.urdf {
            Some(path) => HelicopterBody::from_file(path)
                .map_err(|e| InputError::new(format!("{e} (key `robot.urdf`)")))?,
            None => HelicopterBody::bundled(),
        };
        HoverTask::new(body, self.env.clone(), self.policy.clone())
            .map_err(|e| InputError::new(format!("key `env.{}` must be {}", e.key, e.expected)))
    }
}

/// What one hover episode did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HoverEpisode {
    /// Sum of rewards, crash penalty included.
    pub episode_return: f64,
    /// Control steps flown.
    pub steps: u32,
    /// Sum over flown steps of the squared position error, m^2.
    pub sum_squared_position_m2: f64,
    /// The episode ended in a crash or a divergence.
    pub crashed: bool,
    /// The episode ended in a divergence.
    pub diverged: bool,
}

/// One control step of a recorded episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoverTrajectoryRow {
    /// Control step index.
    pub step: u32,
    /// Time, s.
    pub time_s: f64,
    /// Position error north, east, down, m.
    pub x_m: f64,
    /// See `x_m`.
    pub y_m: f64,
    /// See `x_m`.
    pub z_m: f64,
    /// World velocity, m/s.
    pub vn_m_s: f64,
    /// See `vn_m_s`.
    pub ve_m_s: f64,
    /// See `vn_m_s`.
    pub vd_m_s: f64,
    /// Attitude, degrees.
    pub roll_deg: f64,
    /// See `roll_deg`.
    pub pitch_deg: f64,
    /// See `roll_deg`.
    pub yaw_deg: f64,
    /// Body rates, rad/s.
    pub p_rad_s: f64,
    /// See `p_rad_s`.
    pub q_rad_s: f64,
    /// See `p_rad_s`.
    pub r_rad_s: f64,
    /// Controls sent at this step.
    pub aileron: f64,
    /// See `aileron`.
    pub elevator: f64,
    /// See `aileron`.
    pub rudder: f64,
    /// See `aileron`.
    pub collective: f64,
    /// Reward of this step.
    pub reward: f64,
}

/// The hover task: the 12-parameter controller flying the rapier helicopter.
///
/// It is an [`Objective`]: parameters and a scenario seed in, the episode return out.
/// Its rollouts reuse environments from a pool (one world per concurrent worker, built on
/// first use), which reset restores exactly, so results never depend on which worker or
/// which environment flew them.
pub struct HoverTask {
    body: HelicopterBody,
    env: HoverEnvConfig,
    controller: HoverControllerConfig,
    pool: EnvPool<HoverEnv>,
}

impl HoverTask {
    /// A task flying `body` in `env` with `controller`'s trims and saturations.
    pub fn new(
        body: HelicopterBody,
        env: HoverEnvConfig,
        controller: HoverControllerConfig,
    ) -> Result<Self, kestrel_sim::InvalidValue> {
        // Building one environment checks everything HoverEnv::new checks (the ground
        // against the airframe's reach too); it becomes the pool's first.
        let first = HoverEnv::new(&body, env.clone())?;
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
        })
    }

    /// The per-parameter scale searches use.
    pub fn scale() -> Vec<f64> {
        HOVER_PARAM_SCALE.to_vec()
    }

    /// The controller with parameters `params`.
    pub fn controller(&self, params: &[f64]) -> HoverController {
        let mut theta = [0.0; 12];
        theta.copy_from_slice(params);
        HoverController::new(theta, self.controller.clone())
    }

    /// A fresh environment for this task.
    pub fn env(&self) -> HoverEnv {
        HoverEnv::new(&self.body, self.env.clone()).expect("config validated in HoverTask::new")
    }

    /// Runs `f` on one of the task's reusable environments (built on first use, then kept):
    /// the cheap way to fly many episodes. `f` must `reset` it before stepping.
    pub fn with_env<R>(&self, f: impl FnOnce(&mut HoverEnv) -> R) -> R {
        self.pool.with(f)
    }

    /// Flies one episode of `params` on scenario `seed`, optionally recording each step.
    pub fn episode(
        &self,
        params: &[f64],
        seed: u64,
        record: Option<&mut Vec<HoverTrajectoryRow>>,
    ) -> HoverEpisode {
        self.with_env(|env| self.fly(env, params, seed, record))
    }

    /// [`episode`](Self::episode) on a given environment.
    pub fn fly(
        &self,
        env: &mut HoverEnv,
        params: &[f64],
        seed: u64,
        mut record: Option<&mut Vec<HoverTrajectoryRow>>,
    ) -> HoverEpisode {
        let controller = self.controller(params);
        let mut obs = env.reset(seed);
        let mut out = HoverEpisode::default();
        loop {
            let action = controller.act(&obs);
            let step = env.step(&action);
            out.episode_return += step.reward;
            if !step.terminated {
                out.steps += 1;
                out.sum_squared_position_m2 += env.state().position_error.norm_squared();
            }
            if let Some(rows) = record.as_deref_mut() {
                rows.push(trajectory_row(env, &action, step.reward));
            }
            obs = step.observation;
            if step.terminated || step.truncated {
                break;
            }
        }
        out.crashed = env.status() != FlightStatus::Flying;
        out.diverged = env.status() == FlightStatus::Diverged;
        out
    }
}

fn trajectory_row(env: &HoverEnv, action: &[f64; 4], reward: f64) -> HoverTrajectoryRow {
    let s = env.state();
    let (roll, pitch, yaw) = s.attitude.euler_angles();
    HoverTrajectoryRow {
        step: env.steps_done(),
        time_s: env.time_s(),
        x_m: s.position_error.x,
        y_m: s.position_error.y,
        z_m: s.position_error.z,
        vn_m_s: s.velocity.x,
        ve_m_s: s.velocity.y,
        vd_m_s: s.velocity.z,
        roll_deg: roll.to_degrees(),
        pitch_deg: pitch.to_degrees(),
        yaw_deg: yaw.to_degrees(),
        p_rad_s: s.body_rate.x,
        q_rad_s: s.body_rate.y,
        r_rad_s: s.body_rate.z,
        aileron: action[0],
        elevator: action[1],
        rudder: action[2],
        collective: action[3],
        reward,
    }
}

impl Objective for HoverTask {
    fn dim(&self) -> usize {
        12
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        let e = self.episode(params, scenario_seed, None);
        Rollout {
            episode_return: e.episode_return,
            status: match (e.crashed, e.diverged) {
                (_, true) => RolloutStatus::Diverged,
                (true, false) => RolloutStatus::Terminated,
                (false, false) => RolloutStatus::Completed,
            },
            steps: u64::from(e.steps),
        }
    }

    fn as_exploring(&self) -> Option<&dyn kestrel_optim::ExploringObjective> {
        Some(self) // lr-action: see tasks::hover_explore
    }
}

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

/// Scores `params` on `seeds`, in parallel on `pool`, reduced in seed order.
pub fn score(
    task: &HoverTask,
    params: &[f64],
    seeds: &[u64],
    pool: &rayon::ThreadPool,
) -> HoverScore {
    use rayon::prelude::*;
    let episodes: Vec<HoverEpisode> = pool.install(|| {
        seeds
            .par_iter()
            .map(|&s| task.episode(params, s, None))
            .collect()
    });
    let n = episodes.len().max(1) as f64;
    let steps: u32 = episodes.iter().map(|e| e.steps).sum();
    let sq: f64 = episodes.iter().map(|e| e.sum_squared_position_m2).sum();
    HoverScore {
        objective: episodes.iter().map(|e| e.episode_return).sum::<f64>() / n,
        rms_position_m: if steps == 0 {
            0.0
        } else {
            (sq / f64::from(steps)).sqrt()
        },
        crashes: episodes.iter().filter(|e| e.crashed).count() as u32,
    }
}

/// Parameters as a name -> value map, in parameter order.
pub fn named_params(params: &[f64]) -> Vec<(&'static str, f64)> {
    HOVER_PARAM_NAMES
        .iter()
        .copied()
        .zip(params.iter().copied())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooled_episodes_match_fresh_environments_on_any_thread_count() {
        let task = HoverTask::new(
            HelicopterBody::bundled(),
            HoverEnvConfig::default(),
            HoverControllerConfig::default(),
        )
        .unwrap();
        let seeds: Vec<u64> = (0..8).collect();
        let fresh: Vec<HoverEpisode> = seeds
            .iter()
            .map(|&s| task.fly(&mut task.env(), &WEAK_BASELINE, s, None))
            .collect();
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let pooled: Vec<HoverEpisode> = pool.install(|| {
                use rayon::prelude::*;
                seeds
                    .par_iter()
                    .map(|&s| task.episode(&WEAK_BASELINE, s, None))
                    .collect()
            });
            assert_eq!(pooled, fresh, "{threads} threads");
        }
    }
}
