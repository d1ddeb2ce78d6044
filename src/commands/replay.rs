//! `kestrel replay RUN_DIR`: write a self-contained HTML replay of the run's held-out episode.

use std::path::{Path, PathBuf};

use kestrel_config::ConfigKind;
use kestrel_config::file::{load, peek_kind};
use kestrel_tasks::scene::Scene;
use kestrel_tasks::{GaitTask, HoverTask, Task, Watched};

use crate::commands::build_task;
use crate::error::InputError;
use crate::replay::render_html;
use crate::run_dir;

/// Runs `kestrel replay`; returns the page's path.
pub fn run(dir: &Path, out: Option<&Path>) -> anyhow::Result<PathBuf> {
    let config_path = dir.join(run_dir::CONFIG);
    if !config_path.exists() {
        return Err(InputError::new(format!(
            "{}: not a kestrel run directory (no config.toml)",
            dir.display()
        ))
        .into());
    }
    let scene = match peek_kind(&config_path)? {
        ConfigKind::Hover => scene::<HoverTask>(dir, &config_path)?,
        ConfigKind::Gait => scene::<GaitTask>(dir, &config_path)?,
        other => {
            return Err(InputError::new(format!(
                "{}: kestrel replay does not replay {} runs",
                config_path.display(),
                other.name()
            ))
            .into());
        }
    };
    let out = out.map_or_else(|| dir.join(run_dir::REPLAY), Path::to_path_buf);
    run_dir::write_atomic(&out, render_html(&scene)?.as_bytes())
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", out.display()))?;
    Ok(out)
}

/// The episode trajectory.csv and the run's plot show: the final parameters on the first
/// held-out seed, re-simulated (a run is a pure function of its config and parameters).
fn scene<T: Task>(dir: &Path, config_path: &Path) -> anyhow::Result<Scene> {
    let (config, source) = load::<T::Config>(config_path, &[])?;
    let task: T = build_task(config, &source)?;
    let params_path = dir.join(run_dir::PARAMS);
    let params = run_dir::read_params(&params_path, T::NAME, task.param_names())?;
    let seed = task.held_out_seeds(1)[0];
    let watched = task
        .watch(&params, seed)
        .map_err(|e| InputError::new(format!("{}: {e}", params_path.display())))?;
    Ok(watched.scene().clone())
}
