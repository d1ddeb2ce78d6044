//! `kestrel gait`: tune the trot's 12 parameters and write the run directory.

use std::time::Instant;

use kestrel_optim::{Evaluator, ParamSpace};
use serde::Serialize;
use serde_json::json;

use crate::cli::SearchArgs;
use crate::commands::search::run_search;
use crate::commands::thread_pool;
use crate::config;
use crate::run_dir;
use crate::tasks::gait::{
    GaitRunConfig, GaitTrajectoryRow, RobustnessRow, gait_scale, named_params, robustness, score,
};

/// The `eval` block of a gait summary.
#[derive(Debug, Serialize)]
pub struct GaitEvalBlock {
    /// Mean held-out score of the final gait (speed minus fall penalties), m/s.
    pub objective: f64,
    /// The same for the initial gait, same seeds.
    pub initial_objective: f64,
    /// Held-out episodes.
    pub episodes: usize,
    /// Episode length, s.
    pub episode_s: f32,
    /// Mean forward speed of the final gait, m/s.
    pub speed_m_s: f64,
    /// Mean forward speed of the initial gait, m/s.
    pub initial_speed_m_s: f64,
    /// Episodes of the final gait that fell.
    pub falls: u32,
    /// Episodes of the initial gait that fell.
    pub initial_falls: u32,
    /// Mean foot slip of the final gait while in contact, m/s.
    pub foot_slip_m_s: f64,
    /// Largest torso tilt of the final gait, degrees.
    pub max_tilt_deg: f64,
    /// Mean fraction of joint-substeps the final gait's servos were saturated.
    pub saturation: f64,
    /// Slowest mean speed of the final gait over the robustness sweep, m/s.
    pub robust_min_speed_m_s: Option<f64>,
    /// Falls of the final gait over the whole robustness sweep.
    pub robust_falls: Option<u32>,
    /// Each setting of the sweep.
    pub robustness: Vec<RobustnessRow>,
}

/// Runs `kestrel gait`.
pub fn run(args: &SearchArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let config: GaitRunConfig = config::load(&args.config, &args.overrides)?;
    let task = config.task_instance()?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| run_dir::default_dir("gait"));
    run_dir::prepare(&dir, args.force)?;
    let pool = thread_pool(args.threads)?;
    let evaluator = Evaluator::from_pool(pool.clone());
    let initial = task.initial_params(&config.initial);
    let (lower, upper) = task.bounds();
    let initial: Vec<f64> = initial
        .iter()
        .zip(lower.iter().zip(&upper))
        .map(|(v, (lo, hi))| v.clamp(*lo, *hi))
        .collect();
    let space = ParamSpace::new(gait_scale(task.leg_length_m()))?.with_bounds(lower, upper)?;
    if !args.quiet {
        for w in &task.robot().warnings {
            eprintln!("warning: {w}");
        }
        eprintln!(
            "kestrel gait: {} ({} legs found), {} search, {} seeding, {} iterations, {} threads \
             -> {}",
            task.robot().model.name,
            task.robot().legs.legs.len(),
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

    let seeds = outcome.search.seeds().held_out_seeds(config.eval.episodes);
    let before = score(&task, &initial, &seeds, &pool);
    let after = score(&task, &outcome.theta, &seeds, &pool);
    let sweep_seeds = &seeds[..config.eval.robustness_episodes.min(seeds.len())];
    let sweep = if sweep_seeds.is_empty() {
        Vec::new()
    } else {
        robustness(&task, &outcome.theta, sweep_seeds, &pool)
    };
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
    task.episode(&outcome.theta, seeds[0], |obs, _| {
        trajectory.push(GaitTrajectoryRow::from_observation(obs));
    });

    let counts = outcome.search.state().counts;
    let eval = GaitEvalBlock {
        objective: after.objective,
        initial_objective: before.objective,
        episodes: seeds.len(),
        episode_s: config.env.episode_s,
        speed_m_s: after.speed_m_s,
        initial_speed_m_s: before.speed_m_s,
        falls: after.falls,
        initial_falls: before.falls,
        foot_slip_m_s: after.foot_slip_m_s,
        max_tilt_deg: after.max_tilt_deg,
        saturation: after.saturation,
        robust_min_speed_m_s: sweep.iter().map(|r| r.speed_m_s).reduce(f64::min),
        robust_falls: (!sweep.is_empty()).then(|| sweep.iter().map(|r| r.falls).sum()),
        robustness: sweep,
    };
    let params_map = |p: &[f64]| {
        named_params(p)
            .into_iter()
            .map(|(k, v)| (k.to_owned(), json!(v)))
            .collect::<serde_json::Map<_, _>>()
    };
    let summary = json!({
        "task": "gait",
        "robot": task.robot().model.name,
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
        run_dir::params_toml("gait", &named_params(&outcome.theta)).as_bytes(),
    )?;
    write(run_dir::TRAJECTORY, &run_dir::rows_csv(&trajectory)?)?;
    let last_rollouts = outcome.history.last().map_or(0, |r| r.rollouts);
    let svg = run_dir::curve_svg(
        "kestrel gait: learning curve",
        &outcome.history,
        [(0, before.objective), (last_rollouts, after.objective)],
    )
    .map_err(|e| anyhow::anyhow!("cannot draw the learning curve: {e}"))?;
    write(run_dir::CURVE, svg.as_bytes())?;
    write("config.toml", toml::to_string(&config)?.as_bytes())?;
    write(
        run_dir::SUMMARY,
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;

    if !args.quiet {
        eprintln!(
            "held-out ({} episodes of {} s): speed {:.3} m/s (initial {:.3}), falls {} \
             (initial {}), foot slip {:.3} m/s, max tilt {:.1} deg, saturation {:.1}%",
            eval.episodes,
            eval.episode_s,
            eval.speed_m_s,
            eval.initial_speed_m_s,
            eval.falls,
            eval.initial_falls,
            eval.foot_slip_m_s,
            eval.max_tilt_deg,
            100.0 * eval.saturation
        );
        for r in &eval.robustness {
            eprintln!(
                "  robustness {:<22} speed {:.3} m/s, falls {}",
                r.setting, r.speed_m_s, r.falls
            );
        }
        eprintln!(
            "wrote {} in {:.1} s",
            dir.display(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
