//! Error against run time (work–precision) for BDF, RK4 and diffsol's SDIRK methods.
//!
//! Errors are measured against a reference on the same grid (BDF at rtol = atol = `ref_tol`),
//! as the L1 norm of both layers over the deposit volume,
//! `E(t) = (Σ|Δh_u| + Σ|Δh_l|) Δx / V`, at the final time and as the RMS over the output times.
//! Wall time is the best of `repeats` runs (runs longer than [`StudyConfig::repeat_below`]
//! seconds are run once). An RK4 run whose cost (measured per step by a 20 s probe) would
//! exceed its wall-time limit reports the extrapolated cost, seconds per step × steps needed,
//! labelled as such.

use super::common::{l1_distance, log_times, solve_setup, Solved};
use super::report::{CaseResult, Table, Val};
use crate::plot::Plot;
use crate::run::Setup;
use crate::scene::Scene;
use levee_solvers::sdirk::{Sdirk, SdirkSettings};
use levee_solvers::{Bdf, BdfSettings, Integrator, Rk4};

/// Wall seconds of the RK4 probe run that measures the cost per step.
const RK4_PROBE_S: f64 = 20.0;

/// One work–precision study.
#[derive(Debug, Clone)]
pub struct StudyConfig {
    pub label: String,
    pub scene: Scene,
    /// Method names: `bdf`, `rk4`, `tr-bdf2`, `esdirk34`.
    pub methods: Vec<String>,
    /// rtol (= atol × 100) of BDF.
    pub tolerances: Vec<f64>,
    /// rtol of the SDIRK methods.
    pub sdirk_tolerances: Vec<f64>,
    /// RK4 step factors: dt = factor dx² / α.
    pub rk4_factors: Vec<f64>,
    /// Reference: BDF with rtol = atol = ref_tol.
    pub ref_tol: f64,
    pub repeats: usize,
    /// Only runs faster than this (s) are repeated.
    pub repeat_below: f64,
    /// Wall limit of one RK4 run (s); beyond it the cost is extrapolated.
    pub rk4_wall_limit: f64,
    /// Wall limit of one implicit run (s).
    pub implicit_wall_limit: f64,
}

impl StudyConfig {
    pub fn new(label: &str, scene: Scene) -> Self {
        StudyConfig {
            label: label.into(),
            scene,
            methods: ["bdf", "rk4", "tr-bdf2", "esdirk34"]
                .map(String::from)
                .to_vec(),
            tolerances: vec![1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10],
            sdirk_tolerances: vec![1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8],
            rk4_factors: vec![0.25, 0.1, 0.05],
            ref_tol: 1e-12,
            repeats: 3,
            repeat_below: 20.0,
            rk4_wall_limit: 600.0,
            implicit_wall_limit: 1800.0,
        }
    }
}

/// The default study: the figure-2 scene to t = 1 on its own grid (dx = 0.004), to t = 16 on
/// dx = 0.02 (RK4 affordable), and the implicit methods alone to t = 1e5 on dx = 0.02.
pub fn default_studies() -> Result<Vec<StudyConfig>, String> {
    let sc = |set: &[&str]| {
        super::common::scene_with(&set.iter().map(|s| s.to_string()).collect::<Vec<_>>())
    };
    let mut a = StudyConfig::new(
        "figure2_dx0.004_t1",
        sc(&["domain.dx=0.004", "t_end=1", "output.times=[]"])?,
    );
    a.rk4_factors = vec![0.25, 0.1, 0.05];
    a.rk4_wall_limit = 60.0;
    let mut b = StudyConfig::new(
        "figure2_dx0.02_t16",
        sc(&["domain.dx=0.02", "t_end=16", "output.times=[]"])?,
    );
    b.rk4_factors = vec![0.25, 0.1, 0.05, 0.025];
    let mut c = StudyConfig::new(
        "figure2_dx0.02_t1e5",
        sc(&["domain.dx=0.02", "t_end=100000"])?,
    );
    c.rk4_factors = vec![0.1];
    c.rk4_wall_limit = 30.0;
    c.tolerances = vec![1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];
    c.sdirk_tolerances = vec![1e-3, 1e-4, 1e-5, 1e-6];
    c.ref_tol = 1e-10;
    // TR-BDF2 needs more than 10 minutes for some of these; what a method cannot do in 5
    // minutes here is reported as such
    c.implicit_wall_limit = 300.0;
    Ok(vec![a, b, c])
}

struct Entry {
    method: String,
    param: f64,
    status: String,
    err_final: f64,
    err_rms: f64,
    wall: f64,
    extrapolated: bool,
    solved: Solved,
}

fn bdf(rtol: f64, atol: f64) -> Box<dyn Integrator> {
    Box::new(Bdf::new(BdfSettings {
        rtol,
        atol,
        ..BdfSettings::default()
    }))
}

/// Run one study; `log` receives progress lines.
pub fn run_study(cfg: &StudyConfig, log: &mut dyn FnMut(&str)) -> Result<CaseResult, String> {
    let scene = &cfg.scene;
    let setup = Setup::new(scene).map_err(|e| e.to_string())?;
    let y0 = setup.y0();
    let dx = setup.solved_grid().dx;
    let v = setup.initial.deposit_volume;
    let t_end = scene.t_end;
    let times = log_times(t_end * 1e-3, t_end, 4);
    log(&format!(
        "{}: reference (BDF rtol = atol = {:e})",
        cfg.label, cfg.ref_tol
    ));
    let reference = solve_setup(
        &setup,
        &y0,
        bdf(cfg.ref_tol, cfg.ref_tol).as_ref(),
        &times,
        1e5,
    );
    if !reference.outcome.status.is_completed() {
        return Err(format!(
            "{}: reference failed: {}",
            cfg.label, reference.outcome.status
        ));
    }
    let errors = |s: &Solved| -> (f64, f64) {
        if s.times.len() != reference.times.len() {
            return (f64::NAN, f64::NAN);
        }
        let e: Vec<f64> = s
            .states
            .iter()
            .zip(&reference.states)
            .map(|(a, b)| l1_distance(a, b, dx) / v)
            .collect();
        let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        (*e.last().unwrap_or(&f64::NAN), rms)
    };
    let mut runs: Vec<(String, f64, Box<dyn Integrator>, f64)> = vec![];
    for m in &cfg.methods {
        match m.as_str() {
            "bdf" => {
                for &tol in &cfg.tolerances {
                    runs.push((
                        m.clone(),
                        tol,
                        bdf(tol, tol * 1e-2),
                        cfg.implicit_wall_limit,
                    ));
                }
            }
            "tr-bdf2" | "esdirk34" => {
                for &tol in &cfg.sdirk_tolerances {
                    let s = SdirkSettings {
                        rtol: tol,
                        atol: tol * 1e-2,
                        ..SdirkSettings::default()
                    };
                    let integ: Box<dyn Integrator> = if m == "tr-bdf2" {
                        Box::new(Sdirk::tr_bdf2(s))
                    } else {
                        Box::new(Sdirk::esdirk34(s))
                    };
                    runs.push((m.clone(), tol, integ, cfg.implicit_wall_limit));
                }
            }
            "rk4" => {
                for &f in &cfg.rk4_factors {
                    let dt = f * dx * dx / scene.physics.alpha;
                    runs.push((m.clone(), f, Box::new(Rk4::new(dt)), cfg.rk4_wall_limit));
                }
            }
            other => {
                return Err(format!(
                    "unknown method `{other}` (bdf, rk4, tr-bdf2, esdirk34)"
                ))
            }
        }
    }
    // seconds a whole RK4 run with step factor `f` takes, from a partial run's cost per step
    let rk4_seconds = |s: &Solved, f: f64| {
        let st = &s.outcome.stats;
        let dt = f * dx * dx / scene.physics.alpha;
        st.wall_seconds / st.steps.max(1) as f64 * ((t_end / dt).ceil() + times.len() as f64)
    };
    let mut entries = vec![];
    for (method, param, integ, limit) in runs {
        log(&format!("{}: {method} {param:e}", cfg.label));
        let mut best: Option<Solved> = None;
        if method == "rk4" {
            // a short probe measures the cost per step: a run that would overrun its limit is
            // reported from the probe (extrapolated) instead of spending the limit first, and a
            // probe that finished is the first timed run
            let probe = solve_setup(&setup, &y0, integ.as_ref(), &times, limit.min(RK4_PROBE_S));
            if !probe.timed_out || rk4_seconds(&probe, param) > limit {
                best = Some(probe);
            }
        }
        while best.as_ref().is_none_or(|b| {
            b.outcome.status.is_completed() && b.wall < cfg.repeat_below && b.repeats < cfg.repeats
        }) {
            let mut s = solve_setup(&setup, &y0, integ.as_ref(), &times, limit);
            s.repeats = best.as_ref().map_or(1, |b| b.repeats + 1);
            if best.as_ref().is_none_or(|b| s.wall < b.wall) {
                best = Some(s);
            } else if let Some(b) = best.as_mut() {
                b.repeats = s.repeats;
            }
        }
        let s = best.expect("at least one run");
        let (status, extrapolated, wall) = if let Some(t) = s.diverged_at {
            (format!("diverged at t = {t:.4e}"), false, s.wall)
        } else if s.timed_out && method == "rk4" {
            ("extrapolated".to_string(), true, rk4_seconds(&s, param))
        } else if s.timed_out {
            (
                format!("wall-time limit {limit:.0} s at t = {:.4e}", s.outcome.t),
                false,
                s.wall,
            )
        } else {
            (s.outcome.status.tag().to_string(), false, s.wall)
        };
        let (ef, er) = if status == "complete" {
            errors(&s)
        } else {
            (f64::NAN, f64::NAN)
        };
        entries.push(Entry {
            method,
            param,
            status,
            err_final: ef,
            err_rms: er,
            wall,
            extrapolated,
            solved: s,
        });
    }
    let mut res = CaseResult {
        name: cfg.label.clone(),
        title: format!("Work–precision: {}", cfg.label),
        bounds: vec![],
        metrics: vec![],
        tables: vec![],
        plots: vec![],
        notes: vec![],
    };
    let mut table = Table::new(
        &format!("converge_{}", cfg.label),
        &[
            "method",
            "rtol_or_rk4_factor",
            "status",
            "err_final_L1_over_V",
            "err_rms_L1_over_V",
            "wall_s",
            "wall_is",
            "steps",
            "rejected",
            "rhs",
            "jacobians",
            "lu",
            "newton_iters",
        ],
    );
    let r = &reference.outcome.stats;
    table.row(vec![
        Val::S("bdf (reference)".into()),
        Val::F(cfg.ref_tol),
        Val::S("complete".into()),
        Val::F(0.0),
        Val::F(0.0),
        Val::F(reference.wall),
        Val::S("measured, 1 run".into()),
        Val::I(r.steps),
        Val::I(r.error_test_failures),
        Val::I(r.rhs_evaluations),
        Val::I(r.jacobian_evaluations),
        Val::I(r.lu_factorisations),
        Val::I(r.newton_iterations),
    ]);
    let mut plot = Plot::new(
        &format!("converge_{}.png", cfg.label),
        &format!("Error vs wall time: {}", cfg.label),
        "wall seconds",
        "final-time L1 error / V",
    );
    plot.log_x = true;
    plot.log_y = true;
    plot.points = true;
    for m in &cfg.methods {
        let pts: Vec<(f64, f64)> = entries
            .iter()
            .filter(|e| &e.method == m && e.err_final.is_finite() && e.err_final > 0.0)
            .map(|e| (e.wall, e.err_final))
            .collect();
        if !pts.is_empty() {
            plot.series(m, pts);
        }
    }
    for e in &entries {
        let s = &e.solved.outcome.stats;
        table.row(vec![
            Val::S(e.method.clone()),
            Val::F(e.param),
            Val::S(e.status.clone()),
            Val::F(e.err_final),
            Val::F(e.err_rms),
            Val::F(e.wall),
            Val::S(if e.extrapolated {
                format!(
                    "EXTRAPOLATED ({} steps measured in {:.0} s)",
                    s.steps, e.solved.wall
                )
            } else if e.solved.repeats > 1 {
                format!("best of {}", e.solved.repeats)
            } else {
                "1 run".into()
            }),
            Val::I(s.steps),
            Val::I(s.error_test_failures),
            Val::I(s.rhs_evaluations),
            Val::I(s.jacobian_evaluations),
            Val::I(s.lu_factorisations),
            Val::I(s.newton_iterations),
        ]);
    }
    // run-time ratio RK4 / BDF at equal error
    let bdf_pts: Vec<(f64, f64)> = {
        let mut p: Vec<(f64, f64)> = entries
            .iter()
            .filter(|e| e.method == "bdf" && e.err_final.is_finite() && e.err_final > 0.0)
            .map(|e| (e.err_final, e.wall))
            .collect();
        p.sort_by(|a, b| b.0.total_cmp(&a.0));
        p
    };
    if !bdf_pts.is_empty() {
        for rk in entries
            .iter()
            .filter(|e| e.method == "rk4" && e.err_final.is_finite() && e.err_final > 0.0)
        {
            let target = rk.err_final;
            let (w, how) = bdf_wall_at(&bdf_pts, target);
            let ratio = rk.wall / w;
            res.metric(
                &format!("rk4_over_bdf_time_at_equal_error_factor{}", rk.param),
                ratio,
            );
            res.note(&format!(
                "Run-time ratio RK4/BDF at equal error: RK4 (factor {}) reached error {:.3e} in \
                 {:.2} s; BDF at that error: {:.3} s ({how}): ratio {:.1}.",
                rk.param, target, rk.wall, w, ratio
            ));
        }
    }
    res.note(&format!(
        "Scene: default with dx = {dx}, t_end = {t_end} ({} cells). Reference: BDF rtol = atol = {:e} \
         ({} steps, {:.1} s). Error norm: E = (Σ|Δh_u| + Σ|Δh_l|) Δx / V, V = {v:.4}; final = E(t_end), \
         rms = RMS of E over the {} log-spaced output times {:.3e} … {t_end}. BDF and SDIRK atol = rtol/100. \
         Timing: best of {} for runs under {} s, else one run; another job may have shared the 2 \
         cores, inflating wall times.",
        setup.solved_grid().cells(),
        cfg.ref_tol,
        r.steps,
        reference.wall,
        times.len(),
        times[0],
        cfg.repeats,
        cfg.repeat_below
    ));
    res.tables.push(table);
    res.plots.push(plot);
    Ok(res)
}

/// BDF wall time at error `target` by log–log interpolation over `(error, wall)` points sorted
/// by decreasing error; clamps to the nearest end and says so.
fn bdf_wall_at(pts: &[(f64, f64)], target: f64) -> (f64, String) {
    if target >= pts[0].0 {
        return (
            pts[0].1,
            "its loosest tolerance is already at least as accurate".into(),
        );
    }
    for w in pts.windows(2) {
        let ((e0, w0), (e1, w1)) = (w[0], w[1]);
        if target <= e0 && target >= e1 {
            let s = (target.ln() - e0.ln()) / (e1.ln() - e0.ln());
            return (
                (w0.ln() + s * (w1.ln() - w0.ln())).exp(),
                "log–log interpolation".into(),
            );
        }
    }
    let last = pts[pts.len() - 1];
    (
        last.1,
        "RK4 is more accurate than every BDF run; BDF time of its tightest tolerance, so the \
         ratio is an upper bound"
            .into(),
    )
}
