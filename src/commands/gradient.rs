//! `kestrel gradient`: the estimator study on the hover task. At one theta, a reference
//! gradient, then each estimator's RMSE against it as the rollout budget grows; a table on
//! the terminal, `study.svg` and `study.json` in the out directory, and with `--json` the
//! report on stdout.

pub mod config;
pub mod report;

use std::time::Instant;

use kestrel_optim::study::{StudyReport, run_study_with_progress};
use kestrel_optim::{Evaluator, ParamSpace};
use serde_json::json;

use crate::cli::GradientArgs;
use crate::commands::thread_pool;
use crate::config::Task;
use crate::error::InputError;
use crate::run_dir;
use crate::tasks::hover::{HoverTask, named_params};
use config::GradientRunConfig;

/// The study's JSON file in the out directory; written last, it marks the study complete.
pub const STUDY_JSON: &str = "study.json";
/// The study's plot in the out directory.
pub const STUDY_SVG: &str = "study.svg";

/// Runs `kestrel gradient`.
pub fn run(args: &GradientArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let kind = crate::config::peek_task(&args.config)?;
    if kind != Task::Gradient {
        return Err(InputError::new(format!(
            "{}: key `task` is \"{}\": kestrel gradient runs configs with task = \"gradient\" \
             (see configs/gradient.toml); run `kestrel {}` with this one",
            args.config.display(),
            kind.name(),
            kind.name()
        ))
        .into());
    }
    let config: GradientRunConfig = crate::config::load(&args.config, &args.overrides)?;
    let task = config.task_instance()?;
    let theta = config.theta();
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
    let pool = thread_pool(args.threads)?;
    let evaluator = Evaluator::from_pool(pool);
    let space = ParamSpace::new(HoverTask::scale())?;
    let study = &config.gradient;
    let planned = study.planned_rollouts(space.dim());
    if !args.quiet {
        eprintln!(
            "kestrel gradient: {} estimators x {} seedings, N {}..{} in {} budgets, {} \
             repetitions; reference: central, fixed, {} episodes, eps {}; {planned} rollouts \
             on {} threads -> {}",
            study.estimators.len(),
            study.seedings.len(),
            study.min_rollouts,
            study.max_rollouts,
            study.budgets,
            study.repetitions,
            study.reference_episodes,
            study.reference_eps,
            evaluator.threads(),
            dir.display()
        );
    }
    let quiet = args.quiet;
    let report = run_study_with_progress(&evaluator, &task, &space, &theta, study, |row| {
        if !quiet {
            eprintln!(
                "{:<13} {:<11} N {:>6}  eps {:<8.4} rmse {:.4e}  cosine {:.3}  {:.0} s",
                row.estimator.name(),
                row.seeding.name(),
                row.n,
                row.eps,
                row.rmse,
                row.cosine,
                started.elapsed().as_secs_f64()
            );
        }
    })
    .map_err(|e| InputError::new(format!("{}: {e}", args.config.display())))?;
    let seconds = started.elapsed().as_secs_f64();

    let write = |name: &str, bytes: &[u8]| {
        run_dir::write_atomic(&dir.join(name), bytes)
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", dir.join(name).display()))
    };
    let svg = report::svg(&report).map_err(|e| anyhow::anyhow!("cannot draw the plot: {e}"))?;
    write(STUDY_SVG, svg.as_bytes())?;
    write("config.toml", toml::to_string(&config)?.as_bytes())?;
    let file = json!({
        "task": "gradient",
        "theta": named_params(&theta)
            .into_iter()
            .map(|(k, v)| (k.to_owned(), json!(v)))
            .collect::<serde_json::Map<_, _>>(),
        "threads": evaluator.threads(),
        "planned_rollouts": planned,
        "wall_seconds": seconds,
        "claims": report::claims(&report),
        "reference": report.reference,
        "rows": report.rows,
        "fits": report.fits,
    });
    // Last: study.json marks the study complete.
    write(
        STUDY_JSON,
        (serde_json::to_string_pretty(&file)? + "\n").as_bytes(),
    )?;

    if args.json {
        println!("{}", serde_json::to_string_pretty(&stdout_json(&report))?);
    } else {
        print!("{}", report::table(&report));
    }
    if !args.quiet {
        eprintln!("wrote {} in {seconds:.1} s", dir.display());
    }
    Ok(())
}

/// What `--json` prints: `{reference, rows, fits}`.
fn stdout_json(report: &StudyReport) -> serde_json::Value {
    json!({
        "reference": report.reference,
        "rows": report.rows,
        "fits": report.fits,
    })
}
