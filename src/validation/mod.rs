//! The validation suite (`levee validate`) and the work–precision study (`levee converge`).
//!
//! Each case is a scene (overrides of the default scene) plus the bounds its measured errors
//! must meet, as data in `validation/cases/*.toml` (embedded in the binary, so the suite runs
//! from any directory). [`suite::run_suite`] runs them in the fast or the full mode and
//! [`report::write_report`] writes `REPORT.md`, a CSV of every table and the PNG plots.
//! `tests/validation_fast.rs` runs the fast mode and fails if a bound is crossed.

pub mod cases;
pub mod converge;
pub mod double_double;
pub mod huppert;
pub mod plots;
pub mod report;
pub mod saved;
pub mod suite;

use crate::model::TwoLayerModel;
use crate::run::Setup;
use crate::scene::{Scene, DEFAULT_SCENE_TOML};
use levee_solvers::{Integrator, Observer, Outcome, Problem, Statistics};
use std::ops::ControlFlow;
use std::time::Instant;

/// The default scene with `set` overrides (`section.key=value`).
pub fn scene_with(set: &[String]) -> Result<Scene, String> {
    Scene::from_toml_str(DEFAULT_SCENE_TOML, set).map_err(|e| e.to_string())
}

/// A finished in-memory solve: the states at the requested times.
pub struct Solved {
    pub outcome: Outcome,
    pub times: Vec<f64>,
    pub states: Vec<Vec<f64>>,
    /// Wall seconds of the whole `integrate` call.
    pub wall: f64,
    /// Time at which the state left `|y| < 1e3` (or became non-finite): a blown-up solve.
    pub diverged_at: Option<f64>,
    /// The wall-time limit stopped the solve.
    pub timed_out: bool,
    /// How many timed runs this is the best of (1 for a single solve).
    pub repeats: usize,
}

impl Solved {
    pub fn stats(&self) -> &Statistics {
        &self.outcome.stats
    }
    /// The recorded state at time `t` (exact match within 1e-9 relative).
    pub fn at(&self, t: f64) -> Option<&[f64]> {
        self.times
            .iter()
            .position(|&s| (s - t).abs() <= 1e-9 * t.abs().max(1e-300))
            .map(|k| self.states[k].as_slice())
    }
}

/// Records outputs and stops a solve once `limit` wall seconds have passed.
struct TimedRecorder {
    times: Vec<f64>,
    states: Vec<Vec<f64>>,
    start: Instant,
    limit: f64,
    diverged_at: Option<f64>,
    timed_out: bool,
}

impl Observer for TimedRecorder {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        self.times.push(t);
        self.states.push(y.to_vec());
        Ok(())
    }
    fn step(&mut self, t: f64, _h: f64, y: &[f64], s: &Statistics) -> ControlFlow<()> {
        if y.iter().any(|v| !(v.abs() < 1e3)) {
            self.diverged_at = Some(t);
            return ControlFlow::Break(());
        }
        if s.steps % 64 == 0 && self.start.elapsed().as_secs_f64() > self.limit {
            self.timed_out = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

/// Integrate `setup`'s model from `y0` to the last of `times` with `integ`, recording the states
/// at `times` (sorted, > 0). `wall_limit` seconds interrupts the solve (`Status::Interrupted`).
pub fn solve_setup(
    setup: &Setup,
    y0: &[f64],
    integ: &dyn Integrator,
    times: &[f64],
    wall_limit: f64,
) -> Solved {
    let t_end = *times.last().expect("at least one output time");
    let mut rec = TimedRecorder {
        times: vec![],
        states: vec![],
        start: Instant::now(),
        limit: wall_limit,
        diverged_at: None,
        timed_out: false,
    };
    let clock = Instant::now();
    let outcome = integ.integrate(
        &Problem {
            system: &setup.model,
            y0,
            t0: 0.0,
            t_end,
            output_times: times,
        },
        &mut rec,
    );
    let diverged_at = rec.diverged_at.or(match &outcome.status {
        levee_solvers::Status::NonFiniteState(i) => Some(i.t),
        _ => None,
    });
    Solved {
        outcome,
        times: rec.times,
        states: rec.states,
        wall: clock.elapsed().as_secs_f64(),
        diverged_at,
        timed_out: rec.timed_out,
        repeats: 1,
    }
}

/// Build the setup of `scene` and solve it with `integ`.
pub fn solve(
    scene: &Scene,
    integ: &dyn Integrator,
    times: &[f64],
    wall_limit: f64,
) -> Result<(Setup, Solved), String> {
    let setup = Setup::new(scene).map_err(|e| e.to_string())?;
    let y0 = setup.y0();
    let solved = solve_setup(&setup, &y0, integ, times, wall_limit);
    Ok((setup, solved))
}

/// L1 distance of two states (both layers), `Σ (|Δh_u| + |Δh_l|) Δx`.
pub fn l1_distance(a: &[f64], b: &[f64], dx: f64) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() * dx
}

/// Restrict a state on a grid of `2N` cells to `N` cells by averaging pairs (exact for cell
/// averages when the coarse faces are every other fine face).
pub fn restrict(fine: &[f64]) -> Vec<f64> {
    let (u, l) = TwoLayerModel::unpack(fine);
    let avg = |v: &[f64]| -> Vec<f64> { v.chunks(2).map(|c| 0.5 * (c[0] + c[1])).collect() };
    TwoLayerModel::pack(&avg(&u), &avg(&l))
}

/// Observed order from differences on three successive grids (ratio 2).
pub fn observed_order(coarse_diff: f64, fine_diff: f64) -> f64 {
    (coarse_diff / fine_diff).log2()
}

/// Log-spaced times `lo … hi`, `per_decade` per decade, `hi` included.
pub fn log_times(lo: f64, hi: f64, per_decade: usize) -> Vec<f64> {
    let n = ((hi / lo).log10() * per_decade as f64).round() as usize;
    let mut v: Vec<f64> = (0..n)
        .map(|k| lo * 10f64.powf(k as f64 / per_decade as f64))
        .filter(|&t| t < hi * (1.0 - 1e-9))
        .collect();
    v.push(hi);
    v
}

/// What `levee validate` runs and where it writes.
pub struct ValidateOptions<'a> {
    pub mode: cases::Mode,
    /// Output directory: `REPORT.md`, CSV, PNG, `results/<case>.toml`, `EXTREME.md`.
    pub out: &'a std::path::Path,
    /// The command line, for the report's provenance.
    pub command_line: &'a str,
    /// Full mode: run (or include) the stiff/extreme-case section.
    pub with_extreme: bool,
    /// Run only these cases ([`suite::SUITE`] names or `extreme`); empty: all.
    pub only: &'a [String],
    /// Skip the cases whose results are already kept in `out` (a stopped suite resumes).
    pub resume: bool,
}

/// `levee validate`: run the selected cases, keep each one's results in `out/results/` as soon
/// as it finishes, and write `out/REPORT.md` (+ CSV, PNG) from every case kept there in this
/// mode — those run now and those an earlier or parallel run left. Returns the report text and
/// the failed checks (a case with no results is a failure).
pub fn validate_command(
    o: &ValidateOptions<'_>,
    log: &mut dyn FnMut(&str),
) -> Result<(String, Vec<String>), String> {
    let full = o.mode == cases::Mode::Full;
    let extreme_wanted = full && o.with_extreme;
    for name in o.only {
        if !suite::SUITE.contains(&name.as_str()) && name != "extreme" {
            return Err(format!(
                "--only {name}: no such case (cases: {}, extreme)",
                suite::SUITE.join(", ")
            ));
        }
    }
    let selected = |name: &str| o.only.is_empty() || o.only.iter().any(|n| n == name);
    let commit = report::git_revision();
    let mut kept: Vec<saved::SavedCase> = vec![];
    let mut missing: Vec<String> = vec![];
    let keeper = saved::Keeper {
        out: o.out,
        mode: o.mode,
        commit: &commit,
        command: o.command_line,
    };
    for name in suite::SUITE {
        let run = |log: &mut dyn FnMut(&str)| suite::run_case_logged(name, o.mode, log);
        match keeper.run_or_keep(name, selected(name), o.resume, run, log)? {
            Some(s) => kept.push(s),
            None => missing.push(name.to_string()),
        }
    }
    let mut extra = vec![];
    if extreme_wanted {
        let file = o.out.join("EXTREME.md");
        let before = std::fs::read_to_string(&file).ok();
        let complete = before
            .as_deref()
            .is_some_and(crate::commands::extreme::is_complete);
        if selected("extreme") && !(o.resume && complete) {
            log("extreme suite ...");
            extra.push(crate::commands::extreme::run_extreme_suite(o.out)?);
        } else if let Some(text) = before {
            if !complete {
                missing.push("extreme (EXTREME.md lacks some cases)".into());
            }
            extra.push(text);
        } else {
            missing.push("extreme".into());
        }
    }
    let results: Vec<report::CaseResult> = kept
        .iter()
        .flat_map(|s| s.results.iter().cloned())
        .collect();
    let mut failures: Vec<String> = results.iter().flat_map(|r| r.failures()).collect();
    failures.extend(missing.iter().map(|m| format!("{m}: not run")));
    let provenance = saved::provenance_table(&kept, "case");
    let preamble = format!(
        "Report written by `{}` at commit {commit} ({} mode; `{}`). Each case ran as listed \
         below (a case kept from an earlier run of the same mode keeps its own commit and \
         command). Every table is also a CSV file next to this report; \
         `report_metrics.csv` lists every scalar. Bounds come from `validation/cases/*.toml`. \
         Wall times were measured on a 2-core machine, where another job may have been \
         running at the same time.\n\n{provenance}\n{} of {} checks failed{}.",
        o.command_line,
        o.mode.key(),
        std::env::consts::ARCH,
        failures.len() - missing.len(),
        results.iter().map(|r| r.bounds.len()).sum::<usize>(),
        if missing.is_empty() {
            String::new()
        } else {
            format!("; not run: {}", missing.join(", "))
        },
    ) + "\n\n"
        + &summary_table(&results);
    let md = report::write_report(
        o.out,
        "REPORT.md",
        "levee validation report",
        &preamble,
        &results,
        &extra,
    )?;
    Ok((md, failures))
}

/// `levee converge`: run the work–precision studies labelled in `only` (all
/// when empty; with `resume`, not those already kept), keeping each study's results in
/// `out/results/<label>.toml` as it finishes, and write `out/CONVERGE.md` (+ CSV, PNG) from
/// every study kept there.
pub fn converge_command(
    studies: &[converge::StudyConfig],
    out: &std::path::Path,
    command_line: &str,
    only: &[String],
    resume: bool,
    log: &mut dyn FnMut(&str),
) -> Result<String, String> {
    for o in only {
        if !studies.iter().any(|s| &s.label == o) {
            let labels: Vec<&str> = studies.iter().map(|s| s.label.as_str()).collect();
            return Err(format!("--only {o}: no such study ({})", labels.join(", ")));
        }
    }
    let commit = report::git_revision();
    let mode = cases::Mode::Full;
    let mut kept = vec![];
    let keeper = saved::Keeper {
        out,
        mode,
        commit: &commit,
        command: command_line,
    };
    for s in studies {
        let selected = only.is_empty() || only.contains(&s.label);
        let run = |log: &mut dyn FnMut(&str)| {
            let clock = Instant::now();
            let result = converge::run_study(s, log)?;
            Ok((vec![result], clock.elapsed().as_secs_f64()))
        };
        kept.extend(keeper.run_or_keep(&s.label, selected, resume, run, log)?);
    }
    let provenance = saved::provenance_table(&kept, "study");
    let preamble = format!(
        "Report written by `{command_line}` at commit {commit}; each study ran as listed below. \
         Tables are also CSV files; plots are log10(error) against log10(wall seconds).\n\n\
         {provenance}"
    );
    let results: Vec<report::CaseResult> = kept
        .iter()
        .flat_map(|s| s.results.iter().cloned())
        .collect();
    report::write_report(
        out,
        "CONVERGE.md",
        "levee work–precision study",
        &preamble,
        &results,
        &[],
    )
}

/// The headline numbers of a suite run, as a markdown table (missing ones are skipped).
pub fn summary_table(results: &[report::CaseResult]) -> String {
    let get = |case: &str, pre: &str| -> Vec<(String, f64)> {
        results
            .iter()
            .filter(|r| r.name == case)
            .flat_map(|r| r.metrics.iter())
            .filter(|(m, _)| m.starts_with(pre))
            .cloned()
            .collect()
    };
    let mut s = String::from("## Summary\n\n| quantity | value |\n|---|---|\n");
    let rows: [(&str, &str, &str); 12] = [
        (
            "huppert",
            "l1_error_finest",
            "Huppert: L1 profile error / V, finest grid",
        ),
        (
            "huppert",
            "front_error_finest",
            "Huppert: relative front error, finest grid",
        ),
        ("huppert", "order_l1", "Huppert: observed order (L1)"),
        (
            "stage1",
            "max_dev_mu",
            "Stage 1: max abs(H − (3.1)) at t_report",
        ),
        (
            "stage1",
            "min_dev_over_time",
            "Stage 1: smallest deviation over the scanned times",
        ),
        (
            "conservation",
            "mass_",
            "Conservation: max relative mass change",
        ),
        ("conservation", "min_h", "Positivity: minimum thickness"),
        (
            "symmetry",
            "max_asymmetry",
            "Symmetry: max abs(h(x) − h(−x))",
        ),
        (
            "jacobian",
            "worst_rel_error",
            "Jacobian vs FD: worst relative column error",
        ),
        ("bdf_vs_rk4", "", "BDF vs RK4"),
        (
            "grid",
            "order_t",
            "Grid convergence: observed order (finest triple)",
        ),
        (
            "grid",
            "trapped_richardson",
            "Grid convergence: Richardson trapped fraction",
        ),
    ];
    for (case, pre, label) in rows {
        for (m, v) in get(case, pre) {
            s += &format!("| {label} (`{m}`) | {} |\n", report::fmt_num(v));
        }
    }
    for (m, v) in get("regularisation", "max_") {
        s += &format!(
            "| Regularisation sensitivity (`{m}`) | {} |\n",
            report::fmt_num(v)
        );
    }
    s
}
