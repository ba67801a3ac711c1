//! A run file opened for plotting, and its profile panel (grains, liquid, yielded band),
//! and the drawing helpers shared by the static plot ([`super::plot::plot_run`]) and the
//! animation.

use crate::analysis::diagnostics::{yielded_faces, DiagnosticParams};
use crate::model::grid::{Geometry, Grid};
use crate::output::RunFile;
use crate::scene::Scene;
use crate::validation::plots::font;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const SAND: RGBColor = RGBColor(214, 180, 120);
const LIQUID: RGBColor = RGBColor(70, 120, 200);
const YIELD: RGBColor = RGBColor(40, 170, 60);

pub(super) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A diagnostic's series from a run file.
pub(super) fn series<'a>(run: &'a RunFile, name: &str) -> Option<&'a [f64]> {
    run.diagnostics
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_slice())
}

/// Deposit volume of a run: `mass_u(0) - film * width` (the `x_f` diagnostic gives it too).
pub(super) fn initial_volume(run: &RunFile, grid: &Grid) -> f64 {
    let scene = Scene::from_toml_str(&run.scene_toml, &[]).unwrap_or_default();
    let film_volume = grid.integrate(&vec![scene.regularisation.film; grid.cells()]);
    series(run, "mass_u")
        .and_then(|v| v.first().copied())
        .map(|m| m - film_volume)
        .filter(|v| *v > 0.0)
        .unwrap_or(1.0)
}

pub(super) fn fmt_t(t: f64) -> String {
    if t == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&t.abs()) {
        format!("{}", (t * 1e4).round() / 1e4)
    } else {
        format!("{t:.3e}")
    }
}

/// A run file opened for plotting: its scene and grid, the yield test's parameters and the
/// x window where anything happened (shared by [`plot_run`] and the animation).
pub(crate) struct RunView {
    pub(crate) run: RunFile,
    pub(crate) scene: Scene,
    grid: Grid,
    params: DiagnosticParams,
    window: (f64, f64),
}

impl RunView {
    /// Open `file`; needs its trajectory (`output.trajectory = true`).
    pub(crate) fn open(file: &Path) -> Result<RunView, String> {
        font()?;
        let run = RunFile::open(file).map_err(err)?;
        if !run.has_trajectory {
            return Err(format!(
                "{}: no trajectory stored (output.trajectory = false): nothing to plot",
                file.display()
            ));
        }
        let scene = Scene::from_toml_str(&run.scene_toml, &[])
            .map_err(|e| format!("{}: stored scene: {e}", file.display()))?;
        let grid = Grid::of(scene.domain.geometry, scene.domain.half_width, run.x.len());
        let volume = initial_volume(&run, &grid);
        let params = DiagnosticParams {
            centre: scene.deposit.centre,
            film: scene.regularisation.film,
            deposit_volume: volume,
            mu_s: scene.physics.mu_s,
            bed: scene.bed.thickness,
        };
        // x window: where anything happened, with a margin
        let reach = ["liquid_extent", "x_c"]
            .iter()
            .filter_map(|n| series(&run, n))
            .flat_map(|v| v.iter().copied())
            .filter(|v| v.is_finite())
            .fold(scene.deposit.half_width, f64::max);
        let half = (reach * 1.15 + 0.3).min(scene.domain.half_width);
        let window = match grid.geometry {
            Geometry::Planar => (scene.deposit.centre - half, scene.deposit.centre + half),
            Geometry::Axisymmetric => (0.0, half),
        };
        Ok(RunView {
            run,
            scene,
            grid,
            params,
            window,
        })
    }

    /// `name  t = …` (the scene's name only if `with_name`), with seconds in dimensional mode.
    pub(crate) fn caption(&self, t: f64, with_name: bool) -> String {
        format!(
            "{}  t = {}{}",
            if with_name {
                self.scene.name.as_str()
            } else {
                ""
            },
            fmt_t(t),
            self.scene
                .physical
                .as_ref()
                .map(|p| format!(" ({} s)", fmt_t(t * p.derive().t_g)))
                .unwrap_or_default()
        )
    }

    /// One profile panel: grains, liquid and the yielded band, heights up to `y_top`.
    pub(crate) fn draw_profile(
        &self,
        area: &DrawingArea<BitMapBackend, Shift>,
        caption: &str,
        (hu, hl): (&[f64], &[f64]),
        y_top: f64,
    ) -> Result<(), String> {
        let yielded = yielded_faces(&self.grid, hu, hl, &self.params);
        draw_profile(
            area,
            caption,
            self.grid.geometry.coordinate(),
            &self.run.x,
            hu,
            hl,
            &yielded,
            self.window,
            y_top,
        )
    }

    /// A diagnostic against `log10 t` (the rows with t > 0 and a finite value).
    pub(crate) fn log_series(&self, name: &str) -> Vec<(f64, f64)> {
        let Some(v) = series(&self.run, name) else {
            return Vec::new();
        };
        self.run
            .times
            .iter()
            .zip(v)
            .filter(|(&t, y)| t > 0.0 && y.is_finite())
            .map(|(&t, &y)| (t.log10(), y))
            .collect()
    }
}

/// Highest free surface `h_u + h_l` over `profiles`, with a margin.
pub(crate) fn top_of<'a>(profiles: impl Iterator<Item = (&'a [f64], &'a [f64])>) -> f64 {
    profiles
        .flat_map(|(hu, hl)| hu.iter().zip(hl).map(|(a, b)| a + b))
        .fold(0.0, f64::max)
        * 1.08
}

#[allow(clippy::too_many_arguments)]
fn draw_profile(
    area: &DrawingArea<BitMapBackend, Shift>,
    caption: &str,
    coord: &str,
    x: &[f64],
    hu: &[f64],
    hl: &[f64],
    yielded: &[bool],
    (x0, x1): (f64, f64),
    y_top: f64,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(6)
        .x_label_area_size(26)
        .y_label_area_size(44)
        .build_cartesian_2d(x0..x1, 0.0..y_top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(coord)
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
    let bands = yielded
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

pub(super) fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

pub(super) fn padded((lo, hi): (f64, f64)) -> std::ops::Range<f64> {
    let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1.0));
    (lo - pad)..(hi + pad)
}

/// A time series against `log10 t`, with an optional dashed level `hline` and dashed
/// vertical lines at `vlines`.
pub(super) fn draw_series(
    area: &DrawingArea<BitMapBackend, Shift>,
    caption: &str,
    y_desc: &str,
    pts: &[(f64, f64)],
    hline: Option<f64>,
    vlines: &[f64],
) -> Result<(), String> {
    let xr = finite_range(pts.iter().map(|p| p.0)).unwrap_or((-2.0, 5.0));
    let yr = finite_range(pts.iter().map(|p| p.1).chain(hline)).unwrap_or((0.0, 1.0));
    let (y_lo, y_hi) = (yr.0, yr.1);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(xr.0..xr.1.max(xr.0 + 1e-9), padded((y_lo, y_hi)))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("log10 t")
        .y_desc(y_desc)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    let y_span = padded((y_lo, y_hi));
    for &v in vlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(v, y_span.start), (v, y_span.end)],
                3,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(err)?;
    }
    if let Some(h) = hline {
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
