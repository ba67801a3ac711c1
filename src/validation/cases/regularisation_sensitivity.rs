//! Case 8: sensitivity to the regularisation constants, the yield smoothing δ and the film:
//! the default constants must be converged (changing them changes the profile and the
//! trapped fraction little).

use super::Case;
use crate::model::UniformModel;
use crate::run::{integrator, Setup};
use crate::scene::Scene;
use crate::validation::common::{completed, l1_distance, scene_for, solve, Solved};
use crate::validation::report::{CaseResult, Table, Val};
use levee_solvers::Integrator;

/// State with the film removed from the liquid (for comparisons across films).
fn minus_film(y: &[f64], film: f64) -> Vec<f64> {
    let (u, l) = UniformModel::unpack(y);
    let u: Vec<f64> = u.iter().map(|v| v - film).collect();
    UniformModel::pack(&u, &l)
}

/// Run the case.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let deltas = case.f64s("deltas")?;
    let films = case.f64s("films")?;
    let t_profile = case.f64("t_profile")?;
    let base = scene_for(case, &[])?;
    let times = vec![t_profile, base.t_end];
    let run = |extra: Vec<String>| -> Result<(Scene, Setup, Solved), String> {
        let scene = scene_for(case, &extra)?;
        let integ: Box<dyn Integrator> = integrator(&scene, scene.dx());
        let (setup, s) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
        completed("regularisation", &s)?;
        Ok((scene, setup, s))
    };
    let (bs, bsetup, b) = run(vec![])?;
    let v = bsetup.initial.deposit_volume;
    let dx = bs.dx();
    let base_tf = bsetup.diagnostics(&bs, &b.states[1]).trapped_fraction;
    let mut table = Table::new(
        "regularisation",
        &[
            "delta",
            "film",
            "L1_change_t_profile_over_V",
            "trapped_fraction_t_end",
            "trapped_change",
            "steps",
            "wall_s",
        ],
    );
    table.row(vec![
        Val::F(bs.regularisation.delta),
        Val::F(bs.regularisation.film),
        Val::F(0.0),
        Val::F(base_tf),
        Val::F(0.0),
        Val::I(b.stats().steps),
        Val::F(b.wall),
    ]);
    let mut variants: Vec<Vec<String>> = deltas
        .iter()
        .filter(|&&d| d != bs.regularisation.delta)
        .map(|d| vec![format!("regularisation.delta={d}")])
        .collect();
    variants.extend(
        films
            .iter()
            .filter(|&&f| f != bs.regularisation.film)
            .map(|f| vec![format!("regularisation.film={f}")]),
    );
    let mut res = CaseResult::new(case);
    let (mut worst_l1, mut worst_tf) = (0.0f64, 0.0f64);
    for extra in variants {
        let (sc, setup, s) = run(extra)?;
        let film = sc.regularisation.film;
        let d = l1_distance(
            &minus_film(&s.states[0], film),
            &minus_film(&b.states[0], bs.regularisation.film),
            dx,
        ) / v;
        let tf = setup.diagnostics(&sc, &s.states[1]).trapped_fraction;
        worst_l1 = worst_l1.max(d);
        worst_tf = worst_tf.max((tf - base_tf).abs());
        let which = if sc.regularisation.delta != bs.regularisation.delta {
            format!("delta{:e}", sc.regularisation.delta)
        } else {
            format!("film{film:e}")
        };
        res.metric(&format!("profile_change_{which}"), d);
        res.metric(&format!("trapped_change_{which}"), (tf - base_tf).abs());
        table.row(vec![
            Val::F(sc.regularisation.delta),
            Val::F(film),
            Val::F(d),
            Val::F(tf),
            Val::F(tf - base_tf),
            Val::I(s.stats().steps),
            Val::F(s.wall),
        ]);
    }
    res.note(&format!(
        "Default scene with `{}` (dx = {dx}, t_end = {}); each row changes one constant from the \
         baseline (first row). Profile change at t = {t_profile}: (Σ|Δ(h_u − film)| + Σ|Δh_l|) Δx / V. \
         The bounds ask that the default constants be converged: a sharper yield (smaller δ) or \
         a thinner or thicker film changes little; the coarser δ is reported, not bounded (it \
         is the accuracy a user buys fewer steps with).",
        case.set.join(" "),
        bs.t_end
    ));
    res.metric("max_profile_change", worst_l1);
    res.metric("max_trapped_change", worst_tf);
    res.tables.push(table);
    Ok(res)
}
