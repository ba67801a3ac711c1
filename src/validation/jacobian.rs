//! Checks of the analytic Jacobian against finite differences of the right-hand side, in f64
//! and in double-double arithmetic (the validation case and `tests/jacobian_fd.rs` use them).

use crate::model::GenericRhs;
use levee_solvers::{JacobianPattern, OdeSystem};

/// Worst relative column error (max over rows of |J − J_FD| / max |J_col|) of the analytic
/// Jacobian against differences of the right-hand side evaluated in double-double arithmetic
/// ([`super::double_double`]), step `1e-12 max(|y_j|, 1e-3)` — the floor keeps the oracle's
/// round-off (`~1e-32 |f| / h`) small in film columns next to a fast-flowing deposit (with a
/// floor at the film, 1e-5, it reached 1e-9 there on annuli, growing as 1/h): central
/// differences, or the nearer second-order one-sided difference where the step straddles a
/// switching point (a limiter branch, the upwind side of a moving node at rest), since the
/// analytic entry there is one side's.
/// Column `col` of a Jacobian with values `vals` in pattern `p`, as a dense vector.
fn dense_column(p: &JacobianPattern, vals: &[f64], col: usize) -> Vec<f64> {
    let mut ja = vec![0.0; p.n];
    for k in p.col_ptr[col]..p.col_ptr[col + 1] {
        ja[p.row_idx[k]] = vals[k];
    }
    ja
}

pub fn jacobian_dd_error<M: OdeSystem + GenericRhs>(m: &M, y: &[f64]) -> f64 {
    use super::double_double::DoubleDouble as Dd;
    let n = m.len();
    let p = m.jacobian_pattern();
    let mut vals = vec![0.0; p.nnz()];
    m.jacobian_inplace(y, &mut vals);
    let base: Vec<Dd> = y.iter().map(|&v| Dd::from(v)).collect();
    let (mut fp, mut fm, mut f0) = (base.clone(), base.clone(), base.clone());
    let (mut fp2, mut fm2) = (base.clone(), base.clone());
    m.rhs_generic(&base, &mut f0);
    let mut yy = base.clone();
    let mut worst: f64 = 0.0;
    for col in 0..n {
        let ja = dense_column(&p, &vals, col);
        let scale = ja.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        if scale == 0.0 {
            continue;
        }
        let h = 1e-12 * y[col].abs().max(1e-3);
        yy[col] = base[col] + Dd::from(h);
        m.rhs_generic(&yy, &mut fp);
        yy[col] = base[col] - Dd::from(h);
        m.rhs_generic(&yy, &mut fm);
        yy[col] = base[col] + Dd::from(2.0 * h);
        m.rhs_generic(&yy, &mut fp2);
        yy[col] = base[col] - Dd::from(2.0 * h);
        m.rhs_generic(&yy, &mut fm2);
        yy[col] = base[col];
        for r in 0..n {
            let central = (fp[r] - fm[r]).to_f64() / (2.0 * h);
            let (three, four) = (Dd::from(3.0) * f0[r], Dd::from(4.0));
            let right = (four * fp[r] - three - fp2[r]).to_f64() / (2.0 * h);
            let left = (three - four * fm[r] + fm2[r]).to_f64() / (2.0 * h);
            let e = [central, right, left]
                .iter()
                .map(|d| (ja[r] - d).abs())
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(e / scale);
        }
    }
    worst
}

/// Worst relative column error of the analytic Jacobian against Richardson-extrapolated
/// central differences (per entry, best over a ladder of steps; where that misses, the best of
/// central and both one-sided differences, since an entry at a switching point of the limiter
/// matches one side), and the number of columns that needed the one-sided differences. The
/// approach of `tests/jacobian_fd.rs`, per entry rather than per column.
pub fn jacobian_fd_error(m: &dyn OdeSystem, y: &[f64]) -> (f64, usize) {
    let n = m.len();
    let p = m.jacobian_pattern();
    let mut vals = vec![0.0; p.nnz()];
    m.jacobian_inplace(y, &mut vals);
    let eval = |yy: &[f64]| {
        let mut f = vec![0.0; n];
        m.rhs_inplace(yy, &mut f);
        f
    };
    let f0 = eval(y);
    let shifted = |col: usize, h: f64| {
        let mut yy = y.to_vec();
        yy[col] += h;
        eval(&yy)
    };
    let mut worst: f64 = 0.0;
    let mut kinked = 0;
    for col in 0..n {
        let ja = dense_column(&p, &vals, col);
        let scale = ja.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        if scale == 0.0 {
            continue;
        }
        let steps: Vec<f64> = (2..12)
            .map(|k| 10f64.powi(-k) * y[col].abs().max(1e-8))
            .collect();
        let central = |h: f64| -> Vec<f64> {
            let (fp, fm) = (shifted(col, h), shifted(col, -h));
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        let one = |h: f64| -> Vec<f64> {
            shifted(col, h)
                .iter()
                .zip(&f0)
                .map(|(a, b)| (a - b) / h)
                .collect()
        };
        let rich = |a: Vec<f64>, b: Vec<f64>, q: f64| -> Vec<f64> {
            a.iter()
                .zip(b)
                .map(|(a, b)| (q * b - a) / (q - 1.0))
                .collect()
        };
        // per row, the best agreement over the ladder: central first, then either one-sided
        // difference (a row at a switching point matches one side)
        let mut best_c = vec![f64::INFINITY; n];
        for &h in &steps {
            let fd = rich(central(h), central(h / 2.0), 4.0);
            for r in 0..n {
                best_c[r] = best_c[r].min((ja[r] - fd[r]).abs() / scale);
            }
        }
        let c = best_c.iter().fold(0.0f64, |a, &b| a.max(b));
        let mut e = c;
        if c > 1e-6 {
            let mut best = best_c.clone();
            for sg in [1.0, -1.0] {
                for &h in &steps {
                    let fd = rich(one(sg * h), one(sg * h / 2.0), 2.0);
                    for r in 0..n {
                        best[r] = best[r].min((ja[r] - fd[r]).abs() / scale);
                    }
                }
            }
            let side = best.iter().fold(0.0f64, |a, &b| a.max(b));
            if side <= 1e-6 {
                kinked += 1;
            }
            e = side;
        }
        worst = worst.max(e);
    }
    (worst, kinked)
}
