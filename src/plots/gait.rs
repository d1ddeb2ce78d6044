//! The gait figure: the held-out walk of the tuned gait.

use kestrel_sim::quadruped::LEGS;
use kestrel_tasks::gait::{Commanded, GaitSample};
use plotters::prelude::*;

use super::PlotError;
use super::axes::{Area, Points, Series, draw_chart, metres_per_pixel, plot_pixels, range, widen};

mod commanded;

/// The gait evaluation episode: the torso's path seen from above, its speed and heading over
/// time (with the velocity `commanded`, if one was, beside them), and each foot's locus in
/// the body frame (side view, forward against up), dotted where the foot bears load. The
/// path and the loci are drawn at equal scale on both axes, so their shapes are true; the
/// four loci share one scale.
pub fn gait_svg(
    samples: &[GaitSample],
    commanded: Option<&Commanded>,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 1400)).into_drawing_area();
        root.fill(&WHITE).map_err(PlotError::of)?;
        let root = root
            .titled(
                "kestrel gait: held-out episode of the tuned gait",
                ("sans-serif", 22),
            )
            .map_err(PlotError::of)?;
        let (path_area, rest) = root.split_vertically(300);
        let (speed_area, rest) = rest.split_vertically(250);
        let (heading_area, feet_area) = rest.split_vertically(250);
        torso_path(&path_area, samples, commanded)?;
        torso_speed(&speed_area, samples, commanded)?;
        commanded::torso_heading(&heading_area, samples, commanded)?;
        foot_loci(&feet_area, samples)?;
        root.present().map_err(PlotError::of)?;
    }
    Ok(svg)
}

const CAPTION: (&str, u32) = ("sans-serif", 16);

/// The torso's path seen from above, at equal scale, and the commanded one.
fn torso_path(
    area: &Area,
    samples: &[GaitSample],
    commanded: Option<&Commanded>,
) -> Result<(), PlotError> {
    let area = area
        .titled("torso path, top view (equal scale)", CAPTION)
        .map_err(PlotError::of)?;
    let path: Points = samples
        .iter()
        .map(|s| (f64::from(s.position_m[0]), f64::from(s.position_m[1])))
        .collect();
    let asked = commanded.map_or_else(Vec::new, |c| commanded::commanded_path(samples, c));
    let (x, y) = (
        range(path.iter().chain(&asked).map(|p| p.0)),
        range(path.iter().chain(&asked).map(|p| p.1)),
    );
    let px = plot_pixels(&area);
    let mpp = metres_per_pixel(x, y, px);
    let mut lines = vec![Series {
        label: "torso (hip centre)",
        points: path,
    }];
    if commanded.is_some() {
        lines.push(Series {
            label: "commanded",
            points: asked,
        });
    }
    draw_chart(
        &area,
        "x, world (m)",
        "y, world (m)",
        widen(x, px.0, mpp),
        widen(y, px.1, mpp),
        &lines,
        &[],
    )
}

/// The torso's speed along the walking direction: instantaneous and distance / time; with a
/// command, its speed along its own heading and the commanded speed.
fn torso_speed(
    area: &Area,
    samples: &[GaitSample],
    commanded: Option<&Commanded>,
) -> Result<(), PlotError> {
    let area = area
        .titled("torso speed along the walking direction", CAPTION)
        .map_err(PlotError::of)?;
    let velocity: Points = samples
        .iter()
        .map(|s| (f64::from(s.time_s), f64::from(s.forward_speed_m_s)))
        .collect();
    // From the first step on: at t = 0 distance / time is 0 / 0.
    let mean: Points = samples
        .iter()
        .filter(|s| s.time_s > 0.0)
        .map(|s| (f64::from(s.time_s), f64::from(s.distance_m / s.time_s)))
        .collect();
    let x = range(velocity.iter().map(|p| p.0));
    let mut lines = vec![
        Series {
            label: "velocity",
            points: velocity,
        },
        Series {
            label: "mean speed (distance / time)",
            points: mean,
        },
    ];
    if let Some(c) = commanded {
        let along_heading = samples
            .iter()
            .map(|s| (f64::from(s.time_s), f64::from(s.heading_speed_m_s)))
            .collect();
        lines.push(Series {
            label: "velocity along its heading",
            points: along_heading,
        });
        lines.push(Series {
            label: "commanded",
            points: commanded::commanded_speed(samples, c),
        });
    }
    let y = range(lines.iter().flat_map(|l| &l.points).map(|p| p.1));
    draw_chart(&area, "time (s)", "speed (m/s)", x, y, &lines, &[])
}

/// Each foot's locus in the body frame (forward against up), dotted where it bears load;
/// the four at one equal scale.
fn foot_loci(area: &Area, samples: &[GaitSample]) -> Result<(), PlotError> {
    let area = area
        .titled(
            "foot loci in the body frame, from the joint angles (equal scale)",
            CAPTION,
        )
        .map_err(PlotError::of)?;
    let cells = area.split_evenly((2, 2));
    let loci: Vec<(Points, Points)> = (0..4)
        .map(|l| {
            let point = |s: &GaitSample| (f64::from(s.feet_m[l][0]), f64::from(s.feet_m[l][2]));
            let loaded = samples.iter().filter(|s| s.contacts[l]).map(point);
            (samples.iter().map(point).collect(), loaded.collect())
        })
        .collect();
    let ranges: Vec<_> = loci
        .iter()
        .map(|(line, _)| {
            (
                range(line.iter().map(|p| p.0)),
                range(line.iter().map(|p| p.1)),
            )
        })
        .collect();
    let px = cells.first().map_or((1, 1), plot_pixels);
    let mpp = ranges
        .iter()
        .map(|&(x, y)| metres_per_pixel(x, y, px))
        .fold(0.0, f64::max);
    for (l, (cell, (line, loaded))) in cells.iter().zip(loci).enumerate() {
        let (x, y) = ranges[l];
        draw_chart(
            cell,
            "forward (m)",
            "up (m)",
            widen(x, px.0, mpp),
            widen(y, px.1, mpp),
            &[Series {
                label: LEGS[l].name(),
                points: line,
            }],
            &[Series {
                label: "bearing load",
                points: loaded,
            }],
        )?;
    }
    Ok(())
}
