//! What every figure shares: series and panels, the colours, the layout and the equal-scale
//! axes, one chart, and panels stacked over one time axis.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::PlotError;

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

pub(super) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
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

pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
pub(super) type Points = Vec<(f64, f64)>;

/// The plotting area's size in `area`, px.
pub(super) fn plot_pixels(area: &Area) -> (u32, u32) {
    let (w, h) = area.dim_in_pixel();
    (
        w.saturating_sub(2 * MARGIN + Y_LABELS).max(1),
        h.saturating_sub(2 * MARGIN + X_LABELS).max(1),
    )
}

/// Metres per pixel that fit both ranges into `pixels` at one scale.
pub(super) fn metres_per_pixel(x: (f64, f64), y: (f64, f64), pixels: (u32, u32)) -> f64 {
    ((x.1 - x.0) / f64::from(pixels.0)).max((y.1 - y.0) / f64::from(pixels.1))
}

/// `r` widened about its centre to span `pixels` at `metres_per_pixel`.
pub(super) fn widen(r: (f64, f64), pixels: u32, metres_per_pixel: f64) -> (f64, f64) {
    let half = 0.5 * metres_per_pixel * f64::from(pixels);
    let mid = 0.5 * (r.0 + r.1);
    (mid - half, mid + half)
}

/// One chart: `lines` drawn as lines, `dots` as small filled circles, each with a legend
/// entry; colours by position in `lines` then `dots`.
pub(super) fn draw_chart(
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
