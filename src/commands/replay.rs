//! `kestrel replay RUN_DIR`: write a self-contained HTML replay of the run's held-out episode.

use std::path::{Path, PathBuf};

use kestrel_optim::SeedStreams;
use kestrel_policies::HOVER_PARAM_NAMES;
use kestrel_policies::gait::PARAM_NAMES;

use crate::config::{self, Task};
use crate::error::InputError;
use crate::replay::{gait_scene, hover_scene, render_html};
use crate::run_dir;
use crate::tasks::gait::GaitRunConfig;
use crate::tasks::hover::HoverRunConfig;

/// Runs `kestrel replay`; returns the page's path.
pub fn run(dir: &Path, out: Option<&Path>) -> anyhow::Result<PathBuf> {
    let config_path = dir.join("config.toml");
    if !config_path.exists() {
        return Err(InputError::new(format!(
            "{}: not a kestrel run directory (no config.toml)",
            dir.display()
        ))
        .into());
    }
    let params_path = dir.join(run_dir::PARAMS);
    let scene = match config::peek_task(&config_path)? {
        Task::Hover => {
            let config: HoverRunConfig = config::load(&config_path, &[])?;
            let task = config.task_instance()?;
            let params = run_dir::read_params(&params_path, "hover", &HOVER_PARAM_NAMES)?;
            let seed = SeedStreams::new(config.search.seed).held_out_seeds(1)[0];
            hover_scene(&config, &task, &params, seed)?
        }
        Task::Gait => {
            let config: GaitRunConfig = config::load(&config_path, &[])?;
            let task = config.task_instance()?;
            let params = run_dir::read_params(&params_path, "gait", &PARAM_NAMES)?;
            // The episode trajectory.csv and gait.svg show: the first held-out seed.
            let seed = SeedStreams::new(config.search.seed).held_out_seeds(1)[0];
            gait_scene(&task, &params, seed)?
        }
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
