//! One profile panel like the paper's fig 2: the granular layer filled (sand), the liquid on
//! top (blue), the faces where the bed yields shaded green below the liquid, and the free
//! surface as a black line.

use super::err;
use plotters::coord::Shift;
use plotters::prelude::*;

const SAND: RGBColor = RGBColor(214, 180, 120);
const LIQUID: RGBColor = RGBColor(70, 120, 200);
const YIELD: RGBColor = RGBColor(40, 170, 60);

/// What one profile panel draws: both layers on the cell centres `x` (uniformly spaced),
/// the yielded faces, and the window and height scale to draw them in.
pub struct Profile<'a> {
    pub caption: String,
    /// Label of the horizontal axis (`x`, or `r` on a radius).
    pub coordinate: &'a str,
    pub x: &'a [f64],
    pub h_u: &'a [f64],
    pub h_l: &'a [f64],
    /// `yielded[j]`: the face between cells `j` and `j + 1` yields.
    pub yielded: Vec<bool>,
    /// The horizontal range shown.
    pub window: (f64, f64),
    /// Top of the height axis (one scale for every panel of a figure or animation).
    pub y_top: f64,
}

/// Highest free surface `h_u + h_l` over `profiles`, with a margin: the `y_top` of panels
/// that share one height scale.
pub fn top_of<'a>(profiles: impl Iterator<Item = (&'a [f64], &'a [f64])>) -> f64 {
    profiles
        .flat_map(|(hu, hl)| hu.iter().zip(hl).map(|(a, b)| a + b))
        .fold(0.0, f64::max)
        * 1.08
}

/// Draw `p` into `area`.
pub fn draw_profile(area: &DrawingArea<BitMapBackend, Shift>, p: &Profile) -> Result<(), String> {
    let (x, hu, hl) = (p.x, p.h_u, p.h_l);
    let (x0, x1) = p.window;
    let mut chart = ChartBuilder::on(area)
        .caption(&p.caption, ("sans-serif", 16))
        .margin(6)
        .x_label_area_size(26)
        .y_label_area_size(44)
        .build_cartesian_2d(x0..x1, 0.0..p.y_top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(p.coordinate)
        .y_desc("height")
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    let idx: Vec<usize> = (0..x.len()).filter(|&j| x[j] >= x0 && x[j] <= x1).collect();
    if idx.is_empty() {
        return Ok(());
    }
    let base = |f: &dyn Fn(usize) -> f64, g: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = idx.iter().map(|&j| (x[j], f(j))).collect();
        pts.extend(idx.iter().rev().map(|&j| (x[j], g(j))));
        pts
    };
    let grains = base(&|j| hl[j], &|_| 0.0);
    let liquid = base(&|j| hl[j] + hu[j], &|j| hl[j]);
    chart
        .draw_series(std::iter::once(Polygon::new(grains, SAND.filled())))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Polygon::new(liquid, LIQUID.filled())))
        .map_err(err)?;
    // yielded band: faces j+1/2 between cells j and j+1
    let dx = if x.len() > 1 { x[1] - x[0] } else { 1.0 };
    let bands = p
        .yielded
        .iter()
        .enumerate()
        .filter(|(j, &y)| y && x[*j] >= x0 && x[*j] <= x1);
    chart
        .draw_series(bands.map(|(j, _)| {
            let xm = x[j] + 0.5 * dx;
            let top = 0.5 * (hl[j] + hl[j + 1]);
            Rectangle::new(
                [(xm - 0.5 * dx, 0.0), (xm + 0.5 * dx, top)],
                YIELD.mix(0.55).filled(),
            )
        }))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            idx.iter().map(|&j| (x[j], hl[j] + hu[j])),
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
    Ok(())
}
