//! Case 1: the model on a rigid bed against Huppert's (1982) similarity solutions, planar
//! (`huppert`) and axisymmetric (`huppert_axisym`) ([`crate::validation::huppert`]): the
//! profile's L1 error, the front position and the observed orders over grids.

use super::{Case, MeshChoice};
use crate::model::grid::Geometry;
use crate::model::{Discretisation, UniformModel};
use crate::plot::Plot;
use crate::run::Setup;
use crate::validation::common::{scene_on, solve_setup};
use crate::validation::huppert::{beta_integral, Huppert};
use crate::validation::report::{CaseResult, Table, Val};
use levee_solvers::{Bdf, BdfSettings};

/// Position on the right side where `h` (film removed) falls through `theta`, linearly
/// interpolated between cell centres.
fn crossing(x: &[f64], h: &[f64], theta: f64) -> f64 {
    let j = match h.iter().rposition(|&v| v > theta) {
        Some(j) if j + 1 < h.len() => j,
        _ => return f64::NAN,
    };
    let (a, b) = (h[j], h[j + 1]);
    x[j] + (a - theta) / (a - b) * (x[j + 1] - x[j])
}

/// Run the case: for each grid, start from the exact solution at `t0` and compare at
/// `t0 + tau`.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let grids = case.f64s("grids")?;
    let t0 = case.f64("t0")?;
    let taus = case.f64s("tau")?;
    let volume = case.f64("volume")?;
    let theta = case.f64("front_threshold")?;
    let rtol = case.f64("rtol")?;
    let mut res = CaseResult::new(case);
    // tables and plots are named after the case (`huppert`, `huppert_axisym`)
    let name = case.name.as_str();
    let mut table = Table::new(
        name,
        &[
            "dx",
            "t",
            "L1_error_rel",
            "front_num",
            "front_exact",
            "front_error",
            "max_slope",
            "max_bed_change",
            "steps",
            "wall_s",
        ],
    );
    let mut finals: Vec<(f64, f64, f64)> = vec![];
    let mut geometry = Geometry::Planar;
    let mut profile_plot = Plot::new(
        &format!("{name}_profile.png"),
        "Huppert similarity solution: h_u - film at the last time",
        "x",
        "h",
    );
    let exact_t = t0 + taus.last().copied().unwrap_or(0.0);
    for &dx in &grids {
        let mut set = case.set.clone();
        set.push(format!("domain.dx={dx}"));
        let mut scene = scene_on(case.mesh, &set)?;
        // the liquid's viscous term is r α h_u³ H_x: on a rigid bed r enters only through
        // κ = r α (docs/theory/density-ratio.md §4.3)
        let alpha = scene.physics.alpha * scene.physics.density_ratio;
        let film = scene.regularisation.film;
        geometry = scene.domain.geometry;
        profile_plot.xlabel = geometry.coordinate().into();
        let exact = Huppert::in_geometry(volume, alpha, geometry);
        if case.mesh == MeshChoice::Default {
            // the moving mesh's knots go at the deposit's edges: there, the exact front at t0,
            // and the scene's own integrator (full Newton) at the case's tolerances
            set.push(format!("deposit.half_width={}", exact.front(t0)));
            set.push(format!("solver.rtol={rtol:e}"));
            set.push(format!("solver.atol={:e}", rtol * 1e-2));
            scene = scene_on(case.mesh, &set)?;
        }
        let mut setup = Setup::new(&scene).map_err(|e| e.to_string())?;
        // the whole domain: the states compared are whole-domain ones (`solve_setup`)
        let grid = setup.grid.clone();
        let dep = exact.cell_averages(&grid.x, grid.dx, t0);
        setup.initial.deposit_volume = grid.integrate(&dep);
        setup.initial.h_u = dep.iter().map(|d| d + film).collect();
        if let Discretisation::Moving(m) = &mut setup.discretisation {
            // the exact averages over the mesh's own initial cells
            let x0 = m.model.initial_nodes().to_vec();
            let h_u: Vec<f64> = x0
                .windows(2)
                .map(|w| exact.cell_averages(&[0.5 * (w[0] + w[1])], w[1] - w[0], t0)[0] + film)
                .collect();
            let h_l = vec![scene.bed.thickness; h_u.len()];
            m.y0 = m.model.pack(&h_u, &h_l);
        }
        let y0 = setup.y0();
        let integ: Box<dyn levee_solvers::Integrator> = match case.mesh {
            MeshChoice::Uniform => Box::new(Bdf::new(BdfSettings {
                rtol,
                atol: rtol * 1e-2,
                ..BdfSettings::default()
            })),
            MeshChoice::Default => crate::run::integrator(&scene, setup.min_dx()),
        };
        let solved = solve_setup(&setup, &y0, integ.as_ref(), &taus, 3600.0);
        if !solved.outcome.status.is_completed() {
            return Err(format!("huppert dx = {dx}: {}", solved.outcome.status));
        }
        for (k, tau) in solved.times.iter().enumerate() {
            let t = t0 + tau;
            let (h_u, h_l) = UniformModel::unpack(&solved.states[k]);
            let h: Vec<f64> = h_u.iter().map(|v| v - film).collect();
            let ex = exact.cell_averages(&grid.x, grid.dx, t);
            let diff: Vec<f64> = h.iter().zip(&ex).map(|(a, b)| (a - b).abs()).collect();
            let l1 = grid.integrate(&diff) / volume;
            let right = crossing(&grid.x, &h, theta);
            let front = match exact.geometry {
                Geometry::Planar => {
                    let rev_x: Vec<f64> = grid.x.iter().rev().map(|x| -x).collect();
                    let rev_h: Vec<f64> = h.iter().rev().copied().collect();
                    0.5 * (right + crossing(&rev_x, &rev_h, theta))
                }
                Geometry::Axisymmetric => right,
            };
            let front_ex = exact.position_of(theta, t);
            let hh: Vec<f64> = h_u.iter().zip(&h_l).map(|(a, b)| a + b).collect();
            let slope = hh
                .windows(2)
                .map(|w| ((w[1] - w[0]) / grid.dx).abs())
                .fold(0.0, f64::max);
            let bed = h_l
                .iter()
                .map(|v| (v - scene.bed.thickness).abs())
                .fold(0.0, f64::max);
            let ferr = (front - front_ex).abs() / front_ex;
            table.row(vec![
                Val::F(dx),
                Val::F(t),
                Val::F(l1),
                Val::F(front),
                Val::F(front_ex),
                Val::F(ferr),
                Val::F(slope),
                Val::F(bed),
                Val::I(solved.stats().steps),
                Val::F(solved.wall),
            ]);
            if k + 1 == solved.times.len() {
                finals.push((dx, l1, ferr));
                res.metric(
                    &format!("max_slope_over_mu_s_dx{dx}"),
                    slope / scene.physics.mu_s,
                );
                res.metric(&format!("bed_change_dx{dx}"), bed);
                profile_plot.series(
                    &format!("dx = {dx}"),
                    grid.x.iter().copied().zip(h.iter().copied()).collect(),
                );
                if dx == grids[grids.len() - 1] {
                    profile_plot.series(
                        "exact",
                        grid.x.iter().copied().zip(ex.iter().copied()).collect(),
                    );
                }
            }
        }
    }
    let exact = Huppert::in_geometry(volume, 1.0, geometry);
    res.note(&match geometry {
        Geometry::Planar => format!(
            "Exact solution: h = (V²/(α t))^(1/5) (3/10)^(1/3) (η_f² − η²)^(1/3), η = x/(α V³ t)^(1/5), \
             η_f = [(3/10)^(1/3) B(1/2,4/3)]^(−3/5) = {:.6} (B = {:.6}); x_f = η_f (α V³ t)^(1/5). \
             Started from the exact cell averages at t0 = {t0} (V = {volume}); compared at t = {exact_t}. \
             Error: L1 of (h_u − film − exact cell average) over V; front: position where h − film = {theta}, \
             both sides averaged, relative to the exact position.",
            exact.eta_f,
            beta_integral()
        ),
        Geometry::Axisymmetric => format!(
            "Axisymmetric (annuli on r in [0, X], `{}`): h = (V/(α t))^(1/4) (3/16)^(1/3) (η_N² − η²)^(1/3), \
             η = r/(α V³ t)^(1/8), η_N = [(4/(3π)) (16/3)^(1/3)]^(3/8) = {:.6} (Huppert 1982: 0.894); \
             r_N = η_N (α V³ t)^(1/8), V = 2π ∫ h r dr. Started from the exact annulus averages at t0 = {t0} \
             (V = {volume}); compared at t = {exact_t}. Error: L1 of (h_u − film − exact average) \
             weighted by 2π r dr, over V; front: radius where h − film = {theta}, relative to the exact radius.",
            case.set.join(" "),
            exact.eta_f
        ),
    });
    res.metric("eta_front", exact.eta_f);
    let mut order_table = Table::new(
        &format!("{name}_order"),
        &["dx_coarse", "dx_fine", "order_L1", "order_front"],
    );
    for w in finals.windows(2) {
        let p = (w[0].1 / w[1].1).log2();
        let q = (w[0].2 / w[1].2).log2();
        order_table.row(vec![Val::F(w[0].0), Val::F(w[1].0), Val::F(p), Val::F(q)]);
    }
    if let Some(&(_, l1, fe)) = finals.last() {
        res.metric("l1_error_finest", l1);
        res.metric("front_error_finest", fe);
    }
    if finals.len() >= 2 {
        let n = finals.len();
        res.metric(
            "order_l1_finest_pair",
            (finals[n - 2].1 / finals[n - 1].1).log2(),
        );
        res.metric(
            "order_front_finest_pair",
            (finals[n - 2].2 / finals[n - 1].2).log2(),
        );
        let order_all = (finals[0].1 / finals[n - 1].1).log2() / (n - 1) as f64;
        res.metric("order_l1_mean", order_all);
    }
    res.tables.push(table);
    res.tables.push(order_table);
    res.plots.push(profile_plot);
    Ok(res)
}
