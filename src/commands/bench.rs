//! `levee bench`: whole runs at several grid sizes — wall time (median of repeats), steps,
//! LU count, Newton iterations, rejected steps, time split by phase, peak memory — as a table,
//! a CSV and a log–log scaling plot with the fitted exponent.
//!
//! Each run is a child process (`levee bench-one`), so its peak resident memory (`VmHWM`) is
//! its own.

use crate::plot::{render, Plot};
use crate::run::Setup;
use crate::scene::Scene;
use levee_solvers::{NullObserver, Statistics};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// One measured run.
#[derive(Debug, Clone, Default)]
pub struct BenchRow {
    pub cells: usize,
    pub unknowns: usize,
    pub wall: f64,
    pub stats: Statistics,
    pub peak_mb: f64,
    pub status: String,
}

/// CSV header of [`BenchRow::csv`].
pub const CSV_HEADER: &str = "cells,unknowns,wall_s,steps,rejected,newton_iterations,newton_failures,lu,jacobians,rhs,rhs_s,jacobian_s,lu_s,solve_s,peak_mb,status";

impl BenchRow {
    pub fn csv(&self) -> String {
        let s = &self.stats;
        format!(
            "{},{},{:.4},{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.1},{}",
            self.cells,
            self.unknowns,
            self.wall,
            s.steps,
            s.error_test_failures,
            s.newton_iterations,
            s.newton_failures,
            s.lu_factorisations,
            s.jacobian_evaluations,
            s.rhs_evaluations,
            s.rhs_seconds,
            s.jacobian_seconds,
            s.lu_seconds,
            s.solve_seconds,
            self.peak_mb,
            self.status
        )
    }

    fn parse(line: &str) -> Option<BenchRow> {
        let f: Vec<&str> = line.trim().split(',').collect();
        if f.len() != 16 {
            return None;
        }
        let u = |i: usize| f[i].parse::<u64>().ok();
        let x = |i: usize| f[i].parse::<f64>().ok();
        Some(BenchRow {
            cells: f[0].parse().ok()?,
            unknowns: f[1].parse().ok()?,
            wall: x(2)?,
            stats: Statistics {
                steps: u(3)?,
                error_test_failures: u(4)?,
                newton_iterations: u(5)?,
                newton_failures: u(6)?,
                lu_factorisations: u(7)?,
                jacobian_evaluations: u(8)?,
                rhs_evaluations: u(9)?,
                rhs_seconds: x(10)?,
                jacobian_seconds: x(11)?,
                lu_seconds: x(12)?,
                solve_seconds: x(13)?,
                wall_seconds: x(2)?,
                output_seconds: 0.0,
                ..Statistics::default()
            },
            peak_mb: x(14)?,
            status: f[15].to_string(),
        })
    }
}

/// Peak resident set size of this process in MB (Linux `VmHWM`; 0 elsewhere).
pub fn peak_memory_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// Run one scene in this process (no output file) and return its row.
pub fn bench_one(scene: &Scene) -> Result<BenchRow, String> {
    let setup = Setup::new(scene).map_err(|e| e.to_string())?;
    let out = setup.integrate(scene, &[], &mut NullObserver);
    Ok(BenchRow {
        cells: scene.cells(),
        unknowns: setup.system().len(),
        wall: out.stats.wall_seconds,
        stats: out.stats,
        peak_mb: peak_memory_mb(),
        status: out.status.tag().to_string(),
    })
}

/// Least-squares slope of log(wall) against log(cells).
pub fn scaling_exponent(rows: &[BenchRow]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.wall > 0.0)
        .map(|r| ((r.cells as f64).ln(), r.wall.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    Some(sxy / sxx)
}

/// `levee bench`: every size `repeat` times in child processes; the median-wall run of each
/// size is reported. Writes `out/bench.csv`, `out/bench.png` and returns a markdown table.
pub fn bench(
    scene_path: Option<&Path>,
    overrides: &[String],
    cells: &[usize],
    repeat: usize,
    out: &Path,
) -> Result<String, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find the levee binary: {e}"))?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut rows = Vec::new();
    for &n in cells {
        let mut runs = Vec::new();
        for _ in 0..repeat.max(1) {
            let mut cmd = Command::new(&exe);
            cmd.arg("bench-one");
            if let Some(p) = scene_path {
                cmd.arg(p);
            }
            for o in overrides {
                cmd.arg("--set").arg(o);
            }
            cmd.arg("--set").arg(format!("domain.cells={n}"));
            let output = cmd.output().map_err(|e| format!("bench-one: {e}"))?;
            if !output.status.success() {
                return Err(format!(
                    "bench-one with {n} cells failed: {}",
                    String::from_utf8_lossy(&output.stderr)
                ));
            }
            let text = String::from_utf8_lossy(&output.stdout);
            let row = text
                .lines()
                .find_map(BenchRow::parse)
                .ok_or_else(|| format!("bench-one with {n} cells printed no result: {text}"))?;
            eprintln!("  N = {n}: {:.2} s, {} steps", row.wall, row.stats.steps);
            runs.push(row);
        }
        runs.sort_by(|a, b| a.wall.total_cmp(&b.wall));
        rows.push(runs[runs.len() / 2].clone());
    }
    let mut csv = String::from(CSV_HEADER);
    csv.push('\n');
    for r in &rows {
        csv += &r.csv();
        csv.push('\n');
    }
    std::fs::write(out.join("bench.csv"), csv).map_err(|e| format!("bench.csv: {e}"))?;
    let exponent = scaling_exponent(&rows);
    let mut plot = Plot::new(
        "bench.png",
        &format!(
            "wall time vs N (fitted exponent {})",
            exponent.map_or("-".into(), |e| format!("{e:.2}"))
        ),
        "cells N",
        "wall seconds",
    );
    plot.log_x = true;
    plot.log_y = true;
    plot.points = true;
    plot.series(
        "wall (median)",
        rows.iter().map(|r| (r.cells as f64, r.wall)).collect(),
    );
    plot.series(
        "steps / 1000",
        rows.iter()
            .map(|r| (r.cells as f64, r.stats.steps as f64 / 1000.0))
            .collect(),
    );
    render(&plot, &out.join("bench.png"))?;
    let mut md = String::from(
        "| N | unknowns | wall s | steps | rejected | Newton it. | Newton fail | LU | RHS s | Jacobian s | LU s | solve s | other s | peak MB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        let s = &r.stats;
        let other = r.wall - s.rhs_seconds - s.jacobian_seconds - s.lu_seconds - s.solve_seconds;
        md += &format!(
            "| {} | {} | {:.2} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |\n",
            r.cells,
            r.unknowns,
            r.wall,
            s.steps,
            s.error_test_failures,
            s.newton_iterations,
            s.newton_failures,
            s.lu_factorisations,
            s.rhs_seconds,
            s.jacobian_seconds,
            s.lu_seconds,
            s.solve_seconds,
            other,
            r.peak_mb
        );
    }
    if let Some(e) = exponent {
        md += &format!("\nFitted wall-time exponent: wall ∝ N^{e:.2}\n");
    }
    Ok(md)
}

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (default: the built-in scene).
    scene: Option<PathBuf>,
    /// Override a scene key (repeatable).
    #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Grid sizes N (comma separated).
    #[arg(long, value_delimiter = ',', default_value = "1000,2500,5000")]
    cells: Vec<usize>,
    /// Runs per size (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Output directory.
    #[arg(long, default_value = "bench")]
    out: PathBuf,
}

/// The arguments of `levee bench-one`, the child process of one measured run.
#[derive(clap::Args)]
pub struct OneArgs {
    scene: Option<PathBuf>,
    #[arg(short = 's', long = "set")]
    set: Vec<String>,
}

/// `levee bench`: print the table (also written to `DIR/bench.md`); exit 1 if a run failed.
pub fn cli(a: Args) -> ExitCode {
    match bench(a.scene.as_deref(), &a.set, &a.cells, a.repeat, &a.out) {
        Ok(md) => {
            let _ = std::fs::write(a.out.join("bench.md"), &md);
            print!("{md}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee bench: {e}");
            ExitCode::from(1)
        }
    }
}

/// `levee bench-one`: one run in this process, its row printed as a CSV line for the parent
/// `levee bench` to read; exit 2 if the scene is bad.
pub fn cli_one(a: OneArgs) -> ExitCode {
    match Scene::load(a.scene.as_deref(), &a.set)
        .map_err(|e| e.to_string())
        .and_then(|s| bench_one(&s))
    {
        Ok(row) => {
            println!("{}", row.csv());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee bench-one: {e}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_and_exponent_fits() {
        let mut r = BenchRow {
            cells: 1000,
            unknowns: 2000,
            wall: 2.0,
            peak_mb: 12.5,
            status: "complete".into(),
            ..Default::default()
        };
        r.stats.steps = 17;
        let back = BenchRow::parse(&r.csv()).unwrap();
        assert_eq!(back.cells, 1000);
        assert_eq!(back.stats.steps, 17);
        let mut r2 = r.clone();
        r2.cells = 4000;
        r2.wall = 32.0; // N^2
        let e = scaling_exponent(&[r, r2]).unwrap();
        assert!((e - 2.0).abs() < 1e-12);
    }
}
