//! `kestrel bench`: simulator and rollout throughput, as medians of interleaved rounds.
//!
//! Each round measures every figure once, one after the other, so that a neighbour's load
//! on a shared machine falls on all figures alike rather than on whichever ran while it
//! lasted; the figures are medians over the rounds, and the parallel efficiency is the
//! median of each round's own ratio (n-thread and 1-thread batches measured back to back).

mod cpu;
pub mod quad;

use std::time::Instant;

use kestrel_optim::Evaluator;
use kestrel_policies::{HoverController, HoverControllerConfig, Policy, WEAK_BASELINE};
use kestrel_sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig, Integrator};
use kestrel_sim::quadruped::QuadrupedConfig;
use kestrel_sim::{Env, EnvPool};
use serde_json::json;

use crate::cli::BenchArgs;
use crate::tasks::hover::HoverTask;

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
    quad_stand: f64,
    gait_1t: f64,
    gait_nt: f64,
    /// CPU seconds per rollout (all threads of the process), where the system reports it.
    cpu_1t: Option<f64>,
    cpu_nt: Option<f64>,
    gait_cpu_1t: Option<f64>,
    gait_cpu_nt: Option<f64>,
}

/// Runs `kestrel bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let load_before = load_average();
    let body = HelicopterBody::bundled();
    let config = HoverEnvConfig::default();
    let task = HoverTask::new(
        body.clone(),
        config.clone(),
        HoverControllerConfig::default(),
    )?;
    let mut direct = HoverEnv::new(&body, config.clone())?;
    let mut pipeline = HoverEnv::new(
        &body,
        HoverEnvConfig {
            integrator: Integrator::Pipeline,
            ..config.clone()
        },
    )?;
    let one = Evaluator::new(1)?;
    let all = Evaluator::new(threads)?;
    let seeds: Vec<u64> = (0..BATCH_ROLLOUTS).collect();

    let quad_config = QuadrupedConfig::default();
    let mut walker = quad::Walker::new(&quad_config)?;
    let walkers = {
        let config = quad_config.clone();
        EnvPool::new(move || quad::Walker::new(&config).expect("the same config built one"))
    };
    let one_pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let all_pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let gait_seeds: Vec<u64> = (0..GAIT_BATCH_ROLLOUTS).collect();

    // Warm-up: fills every evaluator thread's environment pool and the caches.
    let reference = one.evaluate(&task, &WEAK_BASELINE, &seeds);
    let parallel = all.evaluate(&task, &WEAK_BASELINE, &seeds);
    let identical = reference.returns == parallel.returns;
    anyhow::ensure!(
        identical,
        "1-thread and {threads}-thread batches disagree: rollouts are not reproducible"
    );
    fly_episodes(&mut direct, 2)?;
    quad::warm(&mut walker);
    let (_, gait_reference) = quad::rollouts_per_s(&one_pool, &walkers, &gait_seeds);
    let (_, gait_parallel) = quad::rollouts_per_s(&all_pool, &walkers, &gait_seeds);
    let identical = identical && gait_reference == gait_parallel;
    anyhow::ensure!(
        identical,
        "1-thread and {threads}-thread gait batches disagree: rollouts are not reproducible"
    );

    let mut rounds = Vec::with_capacity(usize::from(args.rounds));
    for _ in 0..args.rounds {
        let mut r = Round {
            heli_direct: fly_episodes(&mut direct, DIRECT_EPISODES)?,
            ..Round::default()
        };
        let n = seeds.len() as f64;
        let c0 = cpu::process_cpu_s();
        r.rollouts_1t = rollouts_per_s(&one, &task, &seeds);
        let c1 = cpu::process_cpu_s();
        r.rollouts_nt = rollouts_per_s(&all, &task, &seeds);
        let c2 = cpu::process_cpu_s();
        r.cpu_1t = per_item(c0, c1, n);
        r.cpu_nt = per_item(c1, c2, n);
        r.heli_pipeline = fly_episodes(&mut pipeline, PIPELINE_EPISODES)?;
        r.quad_trot = quad::steps_per_s(&mut walker, QUAD_EPISODES, quad::Walker::trot);
        let n = gait_seeds.len() as f64;
        let c0 = cpu::process_cpu_s();
        r.gait_1t = quad::rollouts_per_s(&one_pool, &walkers, &gait_seeds).0;
        let c1 = cpu::process_cpu_s();
        r.gait_nt = quad::rollouts_per_s(&all_pool, &walkers, &gait_seeds).0;
        let c2 = cpu::process_cpu_s();
        r.gait_cpu_1t = per_item(c0, c1, n);
        r.gait_cpu_nt = per_item(c1, c2, n);
        r.quad_stand = quad::steps_per_s(&mut walker, QUAD_EPISODES, quad::Walker::stand);
        rounds.push(r);
    }
    let load_after = load_average();

    let pick = |f: fn(&Round) -> f64| -> Vec<f64> { rounds.iter().map(f).collect() };
    let heli = pick(|r| r.heli_direct);
    let heli_pipe = pick(|r| r.heli_pipeline);
    let r1 = pick(|r| r.rollouts_1t);
    let rn = pick(|r| r.rollouts_nt);
    let efficiency: Vec<f64> = rounds
        .iter()
        .map(|r| r.rollouts_nt / (threads as f64 * r.rollouts_1t))
        .collect();
    // CPU time per rollout on 1 thread over that on n threads: 1 when parallelism adds no
    // work (locks, spinning, cache traffic), whatever else runs on the machine.
    let cpu_ratio = |f: fn(&Round) -> (Option<f64>, Option<f64>)| -> Option<Vec<f64>> {
        rounds
            .iter()
            .map(|r| match f(r) {
                (Some(one), Some(all)) => Some(one / all),
                _ => None,
            })
            .collect()
    };
    let cpu_efficiency = cpu_ratio(|r| (r.cpu_1t, r.cpu_nt));
    let gait_cpu_efficiency = cpu_ratio(|r| (r.gait_cpu_1t, r.gait_cpu_nt));
    let quad_trot = pick(|r| r.quad_trot);
    let quad_stand = pick(|r| r.quad_stand);
    let g1 = pick(|r| r.gait_1t);
    let gn = pick(|r| r.gait_nt);
    let gait_efficiency: Vec<f64> = rounds
        .iter()
        .map(|r| r.gait_nt / (threads as f64 * r.gait_1t))
        .collect();
    let probe = HoverEnv::new(&body, config.clone())?;
    let out = json!({
        "heli_steps_per_s": median(&heli),
        "heli_pipeline_steps_per_s": median(&heli_pipe),
        "hover_rollouts_per_s_1t": median(&r1),
        "hover_rollouts_per_s_nt": median(&rn),
        "parallel_efficiency": median(&efficiency),
        "quad_steps_per_s": median(&quad_trot),
        "quad_standing_steps_per_s": median(&quad_stand),
        "gait_rollouts_per_s_1t": median(&g1),
        "gait_rollouts_per_s_nt": median(&gn),
        "gait_parallel_efficiency": median(&gait_efficiency),
        "parallel_cpu_efficiency": cpu_efficiency.as_deref().map(median),
        "gait_parallel_cpu_efficiency": gait_cpu_efficiency.as_deref().map(median),
        "notes": [
            "parallel_cpu_efficiency: CPU seconds per rollout on 1 thread over those on n \
             threads (Linux schedstat); unlike the wall-clock efficiency it does not depend on \
             other jobs taking cores; it is an upper bound on the wall-clock figure of an idle \
             machine (which also pays for idle threads at the end of a batch)",
            "quad_steps_per_s: physics steps per second of the bundled Aibo trotting with the \
             default gait on flat ground, contacts and the servo model on, one thread",
            "gait rollouts: one 8 s trotting episode each, on worlds reused per worker",
            "parallel_efficiency: hover; gait_parallel_efficiency: gait",
            "heli_steps_per_s: physics steps (0.01 s) per second of HoverEnv::step, one thread, \
             flying the weak baseline in the default gusts (hover model forces, crash rule and \
             controller included)",
        ],
        "settings": {
            "threads": threads,
            "rounds": args.rounds,
            "dt_s": config.substep_s(),
            "control_period_s": config.control_period_s,
            "episode_steps": config.episode_steps,
            "solver_iterations": probe.solver_iterations(),
            "heli_path": "direct: rapier's public integration functions while airborne, \
                          the full PhysicsPipeline::step when the ground is within reach",
            "ground_depth_m": config.ground_depth_m,
            "heli_episodes_per_round": DIRECT_EPISODES,
            "pipeline_episodes_per_round": PIPELINE_EPISODES,
            "batch_rollouts": BATCH_ROLLOUTS,
            "policy": "weak baseline",
            "quad_dt_s": round6(quad_config.dt),
            "quad_solver_iterations": quad_config.solver_iterations,
            "quad_control_substeps": quad_config.control_substeps,
            "quad_episode_s": round6(quad_config.episode_s),
            "quad_episodes_per_round": QUAD_EPISODES,
            "gait_batch_rollouts": GAIT_BATCH_ROLLOUTS,
        },
        "results_identical_across_threads": identical,
        "machine": {
            "cpus": std::thread::available_parallelism().map_or(1, |n| n.get()),
            "load_average_before": load_before,
            "load_average_after": load_after,
        },
        "per_round": {
            "heli_steps_per_s": heli,
            "heli_pipeline_steps_per_s": heli_pipe,
            "hover_rollouts_per_s_1t": r1,
            "hover_rollouts_per_s_nt": rn,
            "parallel_efficiency": efficiency,
            "quad_steps_per_s": quad_trot,
            "quad_standing_steps_per_s": quad_stand,
            "gait_rollouts_per_s_1t": g1,
            "gait_rollouts_per_s_nt": gn,
            "gait_parallel_efficiency": gait_efficiency,
            "parallel_cpu_efficiency": cpu_efficiency,
            "gait_parallel_cpu_efficiency": gait_cpu_efficiency,
        },
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print_table(&out, threads);
    }
    Ok(())
}

/// Flies `episodes` weak-baseline episodes on `env`; physics steps per second. (Never
/// inlined: profiles find it by name.)
#[inline(never)]
fn fly_episodes(env: &mut HoverEnv, episodes: u64) -> anyhow::Result<f64> {
    let controller = HoverController::weak_baseline();
    let substeps = u64::from(env.config().substeps);
    let mut steps = 0u64;
    let start = Instant::now();
    for seed in 0..episodes {
        let mut obs = env.reset(seed);
        loop {
            let step = env.step(&controller.act(&obs));
            obs = step.observation;
            if step.terminated || step.truncated {
                break;
            }
        }
        steps += u64::from(env.steps_done()) * substeps;
    }
    let seconds = start.elapsed().as_secs_f64();
    anyhow::ensure!(
        env.config().integrator == Integrator::Pipeline || env.pipeline_substeps() == 0,
        "the hovering helicopter left the direct path: the benchmark would mix the two"
    );
    Ok(steps as f64 / seconds)
}

/// Rollouts per second of one batch on `evaluator`.
fn rollouts_per_s(evaluator: &Evaluator, task: &HoverTask, seeds: &[u64]) -> f64 {
    let start = Instant::now();
    let e = evaluator.evaluate(task, &WEAK_BASELINE, seeds);
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(e);
    seeds.len() as f64 / seconds
}

/// `(after - before) / n`, when both readings exist.
fn per_item(before: Option<f64>, after: Option<f64>, n: f64) -> Option<f64> {
    Some((after? - before?) / n)
}

/// An f32 setting as the decimal it was written as (0.005, not 0.004999999888241291).
fn round6(x: f32) -> f64 {
    (f64::from(x) * 1e6).round() / 1e6
}

/// The median of `values` (the mean of the middle two for an even count).
fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// The 1-minute load average, where the system reports one (Linux), to show how busy a
/// shared machine was.
fn load_average() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn print_table(out: &serde_json::Value, threads: usize) {
    let f = |key: &str| out[key].as_f64().unwrap_or(f64::NAN);
    let s = &out["settings"];
    println!(
        "kestrel bench: medians of {} interleaved rounds, {threads} threads for _nt",
        s["rounds"]
    );
    println!(
        "  helicopter, direct path    {:>12.0} steps/s   (dt {} s)",
        f("heli_steps_per_s"),
        s["dt_s"]
    );
    println!(
        "  helicopter, full pipeline  {:>12.0} steps/s   ({} solver iterations)",
        f("heli_pipeline_steps_per_s"),
        s["solver_iterations"]
    );
    println!(
        "  hover rollouts, 1 thread   {:>12.1} /s        ({} steps each)",
        f("hover_rollouts_per_s_1t"),
        s["episode_steps"]
    );
    println!(
        "  hover rollouts, {threads} threads  {:>12.1} /s        (parallel efficiency {:.3})",
        f("hover_rollouts_per_s_nt"),
        f("parallel_efficiency")
    );
    println!(
        "  quadruped, trotting        {:>12.0} steps/s   (dt {} s, {} solver iterations)",
        f("quad_steps_per_s"),
        s["quad_dt_s"],
        s["quad_solver_iterations"]
    );
    println!(
        "  quadruped, standing        {:>12.0} steps/s",
        f("quad_standing_steps_per_s")
    );
    println!(
        "  gait rollouts, 1 thread    {:>12.2} /s        ({} s each)",
        f("gait_rollouts_per_s_1t"),
        s["quad_episode_s"]
    );
    println!(
        "  gait rollouts, {threads} threads   {:>12.2} /s        (parallel efficiency {:.3})",
        f("gait_rollouts_per_s_nt"),
        f("gait_parallel_efficiency")
    );
    println!(
        "  CPU time per rollout, 1 thread over {threads} threads: hover {:.3}, gait {:.3}",
        f("parallel_cpu_efficiency"),
        f("gait_parallel_cpu_efficiency")
    );
    let m = &out["machine"];
    println!(
        "  load average before/after: {} / {} on {} cpus",
        m["load_average_before"], m["load_average_after"], m["cpus"]
    );
}
