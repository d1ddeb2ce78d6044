//! How a finished study is shown: the terminal table, the lecture's claims checked against
//! it, and the log-log plot.

use std::fmt::Write;

use kestrel_optim::study::{Reference, StudyReport, StudyRow};
use kestrel_optim::{Method, Seeding};
use serde_json::json;

use super::compare::{self, equal_budget};
use crate::plots::PlotError;

/// The report as JSON: what `--json` prints and study.json holds after its header.
pub fn json(report: &StudyReport) -> serde_json::Value {
    json!({
        "reference": report.reference,
        "rows": report.rows,
        "fits": report.fits,
        "finite_difference_reference": report.finite_difference_reference,
        "reference_agreement": report.reference_agreement,
        "analytic_cost": report.analytic_cost,
        "analytic_vs_central": equal_budget(report),
        "skipped": report.skipped,
    })
}

/// How a reference is described in the table.
fn describe(r: &Reference) -> String {
    let what = match r.estimator {
        Method::Analytic => "analytic gradient".to_owned(),
        method => format!("{method} differences, eps {} (scale units)", r.eps),
    };
    let ref_norm = r.scaled_gradient.iter().map(|g| g * g).sum::<f64>().sqrt();
    format!(
        "{what}, {} seeding, {} held-out episodes, {} rollouts; |g| {:.4e}, error floor {:.3e} \
         (scale units)",
        r.seeding, r.episodes, r.rollouts, ref_norm, r.error_floor
    )
}

/// The lines about the references and the analytic gradient's cost, where there are any.
fn analytic_lines(report: &StudyReport, s: &mut String) {
    if let (Some(fd), Some(a)) = (
        &report.finite_difference_reference,
        &report.reference_agreement,
    ) {
        let _ = writeln!(
            s,
            "finite-difference reference: {}\n  its distance from the analytic one: cosine \
             {:.6}, relative error {:.3e}, |difference| {:.3e}, largest coordinate relative \
             error {:.3e}",
            describe(fd),
            a.cosine,
            a.relative_error,
            a.difference,
            a.max_coordinate_relative_error
        );
    }
    if let Some(c) = &report.analytic_cost {
        let _ = writeln!(
            s,
            "analytic gradient cost: {:.2} rollouts each (measured {:.2}: median of {} rounds \
             of {} scenarios on one thread; rollout {:.3} ms, gradient {:.3} ms)",
            c.rollout_equivalents,
            c.measured_rollout_equivalents,
            c.rounds.len(),
            c.scenarios,
            c.rollout_seconds * 1e3,
            c.gradient_seconds * 1e3
        );
    }
    for skip in &report.skipped {
        let _ = writeln!(s, "skipped {}: {}", skip.estimator, skip.reason);
    }
    let rows = equal_budget(report);
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "\nanalytic vs central at equal budget (RMSE in scale units)\n{:<11} {:>6} {:>9} {:>11} \
         {:>6} {:>8} {:>11} {:>9}",
        "seeding", "N", "gradients", "analytic", "N", "episodes", "central", "central/an"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<11} {:>6} {:>9} {:>11.4e} {:>6} {:>8} {:>11.4e} {:>9.1}",
            r.seeding.name(),
            r.analytic_n,
            r.analytic_gradients,
            r.analytic_rmse,
            r.central_n,
            r.central_episodes,
            r.central_rmse,
            r.central_over_analytic
        );
    }
}

/// The rows of `(method, seeding)`, in budget order.
fn series(report: &StudyReport, method: Method, seeding: Seeding) -> Vec<&StudyRow> {
    report
        .rows
        .iter()
        .filter(|r| r.estimator == method && r.seeding == seeding)
        .collect()
}

/// The (estimator, seeding) pairs of the report, in the order the study ran them.
fn pairs(report: &StudyReport) -> Vec<(Method, Seeding)> {
    let mut out: Vec<(Method, Seeding)> = Vec::new();
    for r in &report.rows {
        if !out.contains(&(r.estimator, r.seeding)) {
            out.push((r.estimator, r.seeding));
        }
    }
    out
}

fn slope(report: &StudyReport, method: Method, seeding: Seeding) -> Option<f64> {
    report
        .fits
        .iter()
        .find(|f| f.estimator == method && f.seeding == seeding)
        .map(|f| f.slope)
}

/// The table printed on the terminal: the reference, one line per row, the fitted slopes and
/// the lecture's claims.
pub fn table(report: &StudyReport) -> String {
    let r = &report.reference;
    let ref_norm = r.scaled_gradient.iter().map(|g| g * g).sum::<f64>().sqrt();
    let mut s = String::new();
    let _ = writeln!(s, "reference: {}", describe(r));
    analytic_lines(report, &mut s);
    let _ = writeln!(
        s,
        "\n{:<13} {:<11} {:>6} {:>8} {:>9} {:>11} {:>9} {:>7}",
        "estimator", "seeding", "N", "episodes", "best eps", "rmse", "rmse/|g|", "cosine"
    );
    for row in &report.rows {
        let _ = writeln!(
            s,
            "{:<13} {:<11} {:>6} {:>8} {:>9.4} {:>11.4e} {:>9.3} {:>7.3}",
            row.estimator.name(),
            row.seeding.name(),
            row.n,
            row.episodes,
            row.eps,
            row.rmse,
            row.rmse / ref_norm,
            row.cosine
        );
    }
    let _ = writeln!(
        s,
        "\nfitted ln rmse = a + slope ln N (the lecture: -1/2 with fixed seeds)"
    );
    for f in &report.fits {
        let _ = writeln!(
            s,
            "{:<13} {:<11} slope {:>7.3}",
            f.estimator.name(),
            f.seeding.name(),
            f.slope
        );
    }
    let claims = claims(report);
    if !claims.is_empty() {
        let _ = writeln!(s, "\nthe lecture's claims on this task:");
        for line in claims {
            let _ = writeln!(s, "  {line}");
        }
    }
    s
}

/// The lecture's claims, each with its measured numbers and whether it holds, for the
/// estimators and seedings the study ran.
pub fn claims(report: &StudyReport) -> Vec<String> {
    let verdict = |ok: bool| if ok { "holds" } else { "DOES NOT HOLD" };
    let mut out = Vec::new();
    let fixed = slope(report, Method::Central, Seeding::Fixed);
    let independent = slope(report, Method::Central, Seeding::Independent);
    if let Some(f) = fixed {
        out.push(format!(
            "central, fixed seeds: slope {f:.3} <= -0.4: {}",
            verdict(f <= -0.4)
        ));
    }
    if let (Some(f), Some(i)) = (fixed, independent) {
        out.push(format!(
            "central, independent seeds: slope {i:.3} >= fixed {f:.3} + 0.1: {}",
            verdict(i >= f + 0.1)
        ));
        let last = |seeding| series(report, Method::Central, seeding).last().copied();
        if let (Some(f), Some(i)) = (last(Seeding::Fixed), last(Seeding::Independent)) {
            let ratio = i.rmse / f.rmse;
            out.push(format!(
                "central at the largest N ({}): independent rmse / fixed rmse = {ratio:.2} >= \
                 3: {}",
                f.n,
                verdict(ratio >= 3.0)
            ));
        }
    }
    out.extend(compare::claims(report));
    for seeding in Seeding::ALL {
        if let Some(row) = series(report, Method::LrParameter, seeding).last() {
            out.push(format!(
                "lr-parameter, {seeding} seeds, N {}: cosine {:.3} >= 0.9: {}",
                row.n,
                row.cosine,
                verdict(row.cosine >= 0.9)
            ));
        }
    }
    out
}

/// A colour per estimator.
fn colour(method: Method) -> plotters::style::RGBColor {
    use plotters::style::RGBColor;
    match method {
        Method::Forward => RGBColor(31, 119, 180),
        Method::Central => RGBColor(214, 39, 40),
        Method::Regression => RGBColor(44, 160, 44),
        Method::LrAction => RGBColor(148, 103, 189),
        Method::LrParameter => RGBColor(255, 127, 14),
        Method::KohlStone => RGBColor(127, 127, 127),
        Method::Analytic => RGBColor(23, 190, 207),
    }
}

/// The (N, RMSE) points a plot can show: positive, finite errors.
fn plotted(rows: &[&StudyRow]) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| r.rmse > 0.0 && r.rmse.is_finite())
        .map(|r| (r.n as f64, r.rmse))
        .collect()
}

/// The log axes' ranges: every plotted point and the reference's error floor, padded.
fn axis_ranges(report: &StudyReport) -> ((f64, f64), (f64, f64)) {
    let all = plotted(&report.rows.iter().collect::<Vec<_>>());
    let floor = report.reference.error_floor;
    let (x_lo, x_hi) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let (y_lo, y_hi) = all
        .iter()
        .map(|p| p.1)
        .chain((floor > 0.0).then_some(floor))
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
    let x = if x_lo.is_finite() && x_hi > x_lo {
        (x_lo / 1.2, x_hi * 1.2)
    } else {
        (1.0, 10.0)
    };
    let y = if y_lo.is_finite() && y_hi > y_lo {
        (y_lo / 1.5, y_hi * 1.5)
    } else {
        (1e-3, 1.0)
    };
    (x, y)
}

/// The log-log plot of RMSE against N: one line per (estimator, seeding), the colour
/// naming the estimator and the dash the seeding (solid fixed, dashed common, dotted
/// independent), with the reference's error floor for scale.
pub fn svg(report: &StudyReport) -> Result<String, PlotError> {
    use plotters::prelude::*;
    let e = PlotError::of;
    let ((x_lo, x_hi), (y_lo, y_hi)) = axis_ranges(report);
    let floor = report.reference.error_floor;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "kestrel gradient: RMSE against the reference vs rollouts per estimate",
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), (y_lo..y_hi).log_scale())
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("N, rollouts per estimate")
            .y_desc("RMSE (scale units), best eps per N")
            .draw()
            .map_err(e)?;
        for (method, seeding) in pairs(report) {
            let pts = plotted(&series(report, method, seeding));
            let style = ShapeStyle::from(colour(method)).stroke_width(2);
            let label = format!("{method} / {seeding}");
            let legend_style = style;
            let anno = match seeding {
                Seeding::Fixed => chart
                    .draw_series(LineSeries::new(pts.clone(), style))
                    .map_err(e)?,
                Seeding::Common => chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 10, 6, style))
                    .map_err(e)?,
                Seeding::Independent => chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 3, 4, style))
                    .map_err(e)?,
            };
            anno.label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], legend_style));
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, style.filled())))
                .map_err(e)?;
        }
        if floor > 0.0 {
            chart
                .draw_series(LineSeries::new([(x_lo, floor), (x_hi, floor)], &BLACK))
                .map_err(e)?
                .label("reference error floor")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerLeft)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(out)
}
