//! SVG plots of a run (plotters' SVG backend: text, no fonts needed).

use std::fmt::Display;

use kestrel_optim::IterationRecord;
use kestrel_sim::quadruped::LEGS;
use kestrel_tasks::gait::GaitSample;
use kestrel_tasks::hover::HoverTrajectoryRow;
use plotters::coord::Shift;
use plotters::prelude::*;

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

/// One line of a panel: a label and its (x, y) points.
pub struct Series<'a> {
    /// Legend text.
    pub label: &'a str,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// One panel of a stacked time plot.
pub struct Panel<'a> {
    /// Y axis description.
    pub y_desc: &'a str,
    /// Its lines.
    pub series: Vec<Series<'a>>,
}

const COLORS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}

/// Space around a chart and for its tick labels, px: one layout for every panel, so the
/// plotting area's size (which the equal-scale panels need) follows from the panel's.
const MARGIN: u32 = 8;
const X_LABELS: u32 = 32;
const Y_LABELS: u32 = 64;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Points = Vec<(f64, f64)>;

/// The plotting area's size in `area`, px.
fn plot_pixels(area: &Area) -> (u32, u32) {
    let (w, h) = area.dim_in_pixel();
    (
        w.saturating_sub(2 * MARGIN + Y_LABELS).max(1),
        h.saturating_sub(2 * MARGIN + X_LABELS).max(1),
    )
}

/// Metres per pixel that fit both ranges into `pixels` at one scale.
fn metres_per_pixel(x: (f64, f64), y: (f64, f64), pixels: (u32, u32)) -> f64 {
    ((x.1 - x.0) / f64::from(pixels.0)).max((y.1 - y.0) / f64::from(pixels.1))
}

/// `r` widened about its centre to span `pixels` at `metres_per_pixel`.
fn widen(r: (f64, f64), pixels: u32, metres_per_pixel: f64) -> (f64, f64) {
    let half = 0.5 * metres_per_pixel * f64::from(pixels);
    let mid = 0.5 * (r.0 + r.1);
    (mid - half, mid + half)
}

/// One chart: `lines` drawn as lines, `dots` as small filled circles, each with a legend
/// entry; colours by position in `lines` then `dots`.
fn draw_chart(
    area: &Area,
    x_desc: &str,
    y_desc: &str,
    x: (f64, f64),
    y: (f64, f64),
    lines: &[Series],
    dots: &[Series],
) -> Result<(), PlotError> {
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(PlotError::of)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(PlotError::of)?;
    let mut colors = COLORS.iter().cycle();
    for series in lines {
        let color = colors.next().unwrap_or(&BLACK);
        chart
            .draw_series(LineSeries::new(series.points.iter().copied(), color))
            .map_err(PlotError::of)?
            .label(series.label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color));
    }
    for series in dots {
        let color = colors.next().unwrap_or(&BLACK);
        chart
            .draw_series(
                series
                    .points
                    .iter()
                    .map(|&p| Circle::new(p, 2, color.mix(0.6).filled())),
            )
            .map_err(PlotError::of)?
            .label(series.label)
            .legend(move |(x, y)| Circle::new((x + 9, y), 3, color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(PlotError::of)
}

/// Panels stacked vertically over a shared x axis, as an SVG document.
pub fn stacked_svg(title: &str, x_desc: &str, panels: &[Panel]) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let height = 60 + 230 * panels.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (900, height)).into_drawing_area();
        root.fill(&WHITE).map_err(PlotError::of)?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(PlotError::of)?;
        let areas = root.split_evenly((panels.len(), 1));
        let x_range = range(
            panels
                .iter()
                .flat_map(|p| p.series.iter())
                .flat_map(|s| s.points.iter().map(|p| p.0)),
        );
        for (area, panel) in areas.iter().zip(panels) {
            let y_range = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1)),
            );
            draw_chart(
                area,
                x_desc,
                panel.y_desc,
                x_range,
                y_range,
                &panel.series,
                &[],
            )?;
        }
        root.present().map_err(PlotError::of)?;
    }
    Ok(svg)
}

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

/// The gait evaluation episode: the torso's path seen from above, its speed over time, and
/// each foot's locus in the body frame (side view, forward against up), dotted where the
/// foot bears load. The path and the loci are drawn at equal scale on both axes, so their
/// shapes are true; the four loci share one scale.
pub fn gait_svg(samples: &[GaitSample]) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 1150)).into_drawing_area();
        root.fill(&WHITE).map_err(PlotError::of)?;
        let root = root
            .titled(
                "kestrel gait: held-out episode of the tuned gait",
                ("sans-serif", 22),
            )
            .map_err(PlotError::of)?;
        let (path_area, rest) = root.split_vertically(300);
        let (speed_area, feet_area) = rest.split_vertically(250);
        torso_path(&path_area, samples)?;
        torso_speed(&speed_area, samples)?;
        foot_loci(&feet_area, samples)?;
        root.present().map_err(PlotError::of)?;
    }
    Ok(svg)
}

const CAPTION: (&str, u32) = ("sans-serif", 16);

/// The torso's path seen from above, at equal scale.
fn torso_path(area: &Area, samples: &[GaitSample]) -> Result<(), PlotError> {
    let area = area
        .titled("torso path, top view (equal scale)", CAPTION)
        .map_err(PlotError::of)?;
    let path: Points = samples
        .iter()
        .map(|s| (f64::from(s.position_m[0]), f64::from(s.position_m[1])))
        .collect();
    let (x, y) = (
        range(path.iter().map(|p| p.0)),
        range(path.iter().map(|p| p.1)),
    );
    let px = plot_pixels(&area);
    let mpp = metres_per_pixel(x, y, px);
    draw_chart(
        &area,
        "x, world (m)",
        "y, world (m)",
        widen(x, px.0, mpp),
        widen(y, px.1, mpp),
        &[Series {
            label: "torso (hip centre)",
            points: path,
        }],
        &[],
    )
}

/// The torso's speed along the walking direction: instantaneous and distance / time.
fn torso_speed(area: &Area, samples: &[GaitSample]) -> Result<(), PlotError> {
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
    let y = range(velocity.iter().chain(&mean).map(|p| p.1));
    draw_chart(
        &area,
        "time (s)",
        "speed (m/s)",
        x,
        y,
        &[
            Series {
                label: "velocity",
                points: velocity,
            },
            Series {
                label: "mean speed (distance / time)",
                points: mean,
            },
        ],
        &[],
    )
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

/// The learning curve: mean return against rollouts, with the held-out scores of the
/// initial and final parameters.
pub fn curve_svg(
    title: &str,
    records: &[IterationRecord],
    held_out: [(u64, f64); 2],
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(PlotError::of)?;
        let points: Vec<(f64, f64)> = records
            .iter()
            .map(|r| (r.rollouts as f64, r.objective))
            .collect();
        let all_y = points
            .iter()
            .map(|p| p.1)
            .chain(held_out.iter().map(|h| h.1));
        let (lo, hi) = all_y.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
        let (lo, hi) = if lo.is_finite() && hi > lo {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        } else {
            (lo - 1.0, lo + 1.0)
        };
        let x_max = points
            .iter()
            .map(|p| p.0)
            .chain(held_out.iter().map(|h| h.0 as f64))
            .fold(1.0, f64::max);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x_max * 1.02, lo..hi)
            .map_err(PlotError::of)?;
        chart
            .configure_mesh()
            .x_desc("rollouts")
            .y_desc("mean episode return")
            .draw()
            .map_err(PlotError::of)?;
        chart
            .draw_series(LineSeries::new(points, &BLUE))
            .map_err(PlotError::of)?
            .label("search scenarios")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE));
        chart
            .draw_series(
                held_out
                    .iter()
                    .map(|&(x, y)| Circle::new((x as f64, y), 5, RED.filled())),
            )
            .map_err(PlotError::of)?
            .label("held-out evaluation (initial, final)")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.filled()));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(PlotError::of)?;
        root.present().map_err(PlotError::of)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_scale_ranges_give_both_axes_one_scale() {
        let (x, y) = ((0.0, 4.0), (-0.1, 0.1));
        let px = (800, 200);
        let mpp = metres_per_pixel(x, y, px);
        let (wx, wy) = (widen(x, px.0, mpp), widen(y, px.1, mpp));
        assert!(((wx.1 - wx.0) / 800.0 - (wy.1 - wy.0) / 200.0).abs() < 1e-12);
        // Every point still shows, centred.
        assert!(wx.0 <= x.0 && wx.1 >= x.1 && wy.0 <= y.0 && wy.1 >= y.1);
        assert!((wy.0 + wy.1).abs() < 1e-12);
    }

    #[test]
    fn stacked_plot_has_every_label() {
        let panels = [
            Panel {
                y_desc: "position (m)",
                series: vec![Series {
                    label: "north",
                    points: vec![(0.0, 1.0), (1.0, 0.5)],
                }],
            },
            Panel {
                y_desc: "controls",
                series: vec![Series {
                    label: "collective",
                    points: vec![(0.0, 0.2), (1.0, 0.25)],
                }],
            },
        ];
        let svg = stacked_svg("t", "time (s)", &panels).unwrap();
        for text in ["north", "collective", "position (m)", "time (s)"] {
            assert!(svg.contains(text), "{text}");
        }
    }
}
