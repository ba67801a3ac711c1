//! Case 7: grid convergence of the BDF solution: differences between successive grids, the
//! observed order, and the Richardson estimate of the trapped fraction.

use super::Case;
use crate::run::integrator;
use crate::validation::common::{completed, l1_distance, restrict, scene_for, solve};
use crate::validation::report::{CaseResult, Table, Val};

/// Run the case.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let grids = case.f64s("grids")?;
    let times = case.f64s("times")?;
    let mut runs = vec![];
    let mut res_tv = vec![];
    // tables named after the case (`grid_runs` for `grid`)
    let name = case.name.as_str();
    let mut table = Table::new(
        &format!("{name}_runs"),
        &[
            "dx",
            "cells",
            "t",
            "trapped_fraction",
            "tv_h_l",
            "illposed_length",
            "steps",
            "wall_s",
        ],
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
            // total variation of the bed: grid-scale oscillations (an ill-posed run's) make
            // it grow under refinement instead of converging
            let (_, h_l) = crate::model::UniformModel::unpack(&s.states[k]);
            let tv: f64 = h_l.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
            res_tv.push((t, dx, tv));
            table.row(vec![
                Val::F(dx),
                Val::I(setup.grid.cells() as u64),
                Val::F(t),
                Val::F(d.trapped_fraction),
                Val::F(tv),
                Val::F(d.illposed_length),
                Val::I(s.stats().steps),
                Val::F(s.wall),
            ]);
        }
        runs.push((dx, v, s, tf));
    }
    let mut res = CaseResult::new(case);
    for &(t, dx, tv) in &res_tv {
        res.metric(&format!("tv_h_l_t{t}_dx{dx}"), tv);
    }
    for &t in &times {
        let tvs: Vec<f64> = res_tv.iter().filter(|r| r.0 == t).map(|r| r.2).collect();
        if let (Some(a), Some(b)) = (tvs.first(), tvs.last()) {
            res.metric(&format!("tv_ratio_finest_coarsest_t{t}"), b / a);
        }
    }
    let mut diffs = Table::new(
        &format!("{name}_convergence"),
        &[
            "t",
            "dx_coarse",
            "dx_fine",
            "L1_diff_over_V",
            "observed_order",
        ],
    );
    let mut rich = Table::new(
        &format!("{name}_richardson"),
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
         monotonically, else the L1 order. tv_h_l: total variation Σ|h_l,j+1 − h_l,j| of the \
         bed; illposed_length: the diagnostic (r > 1 only).",
        case.set.join(" "),
        grids
    ));
    res.tables.push(table);
    res.tables.push(diffs);
    res.tables.push(rich);
    Ok(res)
}
