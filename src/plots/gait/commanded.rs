//! What gait.svg draws of a velocity command beside the measured motion: the path it asks
//! for, its speed and its heading.

use kestrel_tasks::gait::{Commanded, GaitSample};

use super::{Area, CAPTION, PlotError, Points, Series, draw_chart, range};

/// The path the command asks for from the episode's start: its speed along a heading that
/// turns at its yaw rate (a circle, or a straight line), at the samples' times.
pub(super) fn commanded_path(samples: &[GaitSample], c: &Commanded) -> Points {
    let Some(first) = samples.first() else {
        return Vec::new();
    };
    let heading0 = f64::from(first.heading_deg).to_radians();
    let (mut x, mut y) = (
        f64::from(first.position_m[0]),
        f64::from(first.position_m[1]),
    );
    let mut t0 = f64::from(first.time_s);
    let mut path = vec![(x, y)];
    for s in &samples[1..] {
        let t = f64::from(s.time_s);
        // The heading at the step's middle: exact for a straight line, second order on a circle.
        let heading = heading0 + c.yaw_rate_rad_s * 0.5 * (t0 + t);
        x += c.speed_m_s * (t - t0) * heading.cos();
        y += c.speed_m_s * (t - t0) * heading.sin();
        path.push((x, y));
        t0 = t;
    }
    path
}

/// The commanded speed as a line over the episode.
pub(super) fn commanded_speed(samples: &[GaitSample], c: &Commanded) -> Points {
    samples
        .iter()
        .map(|s| (f64::from(s.time_s), c.speed_m_s))
        .collect()
}

/// The torso's heading over time, and the command's (its start heading turning at the
/// commanded yaw rate; straight ahead without a command).
pub(super) fn torso_heading(
    area: &Area,
    samples: &[GaitSample],
    commanded: Option<&Commanded>,
) -> Result<(), PlotError> {
    let area = area
        .titled("torso heading (from world x, counter-clockwise)", CAPTION)
        .map_err(PlotError::of)?;
    let measured: Points = samples
        .iter()
        .map(|s| (f64::from(s.time_s), f64::from(s.heading_deg)))
        .collect();
    let start = measured.first().map_or(0.0, |p| p.1);
    let yaw_rate = commanded.map_or(0.0, |c| c.yaw_rate_rad_s.to_degrees());
    let asked: Points = measured
        .iter()
        .map(|&(t, _)| (t, start + yaw_rate * t))
        .collect();
    let x = range(measured.iter().map(|p| p.0));
    let y = range(measured.iter().chain(&asked).map(|p| p.1));
    let label = if commanded.is_some() {
        "commanded"
    } else {
        "straight ahead"
    };
    draw_chart(
        &area,
        "time (s)",
        "heading (deg)",
        x,
        y,
        &[
            Series {
                label: "measured",
                points: measured,
            },
            Series {
                label,
                points: asked,
            },
        ],
        &[],
    )
}
