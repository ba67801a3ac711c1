//! Case 6: BDF against fixed-step RK4 (the paper's method) on one grid, with RK4's own error
//! measured by halving its step, to tell which method a difference belongs to.

use super::Case;
use crate::run::integrator;
use crate::validation::common::{completed, l1_distance, scene_for, solve, solve_setup, Solved};
use crate::validation::report::{CaseResult, Table, Val};
use levee_solvers::Rk4;

/// Run the case.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let times = case.f64s("times")?;
    let factors = case.f64s("rk4_factors")?;
    let wall = case.f64("rk4_wall_limit")?;
    let scene = scene_for(case, &[])?;
    let dx = scene.dx();
    let alpha = scene.physics.alpha;
    let integ = integrator(&scene, dx);
    let (setup, b) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
    completed("bdf_vs_rk4 (bdf)", &b)?;
    let v = setup.initial.deposit_volume;
    let mut res = CaseResult::new(case);
    let mut table = Table::new(
        "bdf_vs_rk4",
        &[
            "rk4_factor",
            "dt",
            "status",
            "t_reached_or_diverged",
            "t",
            "L1_diff_over_V",
            "max_abs_diff",
            "rk4_steps",
            "rk4_wall_s",
            "bdf_steps",
            "bdf_wall_s",
        ],
    );
    // the previous (larger) step's run, to measure RK4's own error by step halving
    let mut previous: Option<(f64, Solved)> = None;
    for &f in &factors {
        let dt = f * dx * dx / alpha;
        let rk = Rk4::new(dt);
        let r = solve_setup(&setup, &setup.y0(), &rk, &times, wall);
        if let Some((fp, p)) = &previous {
            for (k, &t) in r.times.iter().enumerate() {
                if let Some(yp) = p.at(t) {
                    let d = l1_distance(&r.states[k], yp, dx) / v;
                    res.metric(&format!("rk4_self_diff_factor{fp}_vs_{f}_t{t}"), d);
                }
            }
        }
        let status = if let Some(td) = r.diverged_at {
            res.metric(&format!("diverged_at_factor{f}"), td);
            "diverged".to_string()
        } else if r.timed_out {
            "wall-time limit".to_string()
        } else {
            r.outcome.status.tag().to_string()
        };
        let reached = r.diverged_at.unwrap_or(r.outcome.t);
        if r.times.is_empty() {
            table.row(vec![
                Val::F(f),
                Val::F(dt),
                Val::S(status.clone()),
                Val::F(reached),
                Val::S("-".into()),
                Val::S("-".into()),
                Val::S("-".into()),
                Val::I(r.stats().steps),
                Val::F(r.wall),
                Val::I(b.stats().steps),
                Val::F(b.wall),
            ]);
        }
        for (k, &t) in r.times.iter().enumerate() {
            let Some(yb) = b.at(t) else { continue };
            let d = l1_distance(&r.states[k], yb, dx) / v;
            let m = r.states[k]
                .iter()
                .zip(yb)
                .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
            res.metric(&format!("l1_diff_factor{f}_t{t}"), d);
            table.row(vec![
                Val::F(f),
                Val::F(dt),
                Val::S(status.clone()),
                Val::F(reached),
                Val::F(t),
                Val::F(d),
                Val::F(m),
                Val::I(r.stats().steps),
                Val::F(r.wall),
                Val::I(b.stats().steps),
                Val::F(b.wall),
            ]);
        }
        previous = Some((f, r));
    }
    res.note(&format!(
        "Scene: default with `{}` (dx = {dx}); BDF at the scene's rtol = {:e}, atol = {:e}. RK4 \
         with dt = factor·dx²/α (paper: 0.25); a run counts as diverged when some |y| exceeds \
         1e3 or is not finite. Difference: (Σ|Δh_u| + Σ|Δh_l|) Δx / V at each output time. \
         `rk4_self_diff_factorA_vs_B_t*` is the same difference between the RK4 runs with \
         factors A and B (B = A/2): RK4's own error at factor A, for telling which method a \
         BDF–RK4 difference belongs to.",
        case.set.join(" "),
        scene.solver.rtol,
        scene.solver.atol
    ));
    res.tables.push(table);
    Ok(res)
}
