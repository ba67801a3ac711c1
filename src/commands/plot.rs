//! `levee plot`: PNG plots of run files and sweep summaries, or with `--animate` a run's
//! profiles as a GIF ([`super::animate`]). This module reads the files; `crate::plot` draws.
//!
//! * [`plot_run`]: profile snapshots like the paper's fig 2 — granular layer filled (sand),
//!   liquid on top (blue), the yielded band below the liquid (`|∂H/∂x| > μ_s`) shaded green —
//!   then the time series of the levee front `x_c` (with `x_f = √(V/μ_s)` dashed), of the
//!   yielded-band length 𝓛 and of `max h_l` with the detected stage transitions.
//! * [`plot_sweep`]: the trapped fraction against `μ_s` (fig 8a) from a sweep's summary CSV,
//!   one series per shape and α; a point run on several grids (`[sweep] dx`) is drawn as its
//!   Richardson estimate with its error bar, as in the sweep's `richardson.csv`.

use super::run_view::{series, RunView};
use crate::analysis::stages;
use crate::output::RunFile;
use crate::plot::profile::top_of;
use crate::plot::run_figure::draw_run_figure;
use crate::plot::time_series::TimeSeries;
use crate::plot::trapped_fraction::draw_trapped_fraction;
pub use crate::plot::trapped_fraction::SweepSeries;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// HDF5 file written by `levee run`, or a sweep's summary.csv.
    file: PathBuf,
    /// Snapshot times (nearest output times are used). Default: 0, 0.1, 50, 1000, 1e5.
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    times: Vec<f64>,
    /// Output PNG (default: FILE with extension .png).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Instead of the PNG, write an animated GIF of the profiles over every saved time.
    #[arg(long, value_name = "OUT.gif", conflicts_with_all = ["times", "output"])]
    animate: Option<PathBuf>,
    /// No progress bar (with --animate).
    #[arg(short, long)]
    quiet: bool,
}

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
        snaps.push(RunFile::trajectory_row(file, i).map_err(|e| e.to_string())?);
    }
    let y_top = top_of(snaps.iter().map(|(_, hu, hl)| (&hu[..], &hl[..])));
    let profiles: Vec<_> = snaps
        .iter()
        .enumerate()
        .map(|(k, (t, hu, hl))| view.profile(view.caption(*t, k == 0), (hu, hl), y_top))
        .collect();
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
    let (front, band, depth) = (
        view.log_series("x_c"),
        view.log_series("yielded_length"),
        view.log_series("max_h_l"),
    );
    let time_series = [
        TimeSeries {
            caption: "levee front x_c (x_f dashed)",
            y_desc: "x_c",
            points: &front,
            level: x_f,
            marks: &[],
        },
        TimeSeries {
            caption: "yielded band length L",
            y_desc: "L",
            points: &band,
            level: None,
            marks: &[],
        },
        TimeSeries {
            caption: "max h_l (stage transitions dotted)",
            y_desc: "max h_l",
            points: &depth,
            level: None,
            marks: &marks,
        },
    ];
    draw_run_figure(out, &profiles, &time_series)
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

/// Plot a sweep summary CSV as fig 8a: trapped fraction (%) against μ_s, with each point's
/// error bar where it has one.
pub fn plot_sweep(summary: &Path, out: &Path) -> Result<(), String> {
    let text =
        std::fs::read_to_string(summary).map_err(|e| format!("{}: {e}", summary.display()))?;
    draw_trapped_fraction(&sweep_series(&text)?, out)
}

/// `levee plot FILE [--times ...] [-o out.png] [--animate out.gif]`: a run file or a sweep's
/// summary CSV; with `--animate`, the run's profiles over every saved time as a GIF instead.
/// Exit code 2 if the file cannot be plotted.
pub fn cli(a: Args) -> ExitCode {
    let file = a.file.as_path();
    let is_csv = file.extension().is_some_and(|e| e == "csv");
    let (out, r) = match a.animate {
        Some(_) if is_csv => (
            file.to_path_buf(),
            Err("--animate needs a run file (.h5), not a sweep summary".to_string()),
        ),
        Some(gif) => {
            let r = super::animate::animate_run(file, &gif, a.quiet).map(|_| ());
            (gif, r)
        }
        None => {
            let out = a.output.unwrap_or_else(|| file.with_extension("png"));
            let r = if is_csv {
                plot_sweep(file, &out)
            } else {
                plot_run(file, &a.times, &out)
            };
            (out, r)
        }
    };
    match r {
        Ok(()) => {
            eprintln!("wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee plot: {e}");
            ExitCode::from(2)
        }
    }
}
