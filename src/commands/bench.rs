//! `kestrel bench`: simulator and rollout throughput, as medians of interleaved rounds.
//!
//! Each round measures every figure once, one after the other, so that a neighbour's load
//! on a shared machine falls on all figures alike rather than on whichever ran while it
//! lasted; the figures are medians over the rounds, and the parallel efficiency is the
//! median of each round's own ratio (n-thread and 1-thread batches measured back to back).
//! Every batch runs through an [`Evaluator`], as a search's do.

mod cpu;
#[cfg(feature = "mpi")]
mod model;
#[cfg(feature = "mpi")]
mod mpi;
mod mujoco;
pub mod quad;
mod report;

#[cfg(feature = "mpi")]
pub use mpi::serve;

use std::time::Instant;

use kestrel_config::{Valid, Validate};
use kestrel_optim::{Evaluator, LocalEvaluator, Objective};
use kestrel_policies::{HoverController, HoverControllerConfig, WEAK_BASELINE};
use kestrel_sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig, Integrator};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv};
use kestrel_sim::{Env, run_episode};
use kestrel_tasks::gait::{GaitObjective, default_gait};
use kestrel_tasks::hover::HoverObjective;

use crate::cli::BenchArgs;

/// Episodes per round flown on the direct path for `heli_steps_per_s` (600 control steps,
/// 6000 physics steps each).
const DIRECT_EPISODES: u64 = 48;
/// Episodes per round through the full pipeline, about 8 times slower.
const PIPELINE_EPISODES: u64 = 6;
/// Rollouts per batch for the rollout rates: enough per thread that the last rollout to
/// finish costs little idle time.
const BATCH_ROLLOUTS: u64 = 96;
/// Quadruped episodes per round for the step rates (8 s, 1600 physics steps each).
const QUAD_EPISODES: u64 = 1;
/// Gait rollouts per batch: each is 8 s of trotting, a few tenths of a second to simulate.
const GAIT_BATCH_ROLLOUTS: u64 = 8;

/// One round's measurements.
#[derive(Clone, Copy, Debug, Default)]
struct Round {
    heli_direct: f64,
    heli_pipeline: f64,
    rollouts_1t: f64,
    rollouts_nt: f64,
    quad_trot: f64,
    /// MuJoCo's physics steps per second on the same robot and trot, if it is installed.
    mujoco_trot: Option<f64>,
    quad_stand: f64,
    gait_1t: f64,
    gait_nt: f64,
    /// CPU seconds per rollout (all threads of the process), where the system reports it.
    cpu_1t: Option<f64>,
    cpu_nt: Option<f64>,
    gait_cpu_1t: Option<f64>,
    gait_cpu_nt: Option<f64>,
    /// Seconds of search to a 0.43 m/s gait, and the iteration that measured it.
    to_target: Option<(f64, u64)>,
    /// One analytic hover gradient (12 dual lanes) in rollouts of the same scenario, both
    /// on one thread: central differences cost 24.
    analytic_cost: f64,
}

/// What every round measures on: the worlds, objectives and evaluators, built once.
struct Fixtures {
    threads: usize,
    hover_config: Valid<HoverEnvConfig>,
    quad_config: Valid<QuadrupedConfig>,
    hover: HoverObjective,
    direct: HoverEnv,
    pipeline: HoverEnv,
    gait: GaitObjective,
    gait_params: Vec<f64>,
    walker: QuadrupedEnv,
    mujoco: Option<mujoco::MujocoBench>,
    one: LocalEvaluator,
    all: LocalEvaluator,
    seeds: Vec<u64>,
    gait_seeds: Vec<u64>,
}

impl Fixtures {
    fn new(threads: usize) -> anyhow::Result<Self> {
        let body = HelicopterBody::bundled();
        let hover_config = HoverEnvConfig::default().validated()?;
        let pipeline_config = HoverEnvConfig {
            integrator: Integrator::Pipeline,
            ..HoverEnvConfig::clone(&hover_config)
        }
        .validated()?;
        let quad_config = QuadrupedConfig::default().validated()?;
        let gait = quad::aibo_objective(&quad_config)?;
        let gait_params = default_gait(gait.robot());
        let mut walker = gait.env();
        let mujoco = mujoco::MujocoBench::new(&gait, &mut walker, &gait_params);
        Ok(Self {
            threads,
            hover: HoverObjective::new(
                body.clone(),
                hover_config.clone(),
                HoverControllerConfig::default(),
            )?,
            direct: HoverEnv::new(&body, hover_config.clone())?,
            pipeline: HoverEnv::new(&body, pipeline_config)?,
            gait_params,
            walker,
            mujoco,
            gait,
            one: LocalEvaluator::new(1)?,
            all: LocalEvaluator::new(threads)?,
            seeds: (0..BATCH_ROLLOUTS).collect(),
            gait_seeds: (0..GAIT_BATCH_ROLLOUTS).collect(),
            hover_config,
            quad_config,
        })
    }

    /// Warms every evaluator thread's pooled worlds and the caches, and checks that 1 and n
    /// threads give bit-identical batches: a figure of irreproducible rollouts means nothing.
    fn warm_and_check(&mut self) -> anyhow::Result<()> {
        let threads = self.threads;
        for (objective, params, seeds, what) in [
            (
                &self.hover as &dyn Objective,
                &WEAK_BASELINE[..],
                &self.seeds,
                "hover",
            ),
            (&self.gait, &self.gait_params, &self.gait_seeds, "gait"),
        ] {
            let one = self.one.evaluate(objective, params, seeds)?;
            let all = self.all.evaluate(objective, params, seeds)?;
            anyhow::ensure!(
                one.rollouts == all.rollouts,
                "1-thread and {threads}-thread {what} batches disagree: rollouts are not \
                 reproducible"
            );
        }
        fly_episodes(&mut self.direct, 2)?;
        self.walker.reset(0);
        Ok(())
    }

    /// One round: every figure once, interleaved.
    fn round(&mut self) -> anyhow::Result<Round> {
        let mut r = Round {
            heli_direct: fly_episodes(&mut self.direct, DIRECT_EPISODES)?,
            ..Round::default()
        };
        let hover = (
            &self.hover as &dyn Objective,
            &WEAK_BASELINE[..],
            &self.seeds[..],
        );
        (r.rollouts_1t, r.cpu_1t) = batch_rate(&self.one, hover)?;
        r.analytic_cost = gradient_seconds(&self.one, &self.hover, &self.seeds)? * r.rollouts_1t;
        (r.rollouts_nt, r.cpu_nt) = batch_rate(&self.all, hover)?;
        r.heli_pipeline = fly_episodes(&mut self.pipeline, PIPELINE_EPISODES)?;
        let (gait, params) = (&self.gait, &self.gait_params);
        r.quad_trot = quad::steps_per_s(&mut self.walker, QUAD_EPISODES, |env, seed| {
            quad::trot(gait, env, params, seed)
        });
        r.mujoco_trot = self
            .mujoco
            .as_ref()
            .map(mujoco::MujocoBench::steps_per_s)
            .transpose()?;
        let batch = (gait as &dyn Objective, &params[..], &self.gait_seeds[..]);
        (r.gait_1t, r.gait_cpu_1t) = batch_rate(&self.one, batch)?;
        (r.gait_nt, r.gait_cpu_nt) = batch_rate(&self.all, batch)?;
        r.quad_stand = quad::steps_per_s(&mut self.walker, QUAD_EPISODES, |env, seed| {
            quad::stand(gait, env, params, seed)
        });
        r.to_target = quad::seconds_to_target(&self.all)?;
        Ok(r)
    }
}

/// Runs `kestrel bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let (out, threads) = measure(args)?;
    print(args, &out, threads)
}

/// Runs `kestrel bench` on rank 0 of an MPI job: the figures of one process (the other
/// ranks idle), then the `mpi` object.
#[cfg(feature = "mpi")]
pub fn run_mpi(args: &BenchArgs, session: &kestrel_mpi::Session<'_>) -> anyhow::Result<()> {
    let (mut out, threads) = measure(args)?;
    let figures = mpi::measure(args, session)?;
    if let Some(object) = out.as_object_mut() {
        object.insert("mpi".into(), figures);
    }
    print(args, &out, threads)
}

fn print(args: &BenchArgs, out: &serde_json::Value, threads: usize) -> anyhow::Result<()> {
    if args.json {
        println!("{}", serde_json::to_string_pretty(out)?);
    } else {
        report::print_table(out, threads);
        #[cfg(feature = "mpi")]
        if let Some(figures) = out.get("mpi") {
            println!("mpi: {}", serde_json::to_string_pretty(figures)?);
        }
    }
    Ok(())
}

/// Every figure of one process, and the thread count of its all-threads figures.
fn measure(args: &BenchArgs) -> anyhow::Result<(serde_json::Value, usize)> {
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let load_before = report::load_average();
    let mut fixtures = Fixtures::new(threads)?;
    fixtures.warm_and_check()?;
    let mut rounds = Vec::with_capacity(usize::from(args.rounds));
    for _ in 0..args.rounds {
        rounds.push(fixtures.round()?);
    }
    let loads = [load_before, report::load_average()];
    Ok((
        report::json(&rounds, &fixtures, args.rounds, loads)?,
        threads,
    ))
}

/// Flies `episodes` weak-baseline episodes on `env`; physics steps per second. (Never
/// inlined: profiles find it by name.)
#[inline(never)]
fn fly_episodes(env: &mut HoverEnv, episodes: u64) -> anyhow::Result<f64> {
    let mut controller = HoverController::weak_baseline();
    let substeps = u64::from(env.config().substeps);
    let mut steps = 0u64;
    let start = Instant::now();
    for seed in 0..episodes {
        run_episode(env, seed, &mut controller, &mut ());
        steps += u64::from(env.steps_done()) * substeps;
    }
    let seconds = start.elapsed().as_secs_f64();
    anyhow::ensure!(
        env.config().integrator == Integrator::Pipeline || env.pipeline_substeps() == 0,
        "the hovering helicopter left the direct path: the benchmark would mix the two"
    );
    Ok(steps as f64 / seconds)
}

/// Seconds per scenario of the weak baseline's analytic gradient on `evaluator`.
fn gradient_seconds(
    evaluator: &dyn Evaluator,
    hover: &HoverObjective,
    seeds: &[u64],
) -> Result<f64, kestrel_optim::EvaluatorError> {
    let mut gradients = Vec::new();
    let start = Instant::now();
    let rollouts = evaluator.gradients(hover, &WEAK_BASELINE, seeds, &mut gradients)?;
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box((rollouts, gradients));
    Ok(seconds / seeds.len() as f64)
}

/// Rollouts per second of one batch `(objective, params, seeds)` on `evaluator`, and the
/// CPU seconds it took per rollout where the system reports them.
fn batch_rate(
    evaluator: &dyn Evaluator,
    (objective, params, seeds): (&dyn Objective, &[f64], &[u64]),
) -> Result<(f64, Option<f64>), kestrel_optim::EvaluatorError> {
    let cpu_before = cpu::process_cpu_s();
    let start = Instant::now();
    let e = evaluator.evaluate(objective, params, seeds)?;
    let seconds = start.elapsed().as_secs_f64();
    let cpu_after = cpu::process_cpu_s();
    std::hint::black_box(e);
    let n = seeds.len() as f64;
    let cpu = cpu_before.zip(cpu_after).map(|(b, a)| (a - b) / n);
    Ok((n / seconds, cpu))
}
