//! `kestrel hover`: tune the hover controller and write the run directory.

use std::time::Instant;

use kestrel_optim::{Evaluator, ParamSpace};
use serde::Serialize;
use serde_json::json;

use crate::cli::SearchArgs;
use crate::commands::search::run_search;
use crate::commands::thread_pool;
use crate::config;
use crate::run_dir;
use crate::tasks::hover::{HoverRunConfig, HoverTask, named_params, score};

/// The `eval` block of a hover summary.
#[derive(Debug, Serialize)]
pub struct HoverEvalBlock {
    /// Mean held-out return of the final parameters.
    pub objective: f64,
    /// Mean held-out return of the initial parameters, same seeds.
    pub initial_objective: f64,
    /// Held-out episodes.
    pub episodes: usize,
    /// Control steps per episode.
    pub episode_steps: u32,
    /// RMS position error of the final parameters, m.
    pub rms_position_m: f64,
    /// RMS position error of the initial parameters, m.
    pub initial_rms_position_m: f64,
    /// Episodes of the final parameters that crashed.
    pub crashes: u32,
    /// Episodes of the initial parameters that crashed.
    pub initial_crashes: u32,
}

/// Runs `kestrel hover`.
pub fn run(args: &SearchArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let config: HoverRunConfig = config::load(&args.config, &args.overrides)?;
    let task = config.task_instance()?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| run_dir::default_dir("hover"));
    run_dir::prepare(&dir, args.force)?;
    let pool = thread_pool(args.threads)?;
    let evaluator = Evaluator::from_pool(pool.clone());
    let initial = config.initial_params();
    let space = ParamSpace::new(HoverTask::scale())?;
    if !args.quiet {
        eprintln!(
            "kestrel hover: {} search, {} seeding, {} iterations, {} threads -> {}",
            config.search.method.name(),
            config.search.seeding.name(),
            config.search.iterations,
            evaluator.threads(),
            dir.display()
        );
    }
    let outcome = run_search(
        &task,
        &config.search,
        space,
        initial.clone(),
        &evaluator,
        &dir,
        args.quiet,
    )?;

    // Held-out evaluation: the same unseen scenarios for the initial and final parameters.
    let seeds = outcome.search.seeds().held_out_seeds(config.eval.episodes);
    let before = score(&task, &initial, &seeds, &pool);
    let after = score(&task, &outcome.theta, &seeds, &pool);
    let next = outcome.search.seeds().scenario_plan(
        config.search.seeding,
        config.search.iterations,
        1,
        config.search.episodes,
    );
    let final_objective = evaluator
        .evaluate(&task, &outcome.theta, next.seeds_for(0))
        .mean_return;
    let initial_objective = outcome.history.first().map_or(f64::NAN, |r| r.objective);

    let mut trajectory = Vec::new();
    task.episode(&outcome.theta, seeds[0], Some(&mut trajectory));

    let counts = outcome.search.state().counts;
    let eval = HoverEvalBlock {
        objective: after.objective,
        initial_objective: before.objective,
        episodes: seeds.len(),
        episode_steps: config.env.episode_steps,
        rms_position_m: after.rms_position_m,
        initial_rms_position_m: before.rms_position_m,
        crashes: after.crashes,
        initial_crashes: before.crashes,
    };
    let params_map = |p: &[f64]| {
        named_params(p)
            .into_iter()
            .map(|(k, v)| (k.to_owned(), json!(v)))
            .collect::<serde_json::Map<_, _>>()
    };
    let summary = json!({
        "task": "hover",
        "method": config.search.method.name(),
        "seeding": config.search.seeding.name(),
        "seed": config.search.seed,
        "threads": evaluator.threads(),
        "iterations": outcome.history.len(),
        "rollouts": counts.rollouts,
        "failed_rollouts": counts.diverged,
        "terminated_rollouts": counts.terminated,
        "search_seconds": outcome.seconds,
        "wall_seconds": started.elapsed().as_secs_f64(),
        "initial": { "objective": initial_objective, "params": params_map(&initial) },
        "final": { "objective": final_objective, "params": params_map(&outcome.theta) },
        "eval": eval,
    });

    let write = |name: &str, bytes: &[u8]| {
        run_dir::write_atomic(&dir.join(name), bytes)
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", dir.join(name).display()))
    };
    write(
        run_dir::PARAMS,
        run_dir::params_toml("hover", &named_params(&outcome.theta)).as_bytes(),
    )?;
    write(run_dir::TRAJECTORY, &run_dir::rows_csv(&trajectory)?)?;
    let last_rollouts = outcome.history.last().map_or(0, |r| r.rollouts);
    let svg = run_dir::curve_svg(
        "kestrel hover: learning curve",
        &outcome.history,
        [(0, before.objective), (last_rollouts, after.objective)],
    )
    .map_err(|e| anyhow::anyhow!("cannot draw the learning curve: {e}"))?;
    write(run_dir::CURVE, svg.as_bytes())?;
    write("config.toml", toml::to_string(&config)?.as_bytes())?;
    // Last: summary.json marks the run complete.
    write(
        run_dir::SUMMARY,
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;

    if !args.quiet {
        eprintln!(
            "held-out ({} episodes of {} steps): objective {:.3} (initial {:.3}, ratio of costs \
             {:.3}), rms position {:.3} m (initial {:.3} m), crashes {} (initial {})",
            eval.episodes,
            eval.episode_steps,
            eval.objective,
            eval.initial_objective,
            eval.objective / eval.initial_objective,
            eval.rms_position_m,
            eval.initial_rms_position_m,
            eval.crashes,
            eval.initial_crashes
        );
        eprintln!(
            "wrote {} in {:.1} s",
            dir.display(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
