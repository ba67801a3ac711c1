//! Cases 2–8 and the suite runner.

use super::cases::{Case, Mode};
use super::common::{completed, l1_distance, restrict, scene_for, solve, Solved};
use super::huppert;
use super::jacobian::jacobian;
use super::plots::Plot;
use super::report::{CaseResult, Table, Val};
use crate::model::TwoLayerModel;
use crate::run::{integrator, Setup};
use crate::scene::Scene;
use levee_solvers::{Integrator, Rk4};

/// The suite's runs in report order, by case name (`conservation` also reports `symmetry`;
/// `converged_alpha` runs only in the full mode, see [`super::cases::runs_in`]).
pub const SUITE: [&str; 10] = [
    "huppert",
    "huppert_axisym",
    "stage1",
    "conservation",
    "conservation_axisym",
    "jacobian",
    "bdf_vs_rk4",
    "grid",
    "regularisation",
    "converged_alpha",
];

/// Run one case of [`SUITE`] in `mode`.
pub fn run_case(name: &str, mode: Mode) -> Result<Vec<CaseResult>, String> {
    if !super::cases::runs_in(name, mode) && SUITE.contains(&name) {
        return Err(format!(
            "validation case `{name}` runs only in the full mode (levee validate --full)"
        ));
    }
    let case = Case::load(name, mode)?;
    match name {
        "huppert" | "huppert_axisym" => Ok(vec![huppert::run(&case)?]),
        "stage1" => Ok(vec![stage1(&case)?]),
        "conservation" => conservation_and_symmetry(&case, &Case::load("symmetry", mode)?),
        "conservation_axisym" => Ok(vec![super::axisym::run(&case)?]),
        "jacobian" => Ok(vec![jacobian(&case)?]),
        "bdf_vs_rk4" => Ok(vec![bdf_vs_rk4(&case)?]),
        "grid" => Ok(vec![grid(&case)?]),
        "regularisation" => Ok(vec![regularisation(&case)?]),
        "converged_alpha" => Ok(vec![super::converged::run(&case)?]),
        other => Err(format!(
            "no validation case `{other}` (cases: {})",
            SUITE.join(", ")
        )),
    }
}

/// [`run_case`] with progress and every metric on `log`; returns the results and wall seconds.
pub fn run_case_logged(
    name: &str,
    mode: Mode,
    log: &mut dyn FnMut(&str),
) -> Result<(Vec<CaseResult>, f64), String> {
    log(&format!("case {name} ..."));
    let clock = std::time::Instant::now();
    let results = run_case(name, mode)?;
    let seconds = clock.elapsed().as_secs_f64();
    log(&format!("case {name}: {seconds:.1} s"));
    for res in &results {
        for (m, v) in &res.metrics {
            log(&format!("  {}: {m} = {v:e}", res.name));
        }
    }
    Ok((results, seconds))
}

/// Every case of `mode`, in order. A case that cannot run becomes an error.
pub fn run_suite(mode: Mode, log: &mut dyn FnMut(&str)) -> Result<Vec<CaseResult>, String> {
    let mut out = vec![];
    for name in SUITE.into_iter().filter(|n| super::cases::runs_in(n, mode)) {
        out.extend(run_case_logged(name, mode, log)?.0);
    }
    Ok(out)
}

/// State with the film removed from the liquid (for comparisons across films).
fn minus_film(y: &[f64], film: f64) -> Vec<f64> {
    let (u, l) = TwoLayerModel::unpack(y);
    let u: Vec<f64> = u.iter().map(|v| v - film).collect();
    TwoLayerModel::pack(&u, &l)
}

/// Case 2: the quasi-static stage-1 shape (3.1).
fn stage1(case: &Case) -> Result<CaseResult, String> {
    let mus = case.f64s("mu_s")?;
    let times = case.f64s("times")?;
    let t_report = case.f64("t_report")?;
    let mut res = CaseResult::new(case);
    let mut table = Table::new(
        "stage1",
        &[
            "mu_s",
            "t",
            "x_f",
            "max_dev_H",
            "max_dev_H_inner",
            "L1_dev_over_V",
            "wall_s",
        ],
    );
    let mut dev_plot = Plot::new(
        "stage1_deviation.png",
        "Stage 1: max abs(H - (3.1)) against time",
        "t",
        "max deviation",
    );
    dev_plot.log_x = true;
    dev_plot.log_y = true;
    dev_plot.points = true;
    let mut prof = Plot::new(
        "stage1_profile.png",
        "Stage 1: H at t_report against (3.1)",
        "x",
        "H",
    );
    for &mu in &mus {
        let scene = scene_for(case, &[format!("physics.mu_s={mu}")])?;
        let integ = integrator(&scene, scene.dx());
        let (setup, solved) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
        completed("stage1", &solved)?;
        let v = setup.initial.deposit_volume;
        let xf = (v / mu).sqrt();
        let x = &setup.model.grid.x;
        let dx = setup.model.grid.dx;
        let bed = scene.bed.thickness;
        let shape = |x: f64| bed + (mu * (xf - (x - scene.deposit.centre).abs())).max(0.0);
        let mut pts = vec![];
        for (k, &t) in solved.times.iter().enumerate() {
            let (u, l) = TwoLayerModel::unpack(&solved.states[k]);
            let film = scene.regularisation.film;
            let h: Vec<f64> = u.iter().zip(&l).map(|(a, b)| a - film + b).collect();
            let dev: Vec<f64> = x
                .iter()
                .zip(&h)
                .map(|(&x, &h)| (h - shape(x)).abs())
                .collect();
            let max_dev = dev.iter().fold(0.0f64, |a, &b| a.max(b));
            let inner = x
                .iter()
                .zip(&dev)
                .filter(|(x, _)| (**x - scene.deposit.centre).abs() < 0.5 * xf)
                .fold(0.0f64, |a, (_, &b)| a.max(b));
            let l1 = dev.iter().sum::<f64>() * dx / v;
            table.row(vec![
                Val::F(mu),
                Val::F(t),
                Val::F(xf),
                Val::F(max_dev),
                Val::F(inner),
                Val::F(l1),
                Val::F(solved.wall),
            ]);
            pts.push((t, max_dev));
            if (t - t_report).abs() < 1e-9 * t_report {
                res.metric(&format!("max_dev_mu{mu}"), max_dev);
                res.metric(&format!("inner_dev_mu{mu}"), inner);
                if (mu - 0.25).abs() < 1e-12 {
                    prof.series(
                        &format!("levee, mu_s = {mu}, t = {t}"),
                        x.iter().copied().zip(h.iter().copied()).collect(),
                    );
                    prof.series("(3.1)", x.iter().map(|&x| (x, shape(x))).collect());
                }
            }
        }
        let best =
            pts.iter().copied().fold(
                (f64::NAN, f64::INFINITY),
                |a, b| {
                    if b.1 < a.1 {
                        b
                    } else {
                        a
                    }
                },
            );
        res.metric(&format!("min_dev_over_time_mu{mu}"), best.1);
        res.metric(&format!("t_of_min_dev_mu{mu}"), best.0);
        dev_plot.series(&format!("mu_s = {mu}"), pts);
    }
    res.note(&format!(
        "Default scene (triangular deposit, V = 1) with `{}`; BDF at the scene's tolerances. \
         Deviation: max over all x of |H − H_(3.1)|, H_(3.1) = 1 + μ_s (x_f − |x|)_+, x_f = √(V/μ_s); \
         `max_dev_H_inner` is the max over |x| < x_f/2. The table also scans t to show whether \
         (3.1) is approached as a plateau (`min_dev_over_time` and its time).",
        case.set.join(" ")
    ));
    res.tables.push(table);
    res.plots.push(prof);
    res.plots.push(dev_plot);
    Ok(res)
}

/// Cases 3 and 4: conservation, positivity and symmetry over one run.
fn conservation_and_symmetry(case: &Case, sym: &Case) -> Result<Vec<CaseResult>, String> {
    let scene = scene_for(case, &[])?;
    let times = scene.output_times();
    let integ = integrator(&scene, scene.dx());
    let (setup, solved) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
    completed("conservation", &solved)?;
    let y0 = setup.y0();
    let d0 = setup.diagnostics(&scene, &y0);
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
    let n = setup.model.cells();
    for (k, &t) in solved.times.iter().enumerate() {
        let y = &solved.states[k];
        let d = setup.diagnostics(&scene, y);
        let cu = (d.mass_u - d0.mass_u) / d0.mass_u;
        let cl = (d.mass_l - d0.mass_l) / d0.mass_l;
        let (u, l) = TwoLayerModel::unpack(y);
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
    let tight = super::common::solve_setup(&setup, &y0, tight_integ.as_ref(), &times, 7200.0);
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

/// Case 6: BDF against fixed-step RK4 on one grid.
fn bdf_vs_rk4(case: &Case) -> Result<CaseResult, String> {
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
    let mut previous: Option<(f64, super::common::Solved)> = None;
    for &f in &factors {
        let dt = f * dx * dx / alpha;
        let rk = Rk4::new(dt);
        let r = super::common::solve_setup(&setup, &setup.y0(), &rk, &times, wall);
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

/// Case 7: grid convergence of the BDF solution.
fn grid(case: &Case) -> Result<CaseResult, String> {
    let grids = case.f64s("grids")?;
    let times = case.f64s("times")?;
    let mut runs = vec![];
    let mut table = Table::new(
        "grid_runs",
        &["dx", "cells", "t", "trapped_fraction", "steps", "wall_s"],
    );
    for &dx in &grids {
        let scene = scene_for(case, &[format!("domain.dx={dx}")])?;
        let integ = integrator(&scene, dx);
        let (setup, s) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
        completed("grid", &s)?;
        let v = setup.initial.deposit_volume;
        let mut tf = vec![];
        for (k, &t) in s.times.iter().enumerate() {
            let d = setup.diagnostics(&scene, &s.states[k]);
            tf.push(d.trapped_fraction);
            table.row(vec![
                Val::F(dx),
                Val::I(setup.model.cells() as u64),
                Val::F(t),
                Val::F(d.trapped_fraction),
                Val::I(s.stats().steps),
                Val::F(s.wall),
            ]);
        }
        runs.push((dx, v, s, tf));
    }
    let mut res = CaseResult::new(case);
    let mut diffs = Table::new(
        "grid_convergence",
        &[
            "t",
            "dx_coarse",
            "dx_fine",
            "L1_diff_over_V",
            "observed_order",
        ],
    );
    let mut rich = Table::new(
        "grid_richardson",
        &[
            "t",
            "trapped_fraction_finest",
            "order_used",
            "richardson_estimate",
            "richardson_correction",
        ],
    );
    for (ti, &t) in times.iter().enumerate() {
        let mut prev: Option<f64> = None;
        let mut orders = vec![];
        for w in runs.windows(2) {
            let (c, f) = (&w[0], &w[1]);
            let d = l1_distance(&c.2.states[ti], &restrict(&f.2.states[ti], 2), c.0) / c.1;
            let p = prev.map(|pd| (pd / d).log2());
            if let Some(p) = p {
                orders.push(p);
            }
            diffs.row(vec![
                Val::F(t),
                Val::F(c.0),
                Val::F(f.0),
                Val::F(d),
                p.map_or(Val::S("-".into()), Val::F),
            ]);
            res.metric(&format!("l1_diff_t{t}_dx{}", f.0), d);
            prev = Some(d);
        }
        if let Some(&p) = orders.last() {
            res.metric(&format!("order_t{t}"), p);
        }
        let n = runs.len();
        if n >= 2 {
            let (f2, f1) = (runs[n - 2].3[ti], runs[n - 1].3[ti]);
            // order from the trapped fractions themselves when three grids agree in sign
            let p_tf = if n >= 3 {
                let f3 = runs[n - 3].3[ti];
                let r = (f3 - f2) / (f2 - f1);
                (r > 1.0).then(|| r.log2())
            } else {
                None
            };
            let p = p_tf
                .or(orders.last().copied().filter(|p| *p > 0.0))
                .unwrap_or(1.0);
            let corr = (f1 - f2) / (2f64.powf(p) - 1.0);
            rich.row(vec![
                Val::F(t),
                Val::F(f1),
                Val::F(p),
                Val::F(f1 + corr),
                Val::F(corr),
            ]);
            res.metric(&format!("trapped_richardson_t{t}"), f1 + corr);
            res.metric(&format!("trapped_correction_t{t}"), corr.abs());
        }
    }
    res.note(&format!(
        "Default scene with `{}`, BDF at the scene's tolerances, grids dx = {:?}. Differences \
         between successive grids: the fine state restricted to the coarse grid (pair averages), \
         (Σ|Δh_u| + Σ|Δh_l|) Δx_coarse / V; observed order p = log2(d_coarse/d_fine). Richardson: \
         f + (f − f_coarse)/(2^p − 1), p from the three finest trapped fractions when they converge \
         monotonically, else the L1 order.",
        case.set.join(" "),
        grids
    ));
    res.tables.push(table);
    res.tables.push(diffs);
    res.tables.push(rich);
    Ok(res)
}

/// Case 8: sensitivity to the regularisation constants.
fn regularisation(case: &Case) -> Result<CaseResult, String> {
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
