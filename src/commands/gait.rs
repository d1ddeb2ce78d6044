//! `kestrel gait`: the gait task plugged into the shared search command.

use kestrel_tasks::GaitTask;
use kestrel_tasks::gait::GaitWatched;

use crate::cli::SearchArgs;
use crate::commands::search::{self, CliTask};
use crate::plots::{PlotError, gait_svg};
use crate::run_dir;

impl CliTask for GaitTask {
    const PLOT: &'static str = run_dir::GAIT_PLOT;

    fn plot(watched: &GaitWatched) -> Result<String, PlotError> {
        gait_svg(&watched.samples, watched.commanded.as_ref())
    }
}

/// Runs `kestrel gait`.
pub fn run(args: &SearchArgs) -> anyhow::Result<()> {
    search::run::<GaitTask>(args)
}
