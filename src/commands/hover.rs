//! `kestrel hover`: the hover task plugged into the shared search command.

use kestrel_tasks::HoverTask;
use kestrel_tasks::hover::HoverWatched;

use crate::cli::SearchArgs;
use crate::commands::search::{self, CliTask};
use crate::plots::{PlotError, hover_flight_svg};
use crate::run_dir;

impl CliTask for HoverTask {
    const PLOT: &'static str = run_dir::FLIGHT_PLOT;

    fn plot(watched: &HoverWatched) -> Result<String, PlotError> {
        hover_flight_svg(&watched.rows)
    }
}

/// Runs `kestrel hover`.
pub fn run(args: &SearchArgs) -> anyhow::Result<()> {
    search::run::<HoverTask>(args)
}
