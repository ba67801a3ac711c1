//! A quantity against `log10 t` in one panel, with an optional dashed level and dashed
//! vertical marks (stage transitions, an animation's current frame).

use super::{err, finite_range, padded};
use plotters::coord::Shift;
use plotters::prelude::*;

/// What one time-series panel draws.
pub struct TimeSeries<'a> {
    pub caption: &'a str,
    /// Label of the vertical axis.
    pub y_desc: &'a str,
    /// `(log10 t, value)`.
    pub points: &'a [(f64, f64)],
    /// A level drawn dashed red across the panel (e.g. the front's limit `x_f`).
    pub level: Option<f64>,
    /// `log10 t` of dashed grey vertical lines.
    pub marks: &'a [f64],
}

/// Draw `s` into `area`.
pub fn draw_time_series(
    area: &DrawingArea<BitMapBackend, Shift>,
    s: &TimeSeries,
) -> Result<(), String> {
    let pts = s.points;
    let xr = finite_range(pts.iter().map(|p| p.0)).unwrap_or((-2.0, 5.0));
    let yr = finite_range(pts.iter().map(|p| p.1).chain(s.level)).unwrap_or((0.0, 1.0));
    let (y_lo, y_hi) = (yr.0, yr.1);
    let mut chart = ChartBuilder::on(area)
        .caption(s.caption, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(xr.0..xr.1.max(xr.0 + 1e-9), padded((y_lo, y_hi)))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("log10 t")
        .y_desc(s.y_desc)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    let y_span = padded((y_lo, y_hi));
    for &v in s.marks {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(v, y_span.start), (v, y_span.end)],
                3,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(err)?;
    }
    if let Some(h) = s.level {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(xr.0, h), (xr.1, h)],
                6,
                4,
                RED.stroke_width(2),
            ))
            .map_err(err)?;
    }
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(2)))
        .map_err(err)?;
    Ok(())
}
