//! The stiff and extreme-case suite: the scenes of `validation/extreme/`, each run to
//! its end time (or until it stops), with what it cost and how well it kept the physics.
//!
//! For every case the table gives the wall time, accepted and rejected steps, Newton failures,
//! the relative mass change of each layer between t = 0 and the last state reached, and the
//! smallest `h_u` and `h_l` seen at any accepted step (a negative value is a positivity
//! failure). A case that stops early gets a diagnosis: how it stopped, where, the step-size
//! history before the stop and the state at the stop.
//!
//! `levee extreme --out DIR` (`crate::commands::extreme`) runs the suite and writes
//! `DIR/EXTREME.md`.

use crate::run::Setup;
use crate::scene::Scene;
use levee_solvers::{Observer, Statistics, Status};
use std::collections::VecDeque;
use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::time::Instant;

/// One case of the suite: a scene file of `validation/extreme/`, embedded in the binary.
#[derive(Debug, Clone, Copy)]
pub struct ExtremeCase {
    /// Case name (the scene file's stem).
    pub name: &'static str,
    /// The scene TOML.
    pub toml: &'static str,
}

macro_rules! case {
    ($name:literal) => {
        ExtremeCase {
            name: $name,
            toml: include_str!(concat!("../../validation/extreme/", $name, ".toml")),
        }
    };
}

/// Every case, in table order.
pub const CASES: &[ExtremeCase] = &[
    case!("reference"),
    case!("alpha-1e-3"),
    case!("alpha-0.04"),
    case!("alpha-0.2"),
    case!("alpha-5"),
    case!("alpha-25"),
    case!("alpha-1e3"),
    case!("mu_s-0"),
    case!("mu_s-0.5"),
    case!("mu_s-1"),
    case!("heavy-deposit"),
    case!("thin-bed-erosion"),
    case!("no-yield"),
    case!("delta-1e-12"),
    case!("film-1e-7"),
    case!("delta-1e-12-film-1e-7"),
    case!("t_end-1e6"),
    case!("off-centre"),
    case!("tight-tol"),
    case!("loose-tol"),
    case!("fine-grid"),
];

/// Wall-clock budget of one case; a case still running after it is stopped and reported as
/// interrupted (wall-time limit).
pub const CASE_WALL_LIMIT_S: f64 = 1200.0;

impl ExtremeCase {
    /// The scene's first comment line (what the case is about).
    pub fn description(&self) -> String {
        self.toml
            .lines()
            .next()
            .and_then(|l| l.strip_prefix('#'))
            .map(|l| {
                let l = l.trim();
                l.split_once("): ")
                    .map_or(l, |(_, rest)| rest)
                    .trim()
                    .to_string()
            })
            .unwrap_or_default()
    }

    /// The parsed, validated scene.
    pub fn scene(&self) -> Result<Scene, String> {
        self.scene_with(&[])
    }

    /// The scene with `set` overrides (`section.key=value`) applied after its own keys.
    pub fn scene_with(&self, set: &[String]) -> Result<Scene, String> {
        Scene::from_toml_str(self.toml, set).map_err(|e| format!("{}: {e}", self.name))
    }
}

/// What one case did.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub name: String,
    pub cells: usize,
    pub t_end: f64,
    pub status: Status,
    pub t_reached: f64,
    pub wall_seconds: f64,
    pub stats: Statistics,
    /// Relative change of `∫h_u`, `∫h_l` from t = 0 to the last state.
    pub mass_change: (f64, f64),
    /// Smallest `h_u`, `h_l` over the initial state and every accepted step.
    pub min_h_u: f64,
    pub min_h_l: f64,
    /// Empty for a completed case; otherwise why it stopped.
    pub diagnosis: String,
}

/// Watches every accepted step: minima of both layers, the recent step sizes, a wall-time limit.
struct Watch<'a> {
    setup: &'a Setup,
    min_h_u: f64,
    min_h_l: f64,
    recent: VecDeque<(f64, f64, u64, u64)>,
    clock: Instant,
    limit_s: f64,
    limit_hit: bool,
}

impl Watch<'_> {
    fn see(&mut self, y: &[f64]) {
        let (h_u, h_l) = self.setup.layers(y);
        self.min_h_u = h_u.iter().fold(self.min_h_u, |m, &v| m.min(v));
        self.min_h_l = h_l.iter().fold(self.min_h_l, |m, &v| m.min(v));
    }
}

impl Observer for Watch<'_> {
    fn output(&mut self, _t: f64, y: &[f64]) -> Result<(), String> {
        self.see(y);
        Ok(())
    }

    fn step(&mut self, t: f64, h: f64, y: &[f64], stats: &Statistics) -> ControlFlow<()> {
        self.see(y);
        if self.recent.len() == 8 {
            self.recent.pop_front();
        }
        self.recent
            .push_back((t, h, stats.newton_failures, stats.error_test_failures));
        if self.clock.elapsed().as_secs_f64() > self.limit_s {
            self.limit_hit = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

/// Where a state is worst: `(value, x)` of the minimum of one layer.
fn min_at(layer: &[f64], x: &[f64]) -> (f64, f64) {
    let mut best = (f64::INFINITY, f64::NAN);
    for (&v, &xx) in layer.iter().zip(x) {
        if v < best.0 || v.is_nan() {
            best = (v, xx);
            if v.is_nan() {
                break;
            }
        }
    }
    best
}

fn diagnose(
    setup: &Setup,
    status: &Status,
    y: &[f64],
    watch: &Watch,
    stats: &Statistics,
) -> String {
    if status.is_completed() {
        return String::new();
    }
    let mut d = String::new();
    let _ = write!(d, "{status}.");
    if watch.limit_hit {
        let _ = write!(
            d,
            " Stopped by the suite's wall-time limit of {} s.",
            watch.limit_s
        );
    }
    let (x, h_u, h_l) = setup.cells_of(y);
    let nonfinite = y.iter().filter(|v| !v.is_finite()).count();
    if nonfinite > 0 {
        let _ = write!(d, " {nonfinite} non-finite values in the last state.");
    }
    let (mu, xu) = min_at(&h_u, &x);
    let (ml, xl) = min_at(&h_l, &x);
    let _ = write!(
        d,
        " At the stop: min h_u = {mu:.3e} at x = {xu:.3}, min h_l = {ml:.3e} at x = {xl:.3}."
    );
    if mu < 0.0 || ml < 0.0 {
        let _ = write!(d, " Negative thickness.");
    }
    let _ = write!(
        d,
        " {} Newton failures and {} error-test failures in {} steps.",
        stats.newton_failures, stats.error_test_failures, stats.steps
    );
    if !watch.recent.is_empty() {
        let hs: Vec<String> = watch
            .recent
            .iter()
            .map(|(t, h, nf, ef)| format!("t={t:.4e} h={h:.2e} (nf {nf}, ef {ef})"))
            .collect();
        let _ = write!(d, " Last accepted steps: {}.", hs.join("; "));
    }
    d
}

/// Run one scene in memory and measure it.
pub fn run_case(name: &str, scene: &Scene, wall_limit_s: f64) -> Result<CaseResult, String> {
    let setup = Setup::new(scene).map_err(|e| format!("{name}: {e}"))?;
    let y0 = setup.y0();
    let times = scene.output_times();
    let mut watch = Watch {
        setup: &setup,
        min_h_u: f64::INFINITY,
        min_h_l: f64::INFINITY,
        recent: VecDeque::new(),
        clock: Instant::now(),
        limit_s: wall_limit_s,
        limit_hit: false,
    };
    watch.see(&y0);
    let clock = Instant::now();
    let outcome = setup.integrate(scene, &times, &mut watch);
    let wall_seconds = clock.elapsed().as_secs_f64();
    let (u0, l0) = setup.volumes(&y0);
    let (u1, l1) = setup.volumes(&outcome.y);
    let rel = |a: f64, b: f64| (b - a) / a;
    let mass_change = (rel(u0, u1), rel(l0, l1));
    let diagnosis = diagnose(&setup, &outcome.status, &outcome.y, &watch, &outcome.stats);
    Ok(CaseResult {
        name: name.to_string(),
        cells: scene.cells(),
        t_end: scene.t_end,
        status: outcome.status,
        t_reached: outcome.t,
        wall_seconds,
        stats: outcome.stats,
        mass_change,
        min_h_u: watch.min_h_u,
        min_h_l: watch.min_h_l,
        diagnosis,
    })
}

/// The markdown table (and the diagnoses of the cases that stopped early).
pub fn markdown(results: &[(ExtremeCase, CaseResult)]) -> String {
    let mut s = String::new();
    s += "| case | what | N | t_end | status | t reached | wall s | steps | rejected | Newton fails | Δmass h_u | Δmass h_l | min h_u | min h_l |\n";
    s += "| --- | --- | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
    for (case, r) in results {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.0e} | {} | {:.3e} | {:.1} | {} | {} | {} | {:+.1e} | {:+.1e} | {:.2e} | {:.2e} |",
            r.name,
            case.description().replace('|', "\\|"),
            r.cells,
            r.t_end,
            r.status.tag(),
            r.t_reached,
            r.wall_seconds,
            r.stats.steps,
            r.stats.error_test_failures,
            r.stats.newton_failures,
            r.mass_change.0,
            r.mass_change.1,
            r.min_h_u,
            r.min_h_l
        );
    }
    let failed: Vec<&CaseResult> = results
        .iter()
        .map(|(_, r)| r)
        .filter(|r| !r.diagnosis.is_empty())
        .collect();
    if !failed.is_empty() {
        s += "\nCases that stopped early:\n\n";
        for r in failed {
            let _ = writeln!(s, "- **{}**: {}", r.name, r.diagnosis);
        }
    }
    s
}

/// Whether an `EXTREME.md` text has a row for every case (a stopped run leaves fewer).
pub fn is_complete(text: &str) -> bool {
    CASES.iter().all(|c| {
        text.lines()
            .any(|l| l.starts_with(&format!("| {} |", c.name)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn every_case_parses_and_is_described() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/extreme");
        let on_disk = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "toml")
            })
            .count();
        assert_eq!(on_disk, CASES.len(), "every scene file is a case");
        for case in CASES {
            let scene = case.scene().unwrap();
            assert_eq!(scene.name, format!("extreme-{}", case.name));
            assert!(!case.description().is_empty(), "{}", case.name);
            // Coarse grid everywhere except the grid case.
            if case.name != "fine-grid" {
                assert!((scene.dx() - 0.02).abs() < 1e-12, "{}", case.name);
            }
        }
    }

    #[test]
    fn a_short_case_runs_and_reports() {
        let mut scene = CASES[0].scene().unwrap();
        scene.t_end = 0.01;
        scene.output.times = vec![];
        let r = run_case("short", &scene, 60.0).unwrap();
        assert!(r.status.is_completed(), "{}", r.status);
        assert!(r.diagnosis.is_empty());
        assert!(r.mass_change.0.abs() < 1e-10 && r.mass_change.1.abs() < 1e-10);
        assert!(r.min_h_u > 0.0 && r.min_h_u <= 1e-5 + 1e-12);
        assert!(r.stats.steps > 0);
        let md = markdown(&[(CASES[0], r)]);
        assert!(md.contains("| short |") && md.contains("complete"), "{md}");
        // A step budget of 3 stops the run: diagnosed.
        scene.solver.max_steps = 3;
        let r = run_case("budget", &scene, 60.0).unwrap();
        assert!(!r.status.is_completed());
        assert!(r.diagnosis.contains("min h_l"), "{}", r.diagnosis);
        assert!(markdown(&[(CASES[0], r)]).contains("stopped early"));
    }

    #[test]
    fn a_short_case_runs_on_the_moving_mesh() {
        let set = ["domain.mesh=\"moving\"".to_string(), "t_end=0.01".into()];
        let mut scene = CASES[0].scene_with(&set).unwrap();
        scene.output.times = vec![];
        let r = run_case("moving", &scene, 60.0).unwrap();
        assert!(r.status.is_completed(), "{}", r.status);
        assert!(r.mass_change.0.abs() < 1e-12 && r.mass_change.1.abs() < 1e-12);
        // the film, read from the mesh's own cells (not the interleaved nodes)
        assert!(
            r.min_h_u > 0.0 && r.min_h_u <= 1e-5 + 1e-12,
            "{}",
            r.min_h_u
        );
        assert!(r.min_h_l > 0.5 && r.min_h_l <= 1.0 + 1e-12, "{}", r.min_h_l);
    }
}
