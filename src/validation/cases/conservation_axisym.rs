//! Case 3b: the axisymmetric model over a whole run — conservation of both volumes of
//! revolution, positivity, the symmetry condition on the axis — and how far it departs from
//! the planar model in stage 1.
//!
//! On annuli `dh/dt = −(1/r) ∂(rQ)/∂r = −∂Q/∂r − Q/r`: the planar model on the same cells
//! (`x > 0`, mirrored) differs only by the `Q/r` term, so early on the two runs drift apart by
//! about `∫ Q/r dt`, largest near the axis where `1/r` is.

use super::Case;
use crate::model::UniformModel;
use crate::run::integrator;
use crate::validation::common::{scene_with, solve};
use crate::validation::report::{CaseResult, Table, Val};

/// Max over cells of `|H_a − H_b|` and the position where it is reached.
fn max_diff(x: &[f64], a: &[f64], b: &[f64]) -> (f64, f64) {
    let surface = |y: &[f64]| {
        let (u, l) = UniformModel::unpack(y);
        u.iter().zip(&l).map(|(u, l)| u + l).collect::<Vec<f64>>()
    };
    let (ha, hb) = (surface(a), surface(b));
    (0..x.len())
        .map(|j| ((ha[j] - hb[j]).abs(), x[j]))
        .fold((0.0, f64::NAN), |m, v| if v.0 > m.0 { v } else { m })
}

/// Run the case.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let axis_after = case.f64("axis_slope_after")?;
    let t_stage1 = case.f64("t_stage1")?;
    let scene = scene_with(&case.set)?;
    let mut times = scene.output_times();
    if !times
        .iter()
        .any(|&t| (t - t_stage1).abs() <= 1e-12 * t_stage1)
    {
        times.push(t_stage1);
        times.sort_by(f64::total_cmp);
    }
    let integ = integrator(&scene, scene.dx());
    let (setup, solved) = solve(&scene, integ.as_ref(), &times, 7200.0)?;
    if !solved.outcome.status.is_completed() {
        return Err(format!("conservation_axisym: {}", solved.outcome.status));
    }
    let y0 = setup.y0();
    let d0 = setup.diagnostics(&scene, &y0);
    let grid = setup.solved_grid();
    let dx = grid.dx;
    let mut table = Table::new(
        "conservation_axisym",
        &[
            "t",
            "mass_u_rel_change",
            "mass_l_rel_change",
            "min_h_u",
            "min_h_l",
            "axis_slope",
            "max_slope",
        ],
    );
    let (mut du, mut dl, mut min_u, mut min_l) = (0.0f64, 0.0f64, f64::INFINITY, f64::INFINITY);
    let mut axis_ratio = 0.0f64;
    for (k, &t) in solved.times.iter().enumerate() {
        let y = &solved.states[k];
        let d = setup.diagnostics(&scene, y);
        let cu = (d.mass_u - d0.mass_u) / d0.mass_u;
        let cl = (d.mass_l - d0.mass_l) / d0.mass_l;
        du = du.max(cu.abs());
        dl = dl.max(cl.abs());
        min_u = min_u.min(d.min_h_u);
        min_l = min_l.min(d.min_h_l);
        let (u, l) = UniformModel::unpack(y);
        let h: Vec<f64> = u.iter().zip(&l).map(|(u, l)| u + l).collect();
        let slopes: Vec<f64> = h.windows(2).map(|w| ((w[1] - w[0]) / dx).abs()).collect();
        let max_slope = slopes.iter().copied().fold(0.0, f64::max);
        // slope at the first interior face r = Δx: O(Δx) for a surface smooth on the axis
        let axis = slopes[0];
        if t >= axis_after && max_slope > 0.0 {
            axis_ratio = axis_ratio.max(axis / max_slope);
        }
        table.row(vec![
            Val::F(t),
            Val::F(cu),
            Val::F(cl),
            Val::F(d.min_h_u),
            Val::F(d.min_h_l),
            Val::F(axis),
            Val::F(max_slope),
        ]);
    }
    // the planar model on the same cells (x > 0, mirrored), compared in stage 1
    let mut planar_set = case.set.clone();
    planar_set.extend([
        "domain.geometry=\"planar\"".to_string(),
        "domain.mirror=true".to_string(),
        format!("domain.cells={}", 2 * grid.cells()),
    ]);
    let planar_scene = scene_with(&planar_set)?;
    let (_, psolved) = solve(&planar_scene, integ.as_ref(), &[t_stage1], 7200.0)?;
    if !psolved.outcome.status.is_completed() {
        return Err(format!(
            "conservation_axisym (planar): {}",
            psolved.outcome.status
        ));
    }
    let a = solved.at(t_stage1).ok_or("no state at t_stage1")?;
    // the planar state is whole-domain (`solve`): its right half lies on the radius's cells
    let whole = psolved.at(t_stage1).ok_or("no planar state at t_stage1")?;
    if whole.len() != 2 * a.len() {
        return Err("conservation_axisym: the planar half and the radius differ in cells".into());
    }
    let p = &whole[a.len()..];
    let (diff, where_r) = max_diff(&grid.x, a, p);
    // the Q/r term integrated in time along the axisymmetric run (trapezoids over t = 0 and
    // the outputs up to t_stage1): to first order the difference of the two runs' surfaces
    let model = setup
        .discretisation
        .uniform()
        .ok_or("conservation_axisym: the case runs on the uniform grid")?;
    let q_over_r = |y: &[f64]| -> Vec<f64> {
        let (qu, ql) = model.fluxes(y);
        (0..grid.cells())
            .map(|j| 0.5 * (qu[j] + qu[j + 1] + ql[j] + ql[j + 1]) / grid.x[j])
            .collect()
    };
    let mut path: Vec<(f64, Vec<f64>)> = vec![(0.0, q_over_r(&y0))];
    for (k, &t) in solved.times.iter().enumerate() {
        if t <= t_stage1 * (1.0 + 1e-12) {
            path.push((t, q_over_r(&solved.states[k])));
        }
    }
    let mut integral = vec![0.0; grid.cells()];
    for w in path.windows(2) {
        let dt = w[1].0 - w[0].0;
        for (j, v) in integral.iter_mut().enumerate() {
            *v += 0.5 * dt * (w[0].1[j] + w[1].1[j]);
        }
    }
    let (est, est_r) = (0..grid.cells())
        .map(|j| (integral[j].abs(), grid.x[j]))
        .fold((0.0, f64::NAN), |m, v| if v.0 > m.0 { v } else { m });
    // away from the axis (r > the deposit's radius / 2)
    let outer = 0.5 * scene.deposit.half_width;
    let j0 = grid.x.partition_point(|&r| r < outer);
    let (diff_out, r_out) = max_diff(&grid.x[j0..], &a[2 * j0..], &p[2 * j0..]);
    let est_out = integral[j0..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut res = CaseResult::new(case);
    res.note(&format!(
        "The cone scene with `{}` to t = {} ({} outputs, {} annuli, dr = {dx}); {} steps, \
         {:.1} s. Relative volume change = max over outputs of |2π Σ h r Δr − (same at t = 0)| \
         / (same at t = 0) per layer (film included). The flux through the axis is zero by \
         construction (face area r = 0 and a zero-flux face); `axis_slope_ratio` is the max \
         over outputs at t ≥ {axis_after} of |H_1 − H_0|/Δr (the slope at r = Δr) over the \
         largest slope of the surface: small for a surface flat on the axis. Stage 1: the same \
         cells run planar (x > 0 mirrored) to t = {t_stage1} differ from the axisymmetric run by \
         max |ΔH| = {diff:.3e} at r = {where_r:.3}; the Q/r term (Q = Q_u + Q_l), the only \
         difference of the two operators, integrated over 0 ≤ t ≤ {t_stage1} along the \
         axisymmetric run, is at most {est:.3e} (at r = {est_r:.3}). For r > {outer}: max |ΔH| = \
         {diff_out:.3e} (at r = {r_out:.3}) against ∫ Q/r dt ≤ {est_out:.3e}.",
        case.set.join(" "),
        scene.t_end,
        solved.times.len(),
        grid.cells(),
        solved.stats().steps,
        solved.wall,
    ));
    res.metric("mass_u_rel_change", du);
    res.metric("mass_l_rel_change", dl);
    res.metric("min_h_u", min_u);
    res.metric("min_h_l", min_l);
    res.metric("axis_slope_ratio", axis_ratio);
    res.metric("stage1_max_diff_planar", diff);
    res.metric("stage1_diff_radius", where_r);
    res.metric("stage1_q_over_r_integral", est);
    res.metric("stage1_q_over_r_radius", est_r);
    res.metric("stage1_max_diff_planar_outer", diff_out);
    res.metric("stage1_q_over_r_integral_outer", est_out);
    res.metric("stage1_outer_diff_over_q_over_r", diff_out / est_out);
    res.metric("wall_s", solved.wall);
    res.tables.push(table);
    Ok(res)
}
