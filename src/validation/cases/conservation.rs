//! Cases 3 and 4: conservation of both layers' volumes, positivity and mirror symmetry over
//! one run of a symmetric deposit, the asymmetry set against the run's own error.

use super::Case;
use crate::model::UniformModel;
use crate::run::integrator;
use crate::validation::common::{completed, scene_for, solve, solve_setup};
use crate::validation::report::CaseResult;
use crate::validation::report::{Table, Val};

/// Run the conservation case `case` and, on the same run, the symmetry case `sym`.
pub fn run(case: &Case, sym: &Case) -> Result<Vec<CaseResult>, String> {
    let scene = scene_for(case, &[])?;
    let times = scene.output_times();
    let integ = integrator(&scene, scene.dx());
    let (setup, solved) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
    completed("conservation", &solved)?;
    let y0 = setup.y0();
    let d0 = setup.diagnostics(&scene, &setup.expand(&y0));
    let (mut du, mut dl, mut min_u, mut min_l, mut asym) =
        (0.0f64, 0.0f64, f64::INFINITY, f64::INFINITY, 0.0f64);
    let mut table = Table::new(
        "conservation",
        &[
            "t",
            "mass_u_rel_change",
            "mass_l_rel_change",
            "min_h_u",
            "min_h_l",
            "max_asymmetry",
        ],
    );
    let n = setup.grid.cells();
    for (k, &t) in solved.times.iter().enumerate() {
        let y = &solved.states[k];
        let d = setup.diagnostics(&scene, y);
        let cu = (d.mass_u - d0.mass_u) / d0.mass_u;
        let cl = (d.mass_l - d0.mass_l) / d0.mass_l;
        let (u, l) = UniformModel::unpack(y);
        let a = (0..n)
            .map(|j| (u[j] - u[n - 1 - j]).abs().max((l[j] - l[n - 1 - j]).abs()))
            .fold(0.0f64, f64::max);
        du = du.max(cu.abs());
        dl = dl.max(cl.abs());
        min_u = min_u.min(d.min_h_u);
        min_l = min_l.min(d.min_h_l);
        asym = asym.max(a);
        table.row(vec![
            Val::F(t),
            Val::F(cu),
            Val::F(cl),
            Val::F(d.min_h_u),
            Val::F(d.min_h_l),
            Val::F(a),
        ]);
    }
    let mut res = CaseResult::new(case);
    res.note(&format!(
        "Default scene with `{}` to t = {} ({} outputs; dx = {}); {} steps, {:.1} s. Relative \
         mass change = max over outputs of |Σh Δx − Σh₀ Δx| / Σh₀ Δx per layer (film included).",
        case.set.join(" "),
        scene.t_end,
        solved.times.len(),
        scene.dx(),
        solved.stats().steps,
        solved.wall
    ));
    res.metric("mass_u_rel_change", du);
    res.metric("mass_l_rel_change", dl);
    res.metric("min_h_u", min_u);
    res.metric("min_h_l", min_l);
    res.metric("wall_s", solved.wall);
    res.tables.push(table);
    // the run's own error, estimated against the same run at 100x tighter tolerances: the
    // scale a round-off asymmetry (LU elimination runs left to right) is to be compared with
    let tight_scene = scene_for(
        case,
        &[
            format!("solver.rtol={:e}", scene.solver.rtol / 100.0),
            format!("solver.atol={:e}", scene.solver.atol / 100.0),
        ],
    )?;
    let tight_integ = integrator(&tight_scene, tight_scene.dx());
    let tight = solve_setup(&setup, &y0, tight_integ.as_ref(), &times, 7200.0);
    completed("symmetry (tight reference)", &tight)?;
    let error = solved
        .states
        .iter()
        .zip(&tight.states)
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        })
        .fold(0.0f64, f64::max);
    let mut s = CaseResult::new(sym);
    s.note(&format!(
        "Same run as the conservation case (symmetric triangle deposit on a grid symmetric about \
         x = 0): max over outputs and cells of |h(x) − h(−x)| for both layers, {asym:.3e}, \
         against the run's own error, max over outputs and cells of |h − h_tight| with h_tight \
         the same run at rtol/100 and atol/100 ({} steps), {error:.3e}. The discrete operator \
         is mirror-symmetric; round-off (the LU eliminates left to right) breaks the symmetry, \
         and the yield and front switches turn a tiny asymmetry into a difference in when a \
         cell switches on each side, so the asymmetry is bounded by the run's error, not by \
         round-off.",
        tight.stats().steps
    ));
    s.metric("max_asymmetry", asym);
    s.metric("max_error_estimate", error);
    s.metric("asymmetry_over_error", asym / error.max(f64::MIN_POSITIVE));
    Ok(vec![res, s])
}
