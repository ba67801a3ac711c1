//! Density ratio: each layer's volume is conserved to round-off and the thicknesses stay
//! non-negative over whole runs at `r ≠ 1`, as the finite-volume form guarantees whatever the
//! face fluxes are — a check that the new flux is wired in conservatively (both sides of a
//! face use the same gradients), including at r > 1 where the run is ill posed.

use super::Case;
use crate::run::integrator;
use crate::validation::common::{completed, scene_for, solve};
use crate::validation::report::{CaseResult, Table, Val};

/// Run the case: one run per density ratio of `ratios`.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let ratios = case.f64s("ratios")?;
    let mut table = Table::new(
        "density_conservation",
        &[
            "r",
            "mass_u_rel_change",
            "mass_l_rel_change",
            "min_h_u",
            "min_h_l",
            "illposed_length_max",
            "steps",
        ],
    );
    let mut res = CaseResult::new(case);
    let (mut du, mut dl, mut mu, mut ml) = (0f64, 0f64, f64::INFINITY, f64::INFINITY);
    for &r in &ratios {
        let scene = scene_for(case, &[format!("physics.density_ratio={r}")])?;
        let times = scene.output_times();
        let integ = integrator(&scene, scene.dx());
        let (setup, s) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
        completed(&format!("density conservation r = {r}"), &s)?;
        let d0 = setup.diagnostics(&scene, &setup.y0());
        let (mut cu, mut cl, mut nu, mut nl, mut ill) =
            (0f64, 0f64, f64::INFINITY, f64::INFINITY, 0f64);
        for y in &s.states {
            let d = setup.diagnostics(&scene, y);
            cu = cu.max(((d.mass_u - d0.mass_u) / d0.mass_u).abs());
            cl = cl.max(((d.mass_l - d0.mass_l) / d0.mass_l).abs());
            nu = nu.min(d.min_h_u);
            nl = nl.min(d.min_h_l);
            ill = ill.max(d.illposed_length);
        }
        table.row(vec![
            Val::F(r),
            Val::F(cu),
            Val::F(cl),
            Val::F(nu),
            Val::F(nl),
            Val::F(ill),
            Val::I(s.stats().steps),
        ]);
        res.metric(&format!("illposed_length_max_r{r}"), ill);
        du = du.max(cu);
        dl = dl.max(cl);
        mu = mu.min(nu);
        ml = ml.min(nl);
    }
    res.note(&format!(
        "Default scene with `{}` (uniform grid) at r = {ratios:?}: max over outputs of the \
         relative change of each layer's volume Σh Δx (film included), the smallest \
         thicknesses, and the largest ill-posed length (0 for r ≤ 1).",
        case.set.join(" ")
    ));
    res.metric("mass_u_rel_change", du);
    res.metric("mass_l_rel_change", dl);
    res.metric("min_h_u", mu);
    res.metric("min_h_l", ml);
    res.tables.push(table);
    Ok(res)
}
