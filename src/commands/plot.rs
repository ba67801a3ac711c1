//! PNG plots of run files and sweep summaries (plotters, bitmap backend, pure Rust).
//!
//! * [`plot_run`]: profile snapshots like the paper's fig 2 — granular layer filled (sand),
//!   liquid on top (blue), the yielded band below the liquid (`|∂H/∂x| > μ_s`) shaded green —
//!   then the time series of the levee front `x_c` (with `x_f = √(V/μ_s)` dashed), of the
//!   yielded-band length 𝓛 and of `max h_l` with the detected stage transitions.
//! * [`plot_sweep`]: the trapped fraction against `μ_s` (fig 8a) from a sweep's summary CSV,
//!   one series per shape and α (crosses for the first α, circles for the others).
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (`data/fonts/`), so no
//! system font or library is needed. Time axes show `log10 t`.

use super::run_view::{draw_series, err, finite_range, padded, series, top_of, RunView};
use crate::analysis::stages;
use crate::output::RunFile;
use crate::validation::plots::font;
use plotters::prelude::*;
use std::path::Path;

/// Snapshot times used when none are given: those of the paper's fig 2.
pub const DEFAULT_TIMES: [f64; 5] = [0.0, 0.1, 50.0, 1000.0, 100000.0];

/// Index of the output row closest to `t` (in log time for `t > 0`).
fn nearest_row(times: &[f64], t: f64) -> usize {
    let key = |v: f64| {
        if t > 0.0 && v > 0.0 {
            (v / t).ln().abs()
        } else {
            (v - t).abs()
        }
    };
    (0..times.len())
        .min_by(|&a, &b| key(times[a]).total_cmp(&key(times[b])))
        .unwrap_or(0)
}

/// Plot a run file: profile snapshots at (the output times nearest to) `times` and the
/// time series. Needs the trajectory (`output.trajectory = true`).
pub fn plot_run(file: &Path, times: &[f64], out: &Path) -> Result<(), String> {
    let view = RunView::open(file)?;
    let run = &view.run;
    let t_last = run.times.last().copied().unwrap_or(0.0);
    let wanted: Vec<f64> = if times.is_empty() {
        DEFAULT_TIMES
            .iter()
            .copied()
            .filter(|&t| t <= t_last * 1.0001)
            .collect()
    } else {
        times.to_vec()
    };
    let mut rows: Vec<usize> = wanted.iter().map(|&t| nearest_row(&run.times, t)).collect();
    rows.dedup();
    let mut snaps = Vec::new();
    for &i in &rows {
        snaps.push(RunFile::trajectory_row(file, i).map_err(err)?);
    }
    let y_top = top_of(snaps.iter().map(|(_, hu, hl)| (&hu[..], &hl[..])));

    let (w, panel_h, series_h) = (1200u32, 210u32, 330u32);
    let height = panel_h * snaps.len() as u32 + series_h;
    let root = BitMapBackend::new(out, (w, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, bottom) = root.split_vertically(panel_h * snaps.len() as u32);
    let panels = top.split_evenly((snaps.len().max(1), 1));
    for (k, ((t, hu, hl), area)) in snaps.iter().zip(&panels).enumerate() {
        view.draw_profile(area, &view.caption(*t, k == 0), (hu, hl), y_top)?;
    }
    let cols = bottom.split_evenly((1, 3));
    let x_f = series(run, "x_f")
        .and_then(|v| v.first().copied())
        .filter(|v| v.is_finite());
    let st = series(run, "max_h_l")
        .map(|m| stages::detect(&run.times, m))
        .unwrap_or_default();
    let marks: Vec<f64> = [st.t_12, st.t_23, st.t_34]
        .iter()
        .flatten()
        .map(|t| t.log10())
        .collect();
    draw_series(
        &cols[0],
        "levee front x_c (x_f dashed)",
        "x_c",
        &view.log_series("x_c"),
        x_f,
        &[],
    )?;
    draw_series(
        &cols[1],
        "yielded band length L",
        "L",
        &view.log_series("yielded_length"),
        None,
        &[],
    )?;
    draw_series(
        &cols[2],
        "max h_l (stage transitions dotted)",
        "max h_l",
        &view.log_series("max_h_l"),
        None,
        &marks,
    )?;
    root.present().map_err(err)?;
    Ok(())
}

/// One series of the fig-8a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSeries {
    pub shape: String,
    pub alpha: f64,
    /// `(mu_s, trapped fraction, error bar)`, sorted by `mu_s`: the Richardson estimate and
    /// its error bar where the point was run on several grids, else the value on its grid.
    pub points: Vec<(f64, f64, Option<f64>)>,
}

/// Group a summary CSV's rows into series by shape and α (column `trapped_fraction`; with a
/// `dx` column, the runs of one point on several grids become one Richardson estimate).
pub fn sweep_series(csv: &str) -> Result<Vec<SweepSeries>, String> {
    let (header, rows) = crate::commands::sweep::read_csv(csv);
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("summary has no column {name:?}"))
    };
    let (c_shape, c_alpha, c_mu, c_tf) = (
        col("shape")?,
        col("alpha")?,
        col("mu_s")?,
        col("trapped_fraction")?,
    );
    let c_dx = col("dx").ok();
    // (shape, alpha, mu_s) → [(dx, trapped fraction)]
    type Group = (String, f64, f64, Vec<(f64, f64)>);
    let mut groups: Vec<Group> = Vec::new();
    for r in rows {
        let get = |c: usize| r.get(c).cloned().unwrap_or_default();
        let num = |c: usize| get(c).parse::<f64>().unwrap_or(f64::NAN);
        let (shape, alpha, mu) = (get(c_shape), num(c_alpha), num(c_mu));
        let p = (c_dx.map_or(f64::NAN, num), num(c_tf));
        match groups
            .iter_mut()
            .find(|g| g.0 == shape && g.1 == alpha && g.2 == mu)
        {
            Some(g) => g.3.push(p),
            None => groups.push((shape, alpha, mu, vec![p])),
        }
    }
    let mut out: Vec<SweepSeries> = Vec::new();
    for (shape, alpha, mu, grids) in groups {
        let p = match crate::analysis::richardson::estimate(&grids) {
            Some(e) => (mu, e.value, Some(e.error)),
            // one grid (or no dx column): the finest value as it is
            None => {
                let finest = grids
                    .iter()
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .map_or(f64::NAN, |g| g.1);
                (mu, finest, None)
            }
        };
        match out
            .iter_mut()
            .find(|s| s.shape == shape && s.alpha == alpha)
        {
            Some(s) => s.points.push(p),
            None => out.push(SweepSeries {
                shape,
                alpha,
                points: vec![p],
            }),
        }
    }
    for s in &mut out {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Ok(out)
}

/// Plot a sweep summary CSV as fig 8a: trapped fraction (%) against μ_s.
pub fn plot_sweep(summary: &Path, out: &Path) -> Result<(), String> {
    font()?;
    let text =
        std::fs::read_to_string(summary).map_err(|e| format!("{}: {e}", summary.display()))?;
    let series = sweep_series(&text)?;
    let mu = finite_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)))
        .unwrap_or((0.0, 0.4));
    let x_range = padded(mu);
    let root = BitMapBackend::new(out, (800, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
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
    for s in &series {
        let color = match s.shape.as_str() {
            "triangle" => RED,
            "quartic" => BLUE,
            _ => GREEN,
        };
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(m, f, _)| (m, 100.0 * f))
            .filter(|p| p.1.is_finite())
            .collect();
        // Richardson error bars, where the point was run on several grids: a vertical bar
        // with caps (plotters' ErrorBar needs a feature this build does not enable)
        let cap = 0.01 * (x_range.end - x_range.start);
        for &(m, f, e) in &s.points {
            let Some(e) = e.filter(|e| e.is_finite() && f.is_finite()) else {
                continue;
            };
            let (lo, hi) = (100.0 * (f - e), 100.0 * (f + e));
            let bar = [
                vec![(m, lo), (m, hi)],
                vec![(m - cap, lo), (m + cap, lo)],
                vec![(m - cap, hi), (m + cap, hi)],
            ];
            chart
                .draw_series(bar.map(|p| PathElement::new(p, color.stroke_width(1))))
                .map_err(err)?;
        }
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
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// `levee plot FILE [--times ...] [-o out.png] [--animate out.gif]`: a run file or a sweep's
/// summary CSV; with `--animate`, the run's profiles over every saved time as a GIF instead.
pub fn cli(
    file: &Path,
    times: &[f64],
    output: Option<std::path::PathBuf>,
    animate: Option<std::path::PathBuf>,
    quiet: bool,
) -> std::process::ExitCode {
    let is_csv = file.extension().is_some_and(|e| e == "csv");
    let (out, r) = match animate {
        Some(_) if is_csv => (
            file.to_path_buf(),
            Err("--animate needs a run file (.h5), not a sweep summary".to_string()),
        ),
        Some(gif) => {
            let r = super::animate::animate_run(file, &gif, quiet).map(|_| ());
            (gif, r)
        }
        None => {
            let out = output.unwrap_or_else(|| file.with_extension("png"));
            let r = if is_csv {
                plot_sweep(file, &out)
            } else {
                plot_run(file, times, &out)
            };
            (out, r)
        }
    };
    match r {
        Ok(()) => {
            eprintln!("wrote {}", out.display());
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee plot: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
