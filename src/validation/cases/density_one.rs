//! Density ratio 1 reproduces the paper's model. At `r = 1` exactly the face flux takes the
//! paper's closed form (2.11)–(2.12), the code path of every run before the density ratio
//! existed, so the default runs are unchanged to the bit (shown against a build of the
//! previous version in docs/results.md). This case checks the other path against it: the
//! quadrature flux at `r = 1 + ε` (ε = 1e-12, physically the same model) at the faces of real
//! states, and whole runs at `r = 1 + ε` against `r = 1` on the uniform grid and on the
//! moving mesh, to the runs' own tolerance.

use super::Case;
use crate::model::Discretisation;
use crate::run::{integrator, Setup};
use crate::validation::common::{completed, scene_for, solve};
use crate::validation::report::{CaseResult, Table, Val};
use levee_solvers::Recorder;

/// Largest difference of two runs' layers over the output times, relative to the largest
/// thickness (the states are whole-domain uniform ones).
fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let scale = a.iter().flatten().fold(0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0f64, f64::max)
        / scale
}

/// Run the case.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let eps = case.f64("epsilon")?;
    let general = format!("physics.density_ratio={}", 1.0 + eps);
    let mut res = CaseResult::new(case);
    let mut table = Table::new(
        "density_one",
        &["mesh", "steps_r1", "steps_r1_plus_eps", "max_rel_diff"],
    );
    // uniform grid: the runs and the face fluxes at their states
    let scene = scene_for(case, &[])?;
    let times = scene.output_times();
    let integ = integrator(&scene, scene.dx());
    let (setup, a) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
    completed("density_one r = 1", &a)?;
    let scene_e = scene_for(case, std::slice::from_ref(&general))?;
    let (setup_e, b) = solve(&scene_e, integ.as_ref(), &times, 7200.0)?;
    completed("density_one r = 1 + eps", &b)?;
    let (Discretisation::Uniform(m1), Discretisation::Uniform(me)) =
        (&setup.discretisation, &setup_e.discretisation)
    else {
        return Err("density_one: expected the uniform grid".into());
    };
    // per layer: the largest |ΔQ| and |Q| over every face of every output state (the run's
    // flux scale), and the worst ratio within one state; the latter is reported, not bounded:
    // where the whole bed creeps (|μ| ≪ μ_s) the quadrature integrates F_δ's two terms
    // R(μ − μ_s) and R(−μ − μ_s) ≈ δ/(4μ_s) separately and subtracts, so a state whose fluxes
    // are all of creep size (~1e-17) loses digits that no run can see
    let (mut diff, mut scale, mut per_state) = ([0f64; 2], [0f64; 2], 0f64);
    for y in &a.states {
        let ((u1, l1), (ue, le)) = (m1.fluxes(y), me.fluxes(y));
        for (k, (p, q)) in [(&u1, &ue), (&l1, &le)].into_iter().enumerate() {
            let sc = p.iter().fold(0f64, |m, v| m.max(v.abs()));
            let d = p.iter().zip(q).fold(0f64, |m, (x, y)| m.max((x - y).abs()));
            diff[k] = diff[k].max(d);
            scale[k] = scale[k].max(sc);
            if sc > 0.0 {
                per_state = per_state.max(d / sc);
            }
        }
    }
    let flux_diff = (diff[0] / scale[0]).max(diff[1] / scale[1]);
    let uniform = max_diff(&a.states, &b.states);
    table.row(vec![
        Val::S("uniform".into()),
        Val::I(a.stats().steps),
        Val::I(b.stats().steps),
        Val::F(uniform),
    ]);
    // the moving mesh, through the whole-domain states its runs hand to observers
    let moving_set = ["domain.mesh=\"moving\"".to_string()];
    let mut moving = vec![];
    for extra in [vec![], vec![general.clone()]] {
        let set: Vec<String> = moving_set.iter().cloned().chain(extra).collect();
        let scene = scene_for(case, &set)?;
        let setup = Setup::new(&scene).map_err(|e| e.to_string())?;
        let mut rec = Recorder::default();
        let out = setup.integrate(&scene, &times, &mut rec);
        if !out.status.is_completed() {
            return Err(format!("density_one moving mesh: {}", out.status));
        }
        let full: Vec<Vec<f64>> = rec.states.iter().map(|y| setup.expand(y)).collect();
        moving.push((out.stats.steps, full));
    }
    let moving_diff = max_diff(&moving[0].1, &moving[1].1);
    table.row(vec![
        Val::S("moving".into()),
        Val::I(moving[0].0),
        Val::I(moving[1].0),
        Val::F(moving_diff),
    ]);
    res.note(&format!(
        "Default scene with `{}`, rtol = {:e}: the quadrature flux at r = 1 + {eps:e} against \
         the closed form at r = 1, at every face of every output state of the uniform run \
         (per layer, max |ΔQ| over the run's max |Q|; `flux_rel_diff_per_state`, reported only, \
         is the worst ratio within one state, which round-off dominates in states where the \
         whole bed creeps and every flux is ~1e-17), and whole runs at r = 1 + {eps:e} against r = 1 \
         (max over outputs and cells of |Δh| over max h, on the output grid). The run \
         difference is the BDF error control's response to a perturbation of the right-hand \
         side at round-off level, so it is bounded by the tolerance, not by round-off.",
        case.set.join(" "),
        scene.solver.rtol
    ));
    res.metric("flux_rel_diff", flux_diff);
    res.metric("flux_rel_diff_per_state", per_state);
    res.metric("uniform_run_rel_diff", uniform);
    res.metric("moving_run_rel_diff", moving_diff);
    res.metric("uniform_steps_r1", a.stats().steps as f64);
    res.metric(
        "uniform_steps_ratio",
        b.stats().steps as f64 / a.stats().steps as f64,
    );
    res.tables.push(table);
    Ok(res)
}
