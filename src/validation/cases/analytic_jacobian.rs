//! Case 5: the analytic Jacobian against finite differences of the right-hand side at states
//! along a run, in f64 and in double-double arithmetic ([`crate::validation::jacobian`]).

use super::Case;
use crate::model::physics::flux::LocalSpeed;
use crate::run::integrator;
use crate::validation::common::{completed, scene_for, solve};
use crate::validation::jacobian::{jacobian_dd_error, jacobian_fd_error};
use crate::validation::report::{CaseResult, Table, Val};

/// A small deterministic perturbation to break exact ties (minmod switching points).
fn untie(y: &mut [f64]) {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    for v in y.iter_mut() {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let r = (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
        *v *= 1.0 + 1e-7 * r;
    }
}

/// Case 5: the analytic Jacobian against finite differences at states along a coarse run,
/// for each yield smoothing `deltas` (the FD resolution of the yield transition, of width
/// √δ in slope, limits the agreement at small δ), and for both KT local speeds at the same
/// states (the run itself uses the scene's speed; metrics of the spectral speed carry
/// `_spectral`).
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let times = case.f64s("times")?;
    let deltas = case.f64s("deltas")?;
    let geometries = case.strs("geometries")?;
    let mut res = CaseResult::new(case);
    let mut table = Table::new(
        "jacobian",
        &[
            "geometry",
            "delta",
            "local_speed",
            "t",
            "unknowns",
            "worst_rel_error",
            "one_sided_columns",
            "worst_rel_error_double_double",
        ],
    );
    for (geometry, &delta) in geometries
        .iter()
        .flat_map(|g| deltas.iter().map(move |d| (g, d)))
    {
        let scene = scene_for(
            case,
            &[
                format!("regularisation.delta={delta}"),
                format!("domain.geometry=\"{geometry}\""),
            ],
        )?;
        // planar metrics keep their names; other geometries are suffixed
        let suffix = match geometry.as_str() {
            "planar" => String::new(),
            g => format!("_{g}"),
        };
        let integ = integrator(&scene, scene.dx());
        let (setup, solved) = solve(&scene, integ.as_ref(), &times, 600.0)?;
        completed("jacobian", &solved)?;
        let mut states = vec![(0.0, setup.y0())];
        states.extend(
            solved
                .times
                .iter()
                .copied()
                .zip(solved.states.iter().cloned()),
        );
        for y in states.iter_mut() {
            untie(&mut y.1);
        }
        for (speed, tag) in [
            (LocalSpeed::PerLayer, ""),
            (LocalSpeed::Spectral, "_spectral"),
        ] {
            let mut model = setup
                .discretisation
                .uniform()
                .ok_or("jacobian: the case runs on the uniform grid")?
                .clone();
            model.flux.local_speed = speed;
            let name = match speed {
                LocalSpeed::PerLayer => "per-layer",
                LocalSpeed::Spectral => "spectral",
            };
            let mut worst: f64 = 0.0;
            let mut worst_dd: f64 = 0.0;
            for (t, y) in &states {
                let (e, k) = jacobian_fd_error(&model, y);
                let e_dd = jacobian_dd_error(&model, y);
                worst = worst.max(e);
                worst_dd = worst_dd.max(e_dd);
                table.row(vec![
                    Val::S(geometry.clone()),
                    Val::F(delta),
                    Val::S(name.into()),
                    Val::F(*t),
                    Val::I(y.len() as u64),
                    Val::F(e),
                    Val::I(k as u64),
                    Val::F(e_dd),
                ]);
            }
            res.metric(
                &format!("worst_rel_error{tag}_delta{delta:e}{suffix}"),
                worst,
            );
            res.metric(
                &format!("worst_rel_error_dd{tag}_delta{delta:e}{suffix}"),
                worst_dd,
            );
        }
    }
    res.note(&format!(
        "Default scene with `{}`, in each geometry (the axisymmetric runs: the cone on r in \
         [0, X], metrics suffixed `_axisymmetric`) and for both KT local speeds (metrics of the \
         spectral speed marked `_spectral`); states at t = 0 and along a BDF run (the scene's \
         speed), perturbed by a relative 1e-7 to leave exact minmod ties. Per column: max over \
         rows of |J_analytic − J_FD| / \
         max |J_analytic|, J_FD = per entry the best over h = 10^-k max(|y|, 1e-8), k = 2…11, of \
         Richardson-extrapolated central differences, or of one-sided ones where central ones \
         miss (switching points). The f64 disagreement grows as δ shrinks: the yield transition \
         has curvature ∝ δ^(-1/2) and no f64 step resolves it. The last column settles it: \
         central differences of the right-hand side evaluated in double-double arithmetic \
         (~32 digits, step 1e-12 max(|y|, 1e-3), truncation ~1e-12, round-off ≲1e-17) agree \
         with the analytic Jacobian to the level shown, so the f64 figures measure the finite \
         differences, not the Jacobian. `tests/jacobian_fd.rs` asserts both on synthetic states \
         (1e-6 in f64, 1e-9 in double-double, including δ = 1e-12).",
        case.set.join(" ")
    ));
    res.tables.push(table);
    Ok(res)
}
