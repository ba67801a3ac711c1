//! Every run's own error bar (`output.error_estimate = true`): after the run, the same scene
//! on N / 2 and N / 4 cells, and at every output time each diagnostic's Richardson
//! extrapolation, observed order and GCI ([`crate::analysis::richardson::asymptotic_estimate`]),
//! written to the run file (`/diagnostics_extrapolated`) and returned for the summary.
//!
//! **Grids.** The coarse scenes differ from the run's only in `domain.cells` (N / 2, N / 4,
//! with `domain.dx` dropped), so they are the same mesh kind with every other key equal. On
//! the uniform grid their faces are every second and fourth face of the run's grid (nested;
//! the scene check asks N divisible by 4, by 8 when symmetric). On the moving mesh each is the
//! mesh the same layout rule builds for that N: the same fraction of cells between the fronts
//! and the same grading over the film, so every cell is about twice (four times) as wide as the
//! run's there, refinement ratio 2 everywhere though the nodes are not a subset. Richardson
//! needs the same quantity on each grid, which the diagnostics are: scalars of the state at the
//! same output times (the coarse runs output exactly at the run file's `/diagnostics/t`), each
//! computed on its own run's output grid. The nominal spacing `2 X / N` stands for Δx.
//!
//! **Order of the runs, interrupt and resume.** The coarse runs (about a third of the run's
//! cost) go after the run, so the run's file is written and valid throughout as without the
//! estimate. The root attribute `error_estimate` says where the estimate stands: `running`
//! while the coarse runs go, `complete` with the group written in one go, or `not computed`
//! with the reason (the run itself stopped early: `levee resume` completes it and then runs
//! the estimate; a coarse run was interrupted or failed: `levee resume FILE` on the complete
//! run computes only the estimate). A kill during the coarse runs leaves `running` and no
//! group: the file never holds a partial or stale estimate (a resume to a later `t_end`
//! replaces the group).

use super::setup::{Expand, RunError, Setup};
use crate::analysis::diagnostics::{DIAGNOSTICS, N_DIAGNOSTICS};
use crate::analysis::richardson::{asymptotic_estimate, Estimate};
use crate::output::{
    read_extrapolated, set_estimate_status, write_extrapolated, DiagnosticSpec, Extrapolated,
    ExtrapolatedSeries, OutputError, RunFile,
};
use crate::scene::Scene;
use levee_solvers::{Observer, Statistics, Status};
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The coarse grids' cell counts as divisors of the run's N.
pub const COARSENINGS: [usize; 2] = [2, 4];

/// The scene on `N / k` cells: only `domain.cells` changes (and `domain.dx`, dropped).
pub fn coarse_scene(scene: &Scene, k: usize) -> Scene {
    let mut s = scene.clone();
    s.domain.cells = Some(scene.cells() / k);
    s.domain.dx = None;
    s.output.error_estimate = false;
    s
}

/// One coarse run: its cells, how it ended and what it cost.
#[derive(Debug, Clone)]
pub struct CoarseRun {
    pub cells: usize,
    pub status: Status,
    pub stats: Statistics,
}

/// The outcome of the estimate.
#[derive(Debug, Clone)]
pub struct ErrorEstimate {
    /// N, N / 2, N / 4.
    pub cells: [usize; 3],
    /// The coarse runs made (none if the run itself stopped early).
    pub coarse: Vec<CoarseRun>,
    /// The group as written, or why there is none.
    pub result: Result<Extrapolated, String>,
}

impl ErrorEstimate {
    /// The estimate of diagnostic `name` at the last output time: `Some(None)` where the three
    /// grids are not in the asymptotic range there, `None` without an estimate.
    pub fn last(&self, name: &str) -> Option<Option<(f64, f64, f64)>> {
        let e = self.result.as_ref().ok()?;
        let s = e.get(name)?;
        let (v, p, g) = (*s.value.last()?, *s.order.last()?, *s.gci.last()?);
        Some(v.is_finite().then_some((v, g, p)))
    }

    /// "extrapolated 0.5698 ± 0.0004, order 1.1" (or why there is no number) for `name` at the
    /// last output time.
    pub fn describe_last(&self, name: &str) -> String {
        match (&self.result, self.last(name)) {
            (_, Some(Some((v, g, p)))) => {
                // four decimals like the value, unless the bar would print as 0.0000
                let bar = if g >= 5e-5 {
                    format!("{g:.4}")
                } else {
                    format!("{g:.1e}")
                };
                format!("extrapolated {v:.4} ± {bar}, order {p:.1}")
            }
            (Ok(_), _) => format!(
                "no extrapolation: N = {}, {}, {} not in the asymptotic range (oscillating, \
                 or an observed order outside [0.5, 3])",
                self.cells[0], self.cells[1], self.cells[2]
            ),
            (Err(why), _) => format!("no error estimate: {why}"),
        }
    }

    /// The summary's line about the coarse runs.
    pub fn report_line(&self) -> String {
        let runs: Vec<String> = self
            .coarse
            .iter()
            .map(|c| {
                format!(
                    "N = {}: {} steps, {:.2} s",
                    c.cells, c.stats.steps, c.stats.wall_seconds
                )
            })
            .collect();
        let state = match &self.result {
            Ok(_) => "in /diagnostics_extrapolated".to_string(),
            Err(why) => format!("not written: {why}"),
        };
        if runs.is_empty() {
            format!("  error estimate {state}\n")
        } else {
            format!("  error estimate ({}) {state}\n", runs.join("; "))
        }
    }
}

/// Records the diagnostics of a coarse run at its output times and honours interrupts.
struct Diagnosed<'a> {
    scene: &'a Scene,
    setup: &'a Setup,
    rows: Vec<[f64; N_DIAGNOSTICS]>,
    interrupt: Option<Arc<AtomicBool>>,
}

impl Observer for Diagnosed<'_> {
    fn output(&mut self, _t: f64, full: &[f64]) -> Result<(), String> {
        self.rows
            .push(self.setup.diagnostics(self.scene, full).values());
        Ok(())
    }
    fn step(&mut self, _t: f64, _h: f64, _y: &[f64], _s: &Statistics) -> ControlFlow<()> {
        match &self.interrupt {
            Some(f) if f.load(Ordering::Relaxed) => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        }
    }
}

/// The diagnostics of `scene` at `times` (the first may be 0: the initial state), as the run
/// file's rows are computed, or how the run stopped.
fn diagnose(
    scene: &Scene,
    times: &[f64],
    interrupt: Option<Arc<AtomicBool>>,
) -> Result<(CoarseRun, Vec<[f64; N_DIAGNOSTICS]>), RunError> {
    let setup = Setup::new(scene)?;
    let mut obs = Diagnosed {
        scene,
        setup: &setup,
        rows: vec![],
        interrupt,
    };
    if times.first() == Some(&0.0) {
        obs.rows.push(
            setup
                .diagnostics(scene, &setup.expand(&setup.y0()))
                .values(),
        );
    }
    let later: Vec<f64> = times.iter().copied().filter(|&t| t > 0.0).collect();
    let outcome = {
        let mut expand = Expand {
            setup: &setup,
            inner: &mut obs,
        };
        setup.integrate(scene, &later, &mut expand)
    };
    let run = CoarseRun {
        cells: scene.cells(),
        status: outcome.status,
        stats: outcome.stats,
    };
    Ok((run, obs.rows))
}

/// Per output time, the estimate of every diagnostic from the rows on N, N / 2, N / 4.
pub fn extrapolate(
    dx: [f64; 3],
    rows: [&[[f64; N_DIAGNOSTICS]]; 3],
) -> Vec<[Option<Estimate>; N_DIAGNOSTICS]> {
    (0..rows[0].len())
        .map(|i| {
            std::array::from_fn(|d| {
                asymptotic_estimate(&[
                    (dx[2], rows[2][i][d]),
                    (dx[1], rows[1][i][d]),
                    (dx[0], rows[0][i][d]),
                ])
            })
        })
        .collect()
}

/// The run file's diagnostics as rows in the order of [`DIAGNOSTICS`].
fn file_rows(run: &RunFile) -> Result<Vec<[f64; N_DIAGNOSTICS]>, String> {
    let cols: Vec<&[f64]> = DIAGNOSTICS
        .iter()
        .map(|(n, _, _)| {
            run.diagnostics
                .iter()
                .find(|(m, _)| m == n)
                .map(|(_, v)| v.as_slice())
                .ok_or_else(|| format!("the file has no /diagnostics/{n}"))
        })
        .collect::<Result<_, _>>()?;
    Ok((0..run.times.len())
        .map(|i| std::array::from_fn(|d| cols[d][i]))
        .collect())
}

/// After a run of `scene` into `path` ending with `status`: the coarse runs, the group and the
/// status attribute (see the module doc). Errors are those of writing the file; a coarse run
/// that stops is an [`ErrorEstimate`] without a result.
pub fn estimate_run(
    scene: &Scene,
    path: &Path,
    status: &Status,
    interrupt: Option<Arc<AtomicBool>>,
) -> Result<ErrorEstimate, RunError> {
    let n = scene.cells();
    let cells = [n, n / COARSENINGS[0], n / COARSENINGS[1]];
    let missing = |coarse: Vec<CoarseRun>, why: String| -> Result<ErrorEstimate, RunError> {
        set_estimate_status(path, &format!("not computed: {why}"))?;
        Ok(ErrorEstimate {
            cells,
            coarse,
            result: Err(why),
        })
    };
    if !status.is_completed() {
        return missing(
            vec![],
            "the run stopped before t_end; `levee resume` completes it and then computes the \
             estimate"
                .into(),
        );
    }
    let run = RunFile::open(path)?;
    let fine = file_rows(&run).map_err(|e| OutputError::invalid(path, e))?;
    set_estimate_status(
        path,
        &format!(
            "running: the scene on N/2 = {} and N/4 = {} cells (started {}); a file left in \
             this state was stopped during them and holds no estimate",
            cells[1],
            cells[2],
            chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true)
        ),
    )?;
    let mut coarse = Vec::new();
    let mut coarse_rows = Vec::new();
    let mut dx = [scene.dx(); 3];
    for (j, k) in COARSENINGS.into_iter().enumerate() {
        let s = coarse_scene(scene, k);
        dx[j + 1] = s.dx();
        let (c, rows) = diagnose(&s, &run.times, interrupt.clone())?;
        let stopped = !c.status.is_completed() || rows.len() != fine.len();
        let why = format!(
            "the run on N/{k} = {} cells stopped ({}); `levee resume {}` computes the estimate",
            c.cells,
            c.status,
            path.display()
        );
        coarse.push(c);
        if stopped {
            return missing(coarse, why);
        }
        coarse_rows.push(rows);
    }
    let est = extrapolate(dx, [&fine, &coarse_rows[0], &coarse_rows[1]]);
    let series = DIAGNOSTICS
        .iter()
        .enumerate()
        .map(|(d, (name, units, long))| {
            let col = |f: &dyn Fn(&Estimate) -> f64| -> Vec<f64> {
                est.iter()
                    .map(|row| row[d].as_ref().map_or(f64::NAN, f))
                    .collect()
            };
            ExtrapolatedSeries {
                spec: DiagnosticSpec {
                    name: name.to_string(),
                    units: units.to_string(),
                    long_name: long.to_string(),
                },
                value: col(&|e| e.value),
                order: col(&|e| e.order.unwrap_or(f64::NAN)),
                gci: col(&|e| e.error),
                coarse: [
                    coarse_rows[0].iter().map(|r| r[d]).collect(),
                    coarse_rows[1].iter().map(|r| r[d]).collect(),
                ],
            }
        })
        .collect();
    let e = Extrapolated {
        t: run.times.clone(),
        cells: cells.map(|c| c as u64),
        dx,
        series,
    };
    let cost: f64 = coarse.iter().map(|c| c.stats.wall_seconds).sum();
    write_extrapolated(
        path,
        &e,
        &format!(
            "complete: N = {}, {}, {}; the two coarse runs took {} + {} steps, {cost:.2} s",
            cells[0], cells[1], cells[2], coarse[0].stats.steps, coarse[1].stats.steps
        ),
    )?;
    Ok(ErrorEstimate {
        cells,
        coarse,
        result: Ok(e),
    })
}

/// The scene of a complete run file that asked for an error estimate and holds none (its
/// coarse runs were interrupted), or `None`.
pub fn pending(path: &Path) -> Result<Option<Scene>, RunError> {
    let input = |e: OutputError| RunError::Input(e.to_string());
    let run = RunFile::open(path).map_err(input)?;
    if run.status != "complete" {
        return Ok(None);
    }
    let Ok(scene) = Scene::from_stored(&run.scene_toml, &[]) else {
        return Ok(None);
    };
    let (_, group) = read_extrapolated(path).map_err(input)?;
    Ok((scene.output.error_estimate && group.is_none()).then_some(scene))
}
