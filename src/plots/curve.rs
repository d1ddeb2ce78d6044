//! The search's learning curve.

use kestrel_optim::IterationRecord;
use plotters::prelude::*;

use super::PlotError;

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
