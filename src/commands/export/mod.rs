//! `kestrel export RUN_DIR`: a gait run's learned gait as what a robot plays, written from
//! the run's config and parameters (a run is a pure function of both).
//!
//! Every format writes the same trajectory: the standing posture the episode starts in,
//! the targets as the controller sends them from standing until they settle (the
//! transition), then the cycle to loop: as many whole gait periods as close on the control
//! grid, so that looping it sends what the controller sends (kestrel_tasks::gait::playback
//! says why); one row per control step, per joint by its robot-file name, in radians; the
//! simulated servos' PD gains and torque limits; and `playback.toml`, how to play it (the
//! control rate, the period, when the cycle starts, how long it lasts).

mod csv;
mod ros2;

use std::path::{Path, PathBuf};

use kestrel_config::ConfigKind;
use kestrel_config::file::{load, peek_kind};
use kestrel_tasks::gait::{GaitPlayback, playback};
use kestrel_tasks::{GaitTask, Task};
use serde::Serialize;

use crate::cli::{ExportArgs, ExportFormat};
use crate::commands::build_task;
use crate::error::InputError;
use crate::run_dir;

/// The directory written when `--out` is not given, inside the run directory.
pub const EXPORT_DIR: &str = "export";
/// How to play the trajectory.
pub const PLAYBACK: &str = "playback.toml";

/// Runs `kestrel export`; returns the files written.
pub fn run(args: &ExportArgs) -> anyhow::Result<Vec<PathBuf>> {
    let dir = &args.run_dir;
    let config_path = dir.join(run_dir::CONFIG);
    if !config_path.exists() {
        return Err(InputError::new(format!(
            "{}: not a kestrel run directory (no config.toml)",
            dir.display()
        ))
        .into());
    }
    let kind = peek_kind(&config_path)?;
    if kind != ConfigKind::Gait {
        return Err(InputError::new(format!(
            "{}: kestrel export writes a gait run's joint trajectory; this is a {} run",
            config_path.display(),
            kind.name()
        ))
        .into());
    }
    let (config, source) = load::<<GaitTask as Task>::Config>(&config_path, &[])?;
    let robot_file = config.robot.file().path;
    let task: GaitTask = build_task(config, &source)?;
    let params_path = dir.join(run_dir::PARAMS);
    let params = run_dir::read_params(&params_path, GaitTask::NAME, task.param_names())?;
    let gait = playback(task.gait(), &params)
        .map_err(|e| InputError::new(format!("{}: {e}", params_path.display())))?;
    let out = args.out.clone().unwrap_or_else(|| dir.join(EXPORT_DIR));
    std::fs::create_dir_all(&out)
        .map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", out.display()))?;
    let mut files = match args.format {
        ExportFormat::Csv => vec![
            ("trajectory.csv", csv::trajectory(&gait)),
            ("joints.csv", csv::joints(&gait)),
        ],
        ExportFormat::Ros2Yaml => vec![
            ("start.yaml", ros2::start(&gait)),
            ("cycle.yaml", ros2::cycle(&gait)),
            ("joints.yaml", ros2::joints(&gait)),
        ],
    };
    files.push((PLAYBACK, playback_toml(&gait, &robot_file)?));
    files
        .into_iter()
        .map(|(name, text)| {
            let path = out.join(name);
            run_dir::write_atomic(&path, text.as_bytes())
                .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?;
            Ok(path)
        })
        .collect()
}

/// Times on a nanosecond grid (ROS's `builtin_interfaces/Duration`), so that every format
/// gives the same time stamps: row `k` of a segment at `k` control periods from its start.
pub struct Clock {
    /// The control period, ns.
    pub dt_ns: u64,
    /// The cycle's length, ns: a whole number of control periods.
    pub cycle_ns: u64,
    /// The cycle's first row, ns since setting off.
    pub cycle_start_ns: u64,
}

impl Clock {
    /// The clock of `gait`'s rows.
    pub fn of(gait: &GaitPlayback) -> Self {
        let ns = |s: f32| (f64::from(s) * 1e9).round() as u64;
        let dt_ns = ns(gait.control_dt_s);
        Self {
            dt_ns,
            cycle_ns: dt_ns * gait.cycle.len() as u64,
            cycle_start_ns: dt_ns * gait.transition.len() as u64,
        }
    }
}

/// Seconds of `ns` nanoseconds, written exactly and without trailing zeros.
pub fn seconds(ns: u64) -> String {
    let text = format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000);
    text.trim_end_matches('0').trim_end_matches('.').to_owned()
}

#[derive(Serialize)]
struct Playback<'a> {
    robot: &'a Path,
    joints: &'a [String],
    control_hz: f64,
    control_dt_s: f32,
    period_s: f32,
    cycle_start_s: f64,
    cycle_s: f64,
    cycle_periods: usize,
    transition_steps: usize,
    cycle_steps: usize,
    velocity_feedforward: bool,
    torque_speed_line: bool,
}

fn playback_toml(gait: &GaitPlayback, robot: &Path) -> anyhow::Result<String> {
    let clock = Clock::of(gait);
    let table = Playback {
        robot,
        joints: &gait.joint_names,
        // The rate the float32 period was set as (0.01 s is 0.0099999998 s).
        control_hz: format!("{:.6e}", 1.0 / f64::from(gait.control_dt_s)).parse()?,
        control_dt_s: gait.control_dt_s,
        period_s: gait.period_s,
        cycle_start_s: clock.cycle_start_ns as f64 / 1e9,
        cycle_s: clock.cycle_ns as f64 / 1e9,
        cycle_periods: gait.cycle_periods,
        transition_steps: gait.transition.len(),
        cycle_steps: gait.cycle.len(),
        velocity_feedforward: gait.velocity_feedforward,
        torque_speed_line: gait.torque_speed_line,
    };
    let header = "\
# How to play this gait (kestrel export). Stand the robot in the `stand` posture, send the
# transition rows one per control period (control_dt_s), then the cycle rows one per
# control period, over and over (its last row leads to its first one control period later;
# the cycle spans cycle_periods gait periods of period_s, cycle_s in all, so that it closes
# on the control grid). Targets are joint positions in
# radians for a PD servo with the gains and torque limits of the joints file; with
# velocity_feedforward the simulated PD also tracked the targets' rate (their change over
# the last control period), and with torque_speed_line the available torque fell linearly
# from the effort limit at rest to zero at the no-load speed.
";
    Ok(format!("{header}{}", toml::to_string(&table)?))
}

#[cfg(test)]
mod tests {
    use super::seconds;

    #[test]
    fn seconds_are_exact_decimals() {
        assert_eq!(seconds(0), "0");
        assert_eq!(seconds(10_000_000), "0.01");
        assert_eq!(seconds(1_460_000_000), "1.46");
        assert_eq!(seconds(2_000_000_001), "2.000000001");
    }
}
