//! SVG plots of a run (plotters' SVG backend: text, no fonts needed).

use plotters::prelude::*;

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

/// Panels stacked vertically over a shared x axis, as an SVG document.
pub fn stacked_svg(title: &str, x_desc: &str, panels: &[Panel]) -> Result<String, String> {
    let mut svg = String::new();
    {
        let height = 60 + 230 * panels.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (900, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| e.to_string())?;
        let areas = root.split_evenly((panels.len(), 1));
        let x_range = range(
            panels
                .iter()
                .flat_map(|p| p.series.iter())
                .flat_map(|s| s.points.iter().map(|p| p.0)),
        );
        for (area, panel) in areas.iter().zip(panels) {
            let (lo, hi) = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1)),
            );
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .x_label_area_size(32)
                .y_label_area_size(64)
                .build_cartesian_2d(x_range.0..x_range.1, lo..hi)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(panel.y_desc)
                .draw()
                .map_err(|e| e.to_string())?;
            for (series, color) in panel.series.iter().zip(COLORS.iter().cycle()) {
                chart
                    .draw_series(LineSeries::new(series.points.iter().copied(), color))
                    .map_err(|e| e.to_string())?
                    .label(series.label)
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// The hover evaluation episode: position error, attitude and the four controls over time.
pub fn hover_flight_svg(
    rows: &[crate::tasks::hover::HoverTrajectoryRow],
) -> Result<String, String> {
    let line = |label, f: &dyn Fn(&crate::tasks::hover::HoverTrajectoryRow) -> f64| Series {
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

#[cfg(test)]
mod tests {
    use super::*;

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
