//! The hover figure: the held-out flight of the tuned controller.

use kestrel_tasks::hover::HoverTrajectoryRow;

use super::PlotError;
use super::axes::{Panel, Series, stacked_svg};

/// The hover evaluation episode: position error, attitude and the four controls over time.
pub fn hover_flight_svg(rows: &[HoverTrajectoryRow]) -> Result<String, PlotError> {
    let line = |label, f: &dyn Fn(&HoverTrajectoryRow) -> f64| Series {
        label,
        points: rows.iter().map(|r| (r.time_s, f(r))).collect(),
    };
    let panels = [
        Panel {
            y_desc: "position error (m)",
            series: vec![
                line("north", &|r| r.x_m),
                line("east", &|r| r.y_m),
                line("down", &|r| r.z_m),
            ],
        },
        Panel {
            y_desc: "attitude (deg)",
            series: vec![
                line("roll", &|r| r.roll_deg),
                line("pitch", &|r| r.pitch_deg),
                line("yaw", &|r| r.yaw_deg),
            ],
        },
        Panel {
            y_desc: "controls",
            series: vec![
                line("aileron", &|r| r.aileron),
                line("elevator", &|r| r.elevator),
                line("rudder", &|r| r.rudder),
                line("collective", &|r| r.collective),
            ],
        },
    ];
    stacked_svg(
        "kestrel hover: held-out episode of the tuned controller",
        "time (s)",
        &panels,
    )
}
