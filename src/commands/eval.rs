//! `kestrel eval`: score saved parameters on the held-out scenarios of their config, exactly
//! as the run that wrote them scored its final parameters.

use kestrel_config::ConfigKind;
use kestrel_config::file::{load, peek_kind};
use kestrel_tasks::{GaitTask, HoverTask, Task};

use crate::cli::EvalArgs;
use crate::commands::backend::{Evaluators, LocalEvaluators};
use crate::commands::build_task;
use crate::error::InputError;
use crate::run_dir;

/// Runs `kestrel eval`.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    run_with(args, &LocalEvaluators)
}

/// [`run`] with the evaluators `evaluators` makes.
pub fn run_with(args: &EvalArgs, evaluators: &impl Evaluators) -> anyhow::Result<()> {
    match peek_kind(&args.config)? {
        ConfigKind::Hover => eval::<HoverTask>(args, evaluators),
        ConfigKind::Gait => eval::<GaitTask>(args, evaluators),
        other => Err(InputError::new(format!(
            "{}: key `task` is \"{}\": kestrel eval scores hover and gait parameters",
            args.config.display(),
            other.name()
        ))
        .into()),
    }
}

fn eval<T: Task>(args: &EvalArgs, evaluators: &impl Evaluators) -> anyhow::Result<()> {
    let (config, source) = load::<T::Config>(&args.config, &args.overrides)?;
    let task: T = build_task(config, &source)?;
    let params = run_dir::read_params(&args.params, T::NAME, task.param_names())?;
    let episodes = args
        .episodes
        .map_or(task.held_out_episodes(), |n| n as usize);
    let evaluator = evaluators.for_task(&task, args.threads)?;
    let report = task.score_report(evaluator.as_ref(), &params, episodes)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{report}");
    }
    Ok(())
}
