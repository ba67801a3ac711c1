//! The summary of a sweep: one row per member read back from its file, `summary.csv`, and per
//! parameter point the Richardson estimate over the grids (`richardson.csv`), each written
//! whole (temporary file and rename) so that a reader never sees half of one.

use crate::analysis::diagnostics::DIAGNOSTICS;
use crate::analysis::stages;
use crate::output::RunFile;
use crate::scene::{Scene, Shape};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of the summary table.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    pub member: String,
    pub mu_s: f64,
    pub alpha: f64,
    pub shape: String,
    /// Grid spacing.
    pub dx: f64,
    pub status: String,
    /// Last output time.
    pub t: f64,
    /// The diagnostics at the last output time, in the order of [`DIAGNOSTICS`].
    pub last: Vec<f64>,
    /// Stage transitions `t_12, t_23, t_34` (NaN if not reached).
    pub stages: [f64; 3],
    pub file: PathBuf,
}

/// Read a member's summary row from its run file.
pub fn summary_row(path: &Path) -> Result<SummaryRow, String> {
    let run = RunFile::open(path).map_err(|e| e.to_string())?;
    let scene = Scene::from_stored(&run.scene_toml, &[])
        .map_err(|e| format!("{}: stored scene: {e}", path.display()))?;
    let col = |name: &str| {
        run.diagnostics
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    };
    let last: Vec<f64> = DIAGNOSTICS
        .iter()
        .map(|(n, _, _)| col(n).and_then(|v| v.last().copied()).unwrap_or(f64::NAN))
        .collect();
    let st = col("max_h_l")
        .map(|m| stages::detect(&run.times, m))
        .unwrap_or_default();
    let named = st.named();
    Ok(SummaryRow {
        member: scene.name.clone(),
        mu_s: scene.physics.mu_s,
        alpha: scene.physics.alpha,
        shape: shape_name(scene.deposit.shape).to_string(),
        dx: scene.dx(),
        status: run.status.clone(),
        t: run.times.last().copied().unwrap_or(f64::NAN),
        last,
        stages: [named[0].1, named[1].1, named[2].1],
        file: path.to_path_buf(),
    })
}

/// The summary table as CSV: member, parameters, status, last time, every diagnostic at the
/// last time, stage transitions, file.
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut out = String::from("member,shape,mu_s,alpha,dx,status,t");
    for (n, _, _) in DIAGNOSTICS.iter() {
        out.push(',');
        out.push_str(n);
    }
    out.push_str(",t_12,t_23,t_34,file\n");
    for r in rows {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{}",
            r.member,
            r.shape,
            r.mu_s,
            r.alpha,
            r.dx,
            r.status.replace(',', ";"),
            r.t
        );
        for v in r.last.iter().chain(&r.stages) {
            let _ = write!(out, ",{v}");
        }
        let _ = writeln!(out, ",{}", r.file.display());
    }
    out
}

/// The Richardson estimate of the trapped fraction at one parameter point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointEstimate {
    pub shape: String,
    pub alpha: f64,
    pub mu_s: f64,
    /// `(dx, trapped fraction)` of the point's completed runs, coarsest first.
    pub grids: Vec<(f64, f64)>,
    pub estimate: crate::analysis::richardson::Estimate,
}

/// Group summary rows by parameter point (shape, α, μ_s) and extrapolate the trapped fraction
/// over the grids of each point that has completed runs on two or more.
pub fn point_estimates(rows: &[SummaryRow]) -> Vec<PointEstimate> {
    let tf = DIAGNOSTICS
        .iter()
        .position(|(n, _, _)| *n == "trapped_fraction")
        .expect("trapped_fraction is a diagnostic");
    let mut out: Vec<PointEstimate> = Vec::new();
    for r in rows.iter().filter(|r| r.status == "complete") {
        let key = |p: &PointEstimate| p.shape == r.shape && p.alpha == r.alpha && p.mu_s == r.mu_s;
        let point = (r.dx, r.last[tf]);
        match out.iter_mut().find(|p| key(p)) {
            Some(p) => p.grids.push(point),
            None => out.push(PointEstimate {
                shape: r.shape.clone(),
                alpha: r.alpha,
                mu_s: r.mu_s,
                grids: vec![point],
                estimate: crate::analysis::richardson::Estimate {
                    value: f64::NAN,
                    error: f64::NAN,
                    order: None,
                    finest: f64::NAN,
                },
            }),
        }
    }
    out.retain_mut(|p| {
        p.grids.sort_by(|a, b| b.0.total_cmp(&a.0));
        match crate::analysis::richardson::estimate(&p.grids) {
            Some(e) => {
                p.estimate = e;
                true
            }
            None => false,
        }
    });
    out
}

/// The estimates as CSV (`richardson.csv`).
pub fn estimates_csv(points: &[PointEstimate]) -> String {
    let mut out = String::from(
        "shape,mu_s,alpha,grids,dx,trapped_fraction,trapped_fraction_finest,order,\
         richardson_estimate,error_bar\n",
    );
    for p in points {
        let join = |f: &dyn Fn(&(f64, f64)) -> f64| {
            p.grids
                .iter()
                .map(|g| f(g).to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        let e = &p.estimate;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            p.shape,
            p.mu_s,
            p.alpha,
            p.grids.len(),
            join(&|g| g.0),
            join(&|g| g.1),
            e.finest,
            e.order.map_or("assumed 1".to_string(), |o| o.to_string()),
            e.value,
            e.error
        );
    }
    out
}

/// Write `summary.csv` and, where some point has several grids, `richardson.csv` into `dir`,
/// each whole or not at all ([`write_atomically`]): sweeps sharing the directory write the
/// same tables, in either order.
pub(super) fn write_summary(dir: &Path, rows: &[SummaryRow]) -> Result<PathBuf, String> {
    let summary = dir.join("summary.csv");
    write_atomically(&summary, &summary_csv(rows))?;
    let points = point_estimates(rows);
    let path = dir.join(RICHARDSON_FILE);
    if points.is_empty() {
        // no stale table from an earlier sweep into the same directory
        let _ = std::fs::remove_file(&path);
    } else {
        write_atomically(&path, &estimates_csv(&points))?;
    }
    Ok(summary)
}

/// Write `text` to a temporary file beside `path`, then rename it over `path`: a reader (or
/// a second sweep writing the same table) sees the old file or the new one, never a mix.
fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("{}: {e}", path.display())
        })
}

/// The Richardson table next to `summary.csv`.
pub const RICHARDSON_FILE: &str = "richardson.csv";

/// Parse a summary CSV back into `(header, rows of fields)`.
pub fn read_csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .map(|l| l.split(',').map(str::to_string).collect())
        .unwrap_or_default();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

/// A deposit shape as it appears in member names and the summary.
pub(super) fn shape_name(s: Shape) -> &'static str {
    match s {
        Shape::Triangle => "triangle",
        Shape::Quartic => "quartic",
        Shape::Parabola => "parabola",
    }
}
