//! The trapped fraction against `μ_s` (the paper's fig 8a): one series per deposit shape and
//! α, crosses for the first α and circles for the others.
//!
//! Where the points carry error bars (a Richardson estimate over several grids), each is
//! drawn on its point, and again in a panel below at a scale where it can be read: at
//! converged grids a bar is a few tenths of a percentage point, smaller than a marker on the
//! 0–100 % axis. In that panel every bar is centred on zero (its point's estimate), the
//! series side by side at each `μ_s` in the order of the legend.

use super::{err, finite_range, font, padded};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

/// One series of the chart.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSeries {
    pub shape: String,
    pub alpha: f64,
    /// `(mu_s, trapped fraction, error bar)`, sorted by `mu_s`: the Richardson estimate and
    /// its error bar where the point was run on several grids, else the value on its grid.
    pub points: Vec<(f64, f64, Option<f64>)>,
}

/// Chart width, and heights of the fraction panel and of the error-bar panel, in pixels.
const WIDTH: u32 = 800;
const FRACTION_H: u32 = 560;
const ERROR_H: u32 = 240;

fn color(shape: &str) -> RGBColor {
    match shape {
        "triangle" => RED,
        "quartic" => BLUE,
        _ => GREEN,
    }
}

/// The point's error bar, if it has a finite one (and a finite value).
fn bar(&(_, f, e): &(f64, f64, Option<f64>)) -> Option<f64> {
    e.filter(|e| e.is_finite() && f.is_finite())
}

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A vertical bar from `lo` to `hi` at `x`, with caps `cap` wide on each side.
fn draw_bar(
    chart: &mut Chart,
    (x, lo, hi): (f64, f64, f64),
    cap: f64,
    style: ShapeStyle,
) -> Result<(), String> {
    let lines = [
        vec![(x, lo), (x, hi)],
        vec![(x - cap, lo), (x + cap, lo)],
        vec![(x - cap, hi), (x + cap, hi)],
    ];
    chart
        .draw_series(lines.map(|p| PathElement::new(p, style)))
        .map_err(err)?;
    Ok(())
}

/// Draw `series` into the PNG `out` (trapped fractions in `[0, 1]`, drawn in %).
pub fn draw_trapped_fraction(series: &[SweepSeries], out: &Path) -> Result<(), String> {
    font()?;
    let mu = finite_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)))
        .unwrap_or((0.0, 0.4));
    let x_range = padded(mu);
    let largest_bar = series
        .iter()
        .flat_map(|s| s.points.iter().filter_map(bar))
        .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))));
    let height = FRACTION_H + largest_bar.map_or(0, |_| ERROR_H);
    let root = BitMapBackend::new(out, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, bottom) = root.split_vertically(FRACTION_H);
    let mut chart = ChartBuilder::on(&top)
        .caption("trapped fraction at late time (fig 8a)", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(x_range.clone(), 0.0..105.0)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("mu_s")
        .y_desc("trapped fraction (%)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let first_alpha = series.iter().map(|s| s.alpha).fold(f64::INFINITY, f64::min);
    // caps scale with the plotted mu_s range (one point would otherwise span the axis)
    let cap = 0.01 * (x_range.end - x_range.start);
    for s in series {
        let color = color(&s.shape);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(m, f, _)| (m, 100.0 * f))
            .filter(|p| p.1.is_finite())
            .collect();
        let label = format!(
            "{}, alpha = {} ({})",
            s.shape,
            s.alpha,
            if s.alpha == first_alpha {
                "crosses"
            } else {
                "circles"
            }
        );
        chart
            .draw_series(LineSeries::new(pts.clone(), color.mix(0.4).stroke_width(1)))
            .map_err(err)?;
        if s.alpha == first_alpha {
            chart
                .draw_series(pts.iter().map(|&p| Cross::new(p, 6, color.stroke_width(2))))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| Cross::new((x + 10, y), 6, color.stroke_width(2)));
        } else {
            chart
                .draw_series(
                    pts.iter()
                        .map(|&p| Circle::new(p, 6, color.stroke_width(2))),
                )
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 6, color.stroke_width(2)));
        }
        // on top of the marker, so that a bar longer than the marker shows
        for p in &s.points {
            if let Some(e) = bar(p) {
                let (m, f) = (p.0, 100.0 * p.1);
                draw_bar(
                    &mut chart,
                    (m, f - 100.0 * e, f + 100.0 * e),
                    cap,
                    color.stroke_width(2),
                )?;
            }
        }
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    if let Some(largest) = largest_bar {
        draw_error_bars(&bottom, series, x_range, 100.0 * largest)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// The error-bar panel: each point's bar (in percentage points) centred on zero, the series
/// side by side at each `μ_s`.
fn draw_error_bars(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    series: &[SweepSeries],
    x_range: std::ops::Range<f64>,
    largest: f64,
) -> Result<(), String> {
    let y = 1.15 * largest.max(1e-9);
    let mut chart = ChartBuilder::on(area)
        .caption(
            "error bar of each point above (GCI), centred on its estimate; series in legend order",
            ("sans-serif", 14),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(x_range.clone(), -y..y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("mu_s")
        .y_desc("error bar (% points)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let span = x_range.end - x_range.start;
    let (step, cap) = (0.012 * span, 0.004 * span);
    let first_alpha = series.iter().map(|s| s.alpha).fold(f64::INFINITY, f64::min);
    let mid = (series.len() as f64 - 1.0) / 2.0;
    for (k, s) in series.iter().enumerate() {
        let color = color(&s.shape);
        let shift = (k as f64 - mid) * step;
        for p in &s.points {
            let Some(e) = bar(p) else { continue };
            let (m, e) = (p.0 + shift, 100.0 * e);
            draw_bar(&mut chart, (m, -e, e), cap, color.stroke_width(2))?;
            if s.alpha == first_alpha {
                chart
                    .draw_series(std::iter::once(Cross::new(
                        (m, 0.0),
                        3,
                        color.stroke_width(1),
                    )))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (m, 0.0),
                        3,
                        color.stroke_width(1),
                    )))
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Width and height from a PNG's header.
    fn size(png: &[u8]) -> (u32, u32) {
        let be = |i: usize| u32::from_be_bytes([png[i], png[i + 1], png[i + 2], png[i + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn error_bars_get_their_own_panel() {
        let dir = std::env::temp_dir();
        let with = |e: Option<f64>| SweepSeries {
            shape: "triangle".into(),
            alpha: 1.0,
            points: vec![(0.1, 0.8, e), (0.2, 0.6, e)],
        };
        let draw = |s: SweepSeries, name: &str| {
            let path = dir.join(format!("levee-{name}-{}.png", std::process::id()));
            draw_trapped_fraction(&[s], &path).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            let _ = std::fs::remove_file(&path);
            size(&bytes)
        };
        assert_eq!(draw(with(None), "plain"), (WIDTH, FRACTION_H));
        assert_eq!(
            draw(with(Some(0.004)), "bars"),
            (WIDTH, FRACTION_H + ERROR_H)
        );
        // a non-finite bar is no bar
        assert_eq!(draw(with(Some(f64::NAN)), "nan"), (WIDTH, FRACTION_H));
    }
}
