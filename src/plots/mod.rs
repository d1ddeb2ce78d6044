//! SVG plots of a run (plotters' SVG backend: text, no fonts needed).
//!
//! One module per figure family: `hover` (the flight), `gait` (the walk), `curve` (the search's
//! learning curve), over `axes` (the charts, panels and equal-scale axes they share). The
//! gradient study's figures are drawn by `commands::gradient`.

mod axes;
mod curve;
mod gait;
mod hover;

use std::fmt::Display;

pub use axes::{Panel, Series, stacked_svg};
pub use curve::curve_svg;
pub use gait::gait_svg;
pub use hover::hover_flight_svg;

/// A plot could not be drawn (plotters' message).
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the plot: {0}")]
pub struct PlotError(String);

impl PlotError {
    /// plotters' error `e`.
    pub(crate) fn of(e: impl Display) -> Self {
        Self(e.to_string())
    }
}
