//! `kestrel eval`: score saved parameters on the held-out scenarios of their config.

use kestrel_optim::SeedStreams;
use kestrel_policies::HOVER_PARAM_NAMES;
use kestrel_policies::gait::PARAM_NAMES as GAIT_PARAM_NAMES;
use serde_json::json;

use crate::cli::EvalArgs;
use crate::commands::thread_pool;
use crate::config::{self, Task};
use crate::error::InputError;
use crate::run_dir;
use crate::tasks::gait::{self, GaitRunConfig};
use crate::tasks::hover::{HoverRunConfig, score};

/// Runs `kestrel eval`.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    match config::peek_task(&args.config)? {
        Task::Hover => eval_hover(args),
        Task::Gait => eval_gait(args),
        other => Err(InputError::new(format!(
            "{}: key `task` is \"{}\": kestrel eval scores hover and gait parameters",
            args.config.display(),
            other.name()
        ))
        .into()),
    }
}

fn eval_hover(args: &EvalArgs) -> anyhow::Result<()> {
    let config: HoverRunConfig = config::load(&args.config, &args.overrides)?;
    let task = config.task_instance()?;
    let params = run_dir::read_params(&args.params, "hover", &HOVER_PARAM_NAMES)?;
    let episodes = args.episodes.map_or(config.eval.episodes, |n| n as usize);
    let seeds = SeedStreams::new(config.search.seed).held_out_seeds(episodes);
    let pool = thread_pool(args.threads)?;
    let s = score(&task, &params, &seeds, &pool);
    if args.json {
        let out = json!({
            "task": "hover",
            "episodes": episodes,
            "episode_steps": config.env.episode_steps,
            "objective": s.objective,
            "rms_position_m": s.rms_position_m,
            "crashes": s.crashes,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "hover, {episodes} held-out episodes of {} steps: objective {}, rms position {:.4} m, \
             crashes {}",
            config.env.episode_steps, s.objective, s.rms_position_m, s.crashes
        );
    }
    Ok(())
}

/// Scores gait parameters exactly as `kestrel gait` scores its final gait: the same held-out
/// seeds (from the config's master seed), the same objective.
fn eval_gait(args: &EvalArgs) -> anyhow::Result<()> {
    let config: GaitRunConfig = config::load(&args.config, &args.overrides)?;
    let task = config.task_instance()?;
    let params = run_dir::read_params(&args.params, "gait", &GAIT_PARAM_NAMES)?;
    let episodes = args.episodes.map_or(config.eval.episodes, |n| n as usize);
    let seeds = SeedStreams::new(config.search.seed).held_out_seeds(episodes);
    let pool = thread_pool(args.threads)?;
    let s = gait::score(&task, &params, &seeds, &pool);
    if args.json {
        let out = json!({
            "task": "gait",
            "episodes": episodes,
            "episode_s": config.env.episode_s,
            "objective": s.objective,
            "speed_m_s": s.speed_m_s,
            "falls": s.falls,
            "foot_slip_m_s": s.foot_slip_m_s,
            "max_tilt_deg": s.max_tilt_deg,
            "saturation": s.saturation,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "gait, {episodes} held-out episodes of {} s: objective {}, speed {:.4} m/s, falls {}, \
             foot slip {:.3} m/s, max tilt {:.1} deg",
            config.env.episode_s,
            s.objective,
            s.speed_m_s,
            s.falls,
            s.foot_slip_m_s,
            s.max_tilt_deg
        );
    }
    Ok(())
}
