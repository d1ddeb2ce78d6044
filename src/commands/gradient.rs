//! `kestrel gradient`: the estimator study on the hover task. At one theta, a reference
//! gradient, then each estimator's RMSE against it as the rollout budget grows; a table on
//! the terminal, `study.svg` and `study.json` in the out directory, and with `--json` the
//! report on stdout.

pub mod compare;
pub mod config;
pub mod report;

use std::path::{Path, PathBuf};
use std::time::Instant;

use kestrel_config::ConfigKind;
use kestrel_config::file::{load, peek_kind};
use kestrel_optim::Evaluator;
use kestrel_optim::study::{StudyReport, StudyRow, run_study_with_progress};
use kestrel_tasks::{HoverTask, NamedParams, Task};
use serde_json::json;

use crate::cli::GradientArgs;
use crate::commands::backend::{Evaluators, LocalEvaluators, workers};
use crate::commands::build_task;
use crate::error::InputError;
use crate::run_dir;
use config::GradientRunConfig;

/// The study's JSON file in the out directory; written last, it marks the study complete.
pub const STUDY_JSON: &str = "study.json";
/// The study's plot in the out directory.
pub const STUDY_SVG: &str = "study.svg";

/// Runs `kestrel gradient`.
pub fn run(args: &GradientArgs) -> anyhow::Result<()> {
    run_with(args, &LocalEvaluators)
}

/// [`run`] with the evaluator `evaluators` makes.
pub fn run_with(args: &GradientArgs, evaluators: &impl Evaluators) -> anyhow::Result<()> {
    let started = Instant::now();
    let kind = peek_kind(&args.config)?;
    if kind != ConfigKind::Gradient {
        return Err(InputError::new(format!(
            "{}: key `task` is \"{}\": kestrel gradient runs configs with task = \"gradient\" \
             (see configs/gradient.toml); run `kestrel {}` with this one",
            args.config.display(),
            kind.name(),
            kind.name()
        ))
        .into());
    }
    let (config, source) = load::<GradientRunConfig>(&args.config, &args.overrides)?;
    // Derived from the config: checked again as what it is, a hover config.
    let hover = config.valid_hover().map_err(|e| source.locate(e))?;
    let task: HoverTask = build_task(hover, &source)?;
    let dir = out_dir(args)?;
    let evaluator = evaluators.for_task(&task, args.threads)?;
    let evaluator = evaluator.as_ref();
    if !args.quiet {
        eprintln!("{}", banner(&config, &task, evaluator, &dir));
    }
    let quiet = args.quiet;
    let report = run_study_with_progress(
        evaluator,
        task.objective(),
        task.space(),
        task.initial(),
        &config.part(),
        |row| {
            if !quiet {
                eprintln!("{}", progress_line(row, started.elapsed().as_secs_f64()));
            }
        },
    )
    .map_err(|e| InputError::new(format!("{}: {e}", args.config.display())))?;
    let seconds = started.elapsed().as_secs_f64();
    write_study(&dir, &config, &task, evaluator, &report, seconds)?;
    if args.json {
        let out = report::json(&report);
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print!("{}", report::table(&report));
    }
    if !args.quiet {
        eprintln!("wrote {} in {seconds:.1} s", dir.display());
    }
    Ok(())
}

/// The out directory, prepared: a completed study is kept unless `--force`.
fn out_dir(args: &GradientArgs) -> anyhow::Result<PathBuf> {
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| run_dir::default_dir("gradient"));
    if dir.join(STUDY_JSON).exists() && !args.force {
        return Err(InputError::new(format!(
            "{}: holds a completed study ({STUDY_JSON} exists); choose another --out or pass \
             --force to overwrite it",
            dir.display()
        ))
        .into());
    }
    run_dir::prepare(&dir, args.force)?;
    Ok(dir)
}

/// The line announcing the study and its size.
fn banner(
    config: &GradientRunConfig,
    task: &HoverTask,
    evaluator: &dyn Evaluator,
    dir: &Path,
) -> String {
    let study = &config.gradient;
    let differentiable = task.objective().as_differentiable().is_some();
    let reference = if differentiable {
        format!("analytic (central, eps {}, beside it)", study.reference_eps)
    } else {
        format!("central, eps {}", study.reference_eps)
    };
    format!(
        "kestrel gradient: {} estimators x {} seedings, N {}..{} in {} budgets, {} \
         repetitions; reference: {reference}, fixed, {} episodes; {} rollouts{} on {} -> {}",
        study.estimators.len(),
        study.seedings.len(),
        study.min_rollouts,
        study.max_rollouts,
        study.budgets,
        study.repetitions,
        study.reference_episodes,
        study.planned_rollouts(task.space().dim(), differentiable),
        if differentiable {
            " and the analytic gradients"
        } else {
            ""
        },
        workers(evaluator),
        dir.display()
    )
}

fn progress_line(row: &StudyRow, seconds: f64) -> String {
    format!(
        "{:<13} {:<11} N {:>6}  eps {:<8.4} rmse {:.4e}  cosine {:.3}  {seconds:.0} s",
        row.estimator.name(),
        row.seeding.name(),
        row.n,
        row.eps,
        row.rmse,
        row.cosine,
    )
}

/// study.svg, config.toml, then study.json: written last, it marks the study complete.
fn write_study(
    dir: &Path,
    config: &GradientRunConfig,
    task: &HoverTask,
    evaluator: &dyn Evaluator,
    report: &StudyReport,
    seconds: f64,
) -> anyhow::Result<()> {
    let write = |name: &str, bytes: &[u8]| {
        run_dir::write_atomic(&dir.join(name), bytes)
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", dir.join(name).display()))
    };
    write(STUDY_SVG, report::svg(report)?.as_bytes())?;
    write("config.toml", toml::to_string(config)?.as_bytes())?;
    let mut file = json!({
        "task": "gradient",
        "theta": NamedParams { names: task.param_names(), values: task.initial() },
        "threads": evaluator.threads(),
        "ranks": evaluator.ranks(),
        "threads_per_rank": evaluator.threads(),
        "planned_rollouts": config
            .gradient
            .planned_rollouts(task.space().dim(), task.objective().as_differentiable().is_some()),
        "wall_seconds": seconds,
        "claims": report::claims(report),
    });
    if let (Some(file), serde_json::Value::Object(body)) =
        (file.as_object_mut(), report::json(report))
    {
        file.extend(body);
    }
    write(
        STUDY_JSON,
        (serde_json::to_string_pretty(&file)? + "\n").as_bytes(),
    )
}
