//! Case 9 (full mode only): the converged trapped fraction of one fig-8a point at two values of
//! α. Each α runs on a sequence of moving meshes and of uniform grids on a domain
//! wide enough that no film reaches a wall; each sequence is extrapolated (Richardson, with
//! Roache's GCI as error bar, [`crate::analysis::richardson`]), the two limits are compared
//! (the cross-check that both discretisations converge to the same value), and so is the α gap
//! with its error bar.

use super::Case;
use crate::analysis::richardson::{estimate, Estimate};
use crate::plot::Plot;
use crate::run::solve_in_memory;
use crate::validation::common::scene_for;
use crate::validation::report::{CaseResult, Table, Val};

/// One run of the case: its grid, trapped fraction and cost.
struct Run {
    /// `2X/N`: the cell width of the uniform grid, the nominal one of the moving mesh.
    h: f64,
    trapped: f64,
    liquid_extent: f64,
    steps: u64,
    wall: f64,
}

/// Solve the case's scene with `extra` overrides to its end time.
fn solve_one(case: &Case, extra: &[String]) -> Result<Run, String> {
    let scene = scene_for(case, extra)?;
    let (setup, outcome, _) = solve_in_memory(&scene).map_err(|e| e.to_string())?;
    if !outcome.status.is_completed() {
        return Err(format!(
            "converged_alpha ({}): {}",
            extra.join(" "),
            outcome.status
        ));
    }
    let d = setup.diagnostics(&scene, &outcome.y);
    Ok(Run {
        h: scene.dx(),
        trapped: d.trapped_fraction,
        liquid_extent: d.liquid_extent,
        steps: outcome.stats.steps,
        wall: outcome.stats.wall_seconds,
    })
}

/// The Richardson estimate of a sequence of runs.
fn extrapolate(runs: &[Run]) -> Result<Estimate, String> {
    let pts: Vec<(f64, f64)> = runs.iter().map(|r| (r.h, r.trapped)).collect();
    estimate(&pts).ok_or_else(|| "converged_alpha: fewer than two grids".to_string())
}

/// Run the case: params `alphas` (the gap is first minus last), `moving_cells` (N of the
/// moving meshes) and `uniform_dx`.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let alphas = case.f64s("alphas")?;
    let cells = case.f64s("moving_cells")?;
    let dxs = case.f64s("uniform_dx")?;
    if alphas.len() < 2 {
        return Err("converged_alpha: `alphas` needs two values".into());
    }
    let mut res = CaseResult::new(case);
    let mut table = Table::new(
        "converged_alpha_runs",
        &[
            "alpha",
            "mesh",
            "cells",
            "dx",
            "trapped_fraction",
            "liquid_extent",
            "steps",
            "wall_s",
        ],
    );
    let mut est_table = Table::new(
        "converged_alpha_richardson",
        &[
            "alpha",
            "mesh",
            "finest",
            "order",
            "richardson_estimate",
            "error_bar",
        ],
    );
    let mut plot = Plot::new(
        "converged_alpha.png",
        "Trapped fraction at t = 1e5 against 2X/N",
        "2X/N",
        "trapped fraction",
    );
    plot.log_x = true;
    plot.points = true;
    let half_width = scene_for(case, &[])?.domain.half_width;
    let mut max_extent: f64 = 0.0;
    let mut limits = vec![];
    for &alpha in &alphas {
        let a = format!("physics.alpha={alpha}");
        let mut by_mesh = vec![];
        for (mesh, sets) in [
            (
                "moving",
                cells
                    .iter()
                    .map(|n| {
                        vec![
                            a.clone(),
                            "domain.mesh=\"moving\"".into(),
                            format!("domain.cells={n}"),
                        ]
                    })
                    .collect::<Vec<_>>(),
            ),
            (
                "uniform",
                dxs.iter()
                    .map(|dx| {
                        vec![
                            a.clone(),
                            "domain.mesh=\"uniform\"".into(),
                            format!("domain.dx={dx}"),
                        ]
                    })
                    .collect(),
            ),
        ] {
            let mut runs = vec![];
            for set in &sets {
                let r = solve_one(case, set)?;
                table.row(vec![
                    Val::F(alpha),
                    Val::S(mesh.into()),
                    Val::I((2.0 * half_width / r.h).round() as u64),
                    Val::F(r.h),
                    Val::F(r.trapped),
                    Val::F(r.liquid_extent),
                    Val::I(r.steps),
                    Val::F(r.wall),
                ]);
                max_extent = max_extent.max(r.liquid_extent);
                runs.push(r);
            }
            let e = extrapolate(&runs)?;
            est_table.row(vec![
                Val::F(alpha),
                Val::S(mesh.into()),
                Val::F(e.finest),
                e.order.map_or(Val::S("1 (assumed)".into()), Val::F),
                Val::F(e.value),
                Val::F(e.error),
            ]);
            res.metric(&format!("estimate_alpha{alpha}_{mesh}"), e.value);
            res.metric(&format!("error_bar_alpha{alpha}_{mesh}"), e.error);
            if let Some(p) = e.order {
                res.metric(&format!("order_alpha{alpha}_{mesh}"), p);
            }
            plot.series(
                &format!("alpha = {alpha}, {mesh}"),
                runs.iter().map(|r| (r.h, r.trapped)).collect(),
            );
            by_mesh.push(e);
        }
        // both discretisations must extrapolate to one limit: their distance in units of
        // the two error bars together
        let (m, u) = (by_mesh[0], by_mesh[1]);
        res.metric(
            &format!("limit_distance_over_error_alpha{alpha}"),
            (m.value - u.value).abs() / (m.error + u.error),
        );
        limits.push(m);
    }
    let (first, last) = (limits[0], limits[limits.len() - 1]);
    let gap = first.value - last.value;
    let gap_error = first.error + last.error;
    res.metric("alpha_gap_moving", gap);
    res.metric("alpha_gap_moving_error_bar", gap_error);
    res.metric("alpha_gap_moving_lower", gap - gap_error);
    res.metric("max_liquid_extent_over_half_width", max_extent / half_width);
    res.note(&format!(
        "Trapped fraction (below_spill) at t = 1e5 of the scene `{}`, alpha = {:?}, on moving \
         meshes of N = {:?} cells and uniform grids dx = {:?} (h = 2X/N is the abscissa of \
         the Richardson fit for both). Error bars: Roache's GCI (1.25 x the correction with \
         an observed order from three grids; 3 x with two grids, order 1 assumed). The gap is \
         the moving-mesh estimate at the first alpha minus that at the last, its error bar \
         the sum of theirs.",
        case.set.join(" "),
        alphas,
        cells,
        dxs
    ));
    res.tables.push(table);
    res.tables.push(est_table);
    res.plots.push(plot);
    Ok(res)
}
