//! Case 2: the quasi-static stage-1 shape (3.1), `H = 1 + μ_s (x_f − |x|)_+` with
//! `x_f = √(V/μ_s)`: how far the free surface is from it over time, for each μ_s.

use super::Case;
use crate::model::UniformModel;
use crate::plot::Plot;
use crate::run::integrator;
use crate::validation::common::{completed, scene_for, solve};
use crate::validation::report::{CaseResult, Table, Val};

/// Run the case.
pub fn run(case: &Case) -> Result<CaseResult, String> {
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
        // whole-domain states (`solve`), so the whole grid
        let x = &setup.grid.x;
        let dx = setup.grid.dx;
        let bed = scene.bed.thickness;
        let shape = |x: f64| bed + (mu * (xf - (x - scene.deposit.centre).abs())).max(0.0);
        let mut pts = vec![];
        for (k, &t) in solved.times.iter().enumerate() {
            let (u, l) = UniformModel::unpack(&solved.states[k]);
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
