//! Density ratio: one side's flux ([`side_terms`], 3-point Gauss–Legendre in `q = √P` on a soft
//! split) against an independent high-accuracy quadrature of the velocity profile, the 50
//! states of `validation/density/flux_reference.csv` (adaptive QUADPACK in the depth `s`, with
//! break points at the yield points and the sign change of N): full and partial yield, a
//! rigid plug between opposite yields, N changing sign, rigid columns, r = 1, a film, a thin
//! bed.

use super::Case;
use crate::model::physics::density::{side_terms, SideParams};
use crate::model::physics::rheology::YieldFunction;
use crate::validation::report::{CaseResult, Table, Val};

/// The reference states, embedded.
const REFERENCE: &str = include_str!("../../../validation/density/flux_reference.csv");

/// One reference state: its kind and its numeric columns by name.
type Row = (String, std::collections::HashMap<String, f64>);

/// Rows of the reference.
fn rows() -> Result<Vec<Row>, String> {
    let mut lines = REFERENCE.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().ok_or("empty reference")?.split(',').collect();
    let kind = head
        .iter()
        .position(|h| *h == "kind")
        .ok_or("no kind column")?;
    Ok(lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            let nums = head
                .iter()
                .zip(&cells)
                .filter_map(|(k, v)| Some((k.to_string(), v.parse::<f64>().ok()?)))
                .collect();
            (cells[kind].to_string(), nums)
        })
        .collect())
}

/// Run the case.
pub fn run(case: &Case) -> Result<CaseResult, String> {
    let mut table = Table::new(
        "density_flux",
        &["kind", "states", "worst_rel_error", "worst_abs_error"],
    );
    let mut by_kind: Vec<(String, usize, f64, f64)> = vec![];
    let (mut worst_y, mut worst_r, mut worst_qu) = (0f64, 0f64, 0f64);
    let (mut partial, mut sign_change) = (0usize, 0usize);
    for (kind, v) in rows()? {
        let get = |k: &str| v.get(k).copied().ok_or(format!("column {k}"));
        let p = SideParams {
            yield_fn: YieldFunction {
                mu_s: get("mu_s")?,
                delta: get("delta")?,
            },
            alpha: get("alpha")?,
            density_ratio: get("r")?,
        };
        let (h_u, h_l, r) = (get("h_u")?, get("h_l")?, p.density_ratio);
        let (x, y) = (r * get("H_x")?, (1.0 - r) * get("h_l_x")?);
        let [gu, gl, ..] = side_terms(&p, h_u, h_l, x, y);
        let ui = (gu + p.alpha * h_u.powi(3) * x) / h_u;
        let e = (ui - get("u_i")?).abs().max((gl - get("Q_l")?).abs());
        let scale = get("u_i")?.abs().max(get("Q_l")?.abs());
        let yielded = get("yielded_fraction")? > 0.0;
        let rel = if yielded { e / scale } else { 0.0 };
        if yielded {
            worst_y = worst_y.max(rel);
        } else {
            worst_r = worst_r.max(e);
        }
        worst_qu = worst_qu.max((gu - get("Q_u")?).abs() / get("Q_u")?.abs().max(1e-12));
        let (fy, sign) = (
            get("yielded_fraction")?,
            get("mu_top")? * get("mu_base")? < 0.0,
        );
        partial += usize::from(fy > 0.0 && fy < 1.0);
        sign_change += usize::from(sign);
        match by_kind.iter_mut().find(|k| k.0 == kind) {
            Some(k) => {
                k.1 += 1;
                k.2 = k.2.max(rel);
                k.3 = k.3.max(e);
            }
            None => by_kind.push((kind, 1, rel, e)),
        }
    }
    for (kind, n, rel, abs) in by_kind {
        table.row(vec![
            Val::S(kind),
            Val::I(n as u64),
            Val::F(rel),
            Val::F(abs),
        ]);
    }
    let mut res = CaseResult::new(case);
    res.note(
        "One side's u_i, Q_l and Q_u (src/model/physics/density.rs) at the 50 states of \
         validation/density/flux_reference.csv (made by validation/density/flux_reference.py: \
         adaptive quadrature in the depth s with break points at the yield points, at \
         |μ| = μ_s ± k√δ and at the sign change of N; against 30-digit tanh-sinh its worst \
         error is 1.7e-13). Relative error over max(|u_i|, |Q_l|) where the bed yields, \
         absolute on rigid columns. `partial_yield_states` counts states with a yielded \
         fraction strictly between 0 and 1, `sign_change_states` those where N changes sign \
         inside the layer (μ at the top and at the base of opposite signs).",
    );
    res.metric("worst_rel_error_yielding", worst_y);
    res.metric("worst_abs_error_rigid", worst_r);
    res.metric("worst_rel_error_q_u", worst_qu);
    res.metric("partial_yield_states", partial as f64);
    res.metric("sign_change_states", sign_change as f64);
    res.tables.push(table);
    Ok(res)
}
