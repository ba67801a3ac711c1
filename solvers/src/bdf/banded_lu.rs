//! Banded LU with partial pivoting (LAPACK `dgbtf2`/`dgbtrs`) for the Newton matrix.
//!
//! Jacobians of one-dimensional stencils are narrow-banded (a few sub- and super-diagonals).
//! A general sparse LU spends most of its time on bookkeeping for such a matrix; the banded
//! factorisation costs `n · kl · (kl + ku)` flops with contiguous memory. The bandwidths are
//! read from the sparsity pattern once; a matrix that is not narrow-banded is still solved
//! correctly, just not quickly. Failures (zero pivot, non-finite entries) are reported as
//! errors from the next solve, like [`super::CheckedSparseLu`].

use crate::stats::phases::{timed, Phase, PhaseTimer};
use diffsol::{FaerContext, FaerSparseMat, FaerVec, LaError, Matrix, MatrixCommon, Vector};
use diffsol_la::error::LinearSolverError;
use diffsol_la::{LinearOp, LinearSolver};

/// Banded LU factorisation of the Newton matrix.
pub struct BandedLu {
    a: Option<FaerSparseMat<f64>>,
    n: usize,
    kl: usize,
    ku: usize,
    /// Column-major band storage with `kl` extra rows for pivoting fill-in.
    ab: Vec<f64>,
    ipiv: Vec<usize>,
    /// Per column `j`: the last column step `j`'s row operations reached (`ju` of `dgbtf2`).
    reach: Vec<usize>,
    /// The values (pattern order) of the last successful factorisation, so that a matrix
    /// which differs from it only from some column on is refactorised from there.
    factored: Vec<f64>,
    failure: Option<String>,
    /// The diagonal is kept as the pivot while it is at least this fraction of the largest
    /// entry below it in its column (threshold pivoting; 1: LAPACK's partial pivoting).
    pivot_threshold: f64,
    /// Columns factorised, in all (work counter for tests and benchmarks).
    pub(crate) columns_factored: u64,
}

impl Default for BandedLu {
    /// Unset, with partial pivoting.
    fn default() -> Self {
        BandedLu {
            a: None,
            n: 0,
            kl: 0,
            ku: 0,
            ab: Vec::new(),
            ipiv: Vec::new(),
            reach: Vec::new(),
            factored: Vec::new(),
            failure: None,
            pivot_threshold: 1.0,
            columns_factored: 0,
        }
    }
}

fn failure(msg: String) -> LaError {
    LaError::LinearSolverError(LinearSolverError::Other(msg))
}

impl BandedLu {
    #[inline]
    fn ldab(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// Index of `A(i, j)` in band storage (valid for `j − kl − ku ≤ i ≤ j + kl`).
    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        j * self.ldab() + self.kl + self.ku + i - j
    }

    /// Keep the diagonal as the pivot while it is at least `threshold` (in (0, 1]) of the
    /// largest entry below it in its column. A row interchange lets the factor's upper
    /// triangle reach `kl` columns further, up to twice the work of a column. Newton matrices
    /// whose largest entry is off the diagonal in most columns, but by a bounded factor, then
    /// keep most of their diagonal pivots.
    pub fn with_pivot_threshold(mut self, threshold: f64) -> Self {
        self.pivot_threshold = threshold;
        self
    }

    /// Sub- and super-diagonal counts.
    pub fn bandwidths(&self) -> (usize, usize) {
        (self.kl, self.ku)
    }

    /// A factorisation for matrices with this pattern (used outside diffsol: benchmarks, tests).
    pub fn for_pattern(p: &crate::JacobianPattern) -> BandedLu {
        let (mut kl, mut ku) = (0, 0);
        for j in 0..p.n {
            for &i in &p.row_idx[p.col_ptr[j]..p.col_ptr[j + 1]] {
                kl = kl.max(i.saturating_sub(j));
                ku = ku.max(j.saturating_sub(i));
            }
        }
        let mut lu = BandedLu {
            n: p.n,
            kl,
            ku,
            ..Default::default()
        };
        lu.ab = vec![0.0; lu.ldab() * p.n];
        lu.ipiv = vec![0; p.n];
        lu.reach = vec![0; p.n];
        lu
    }

    /// Factorise the matrix with values `vals` in pattern `p`, in full.
    pub fn factor_values(
        &mut self,
        p: &crate::JacobianPattern,
        vals: &[f64],
    ) -> Result<(), String> {
        self.factored.clear();
        if self.refactor_values(&p.col_ptr, &p.row_idx, vals) {
            self.factored.extend_from_slice(vals);
        }
        self.failure.clone().map_or(Ok(()), Err)
    }

    /// Solve `A x = b` in place with the last factorisation.
    pub fn solve(&self, b: &mut [f64]) {
        self.solve_slice(b, false);
    }

    /// `dgbtf2`, specialised for the bandwidths levee's models have (`kl` = 5 on the uniform
    /// grid, 8 on the moving mesh) so that the inner loops have a fixed length.
    /// Factorise columns `start..n`, the columns before `start` being factorised already and
    /// the later ones brought up to step `start` ([`Self::replay_onto`]).
    fn factor_from(&mut self, start: usize) -> Result<(), String> {
        self.columns_factored += (self.n - start) as u64;
        match self.kl {
            5 => self.factor_with::<5>(start),
            8 => self.factor_with::<8>(start),
            _ => self.factor_with::<0>(start),
        }
    }

    /// Apply the row interchanges and eliminations of steps `< p` (unchanged, as the columns
    /// before `p` are) to the freshly loaded columns `p..`: only steps `p − kl − ku ..= p − 1`
    /// reach them, each up to its own `reach`.
    fn replay_onto(&mut self, p: usize) {
        let (n, kl, kv) = (self.n, self.kl, self.kl + self.ku);
        let ld = self.ldab();
        for j in p.saturating_sub(kv)..p {
            let km = kl.min(n - 1 - j);
            let jp = self.ipiv[j] - j;
            let lcol = j * ld + kv;
            for c in p..=self.reach[j] {
                let at = c * ld + kv + j - c; // A(j, c)
                if jp != 0 {
                    self.ab.swap(at, at + jp);
                }
                let ujc = self.ab[at];
                if ujc != 0.0 {
                    for k in 1..=km {
                        self.ab[at + k] -= self.ab[lcol + k] * ujc;
                    }
                }
            }
        }
    }

    /// Column by column: pivot search, row swap over the columns the pivot row reaches, then
    /// a rank-one update of the next `ju − j` columns. Every inner loop runs over a contiguous
    /// slice of at most `kl` entries (the sub-diagonal part of a column); `K = kl` (or 0 for
    /// any `kl`) fixes its length wherever the column is a full one.
    #[inline(always)]
    fn factor_with<const K: usize>(&mut self, start: usize) -> Result<(), String> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let kv = kl + ku;
        let ld = self.ldab();
        let tau = self.pivot_threshold;
        let ab = &mut self.ab[..];
        let mut ju = if start > 0 { self.reach[start - 1] } else { 0 };
        for j in start..n {
            let km = if K > 0 && j + K < n {
                K
            } else {
                kl.min(n - 1 - j)
            };
            // pivot search in column j, whose diagonal A(j, j) is at `col`
            let col = j * ld + kv;
            let (mut jp, mut best) = (0, ab[col].abs());
            for (i, v) in ab[col + 1..=col + km].iter().enumerate() {
                if v.abs() > best {
                    best = v.abs();
                    jp = i + 1;
                }
            }
            if jp != 0 && ab[col].abs() >= tau * best {
                jp = 0;
            }
            self.ipiv[j] = j + jp;
            if best == 0.0 || !best.is_finite() {
                return Err(format!("zero or non-finite pivot in column {j}"));
            }
            ju = ju.max((j + ku + jp).min(n - 1));
            self.reach[j] = ju;
            if jp != 0 {
                // A(j, c) and A(j + jp, c) for c = j..=ju: stride ld − 1 along a row
                for c in j..=ju {
                    let at = c * ld + kv + j - c;
                    ab.swap(at + jp, at);
                }
            }
            let inv = 1.0 / ab[col];
            ab[col + 1..=col + km].iter_mut().for_each(|v| *v *= inv);
            // columns c > j start at least ld − 1 ≥ km entries after this column's end
            let (head, tail) = ab.split_at_mut(col + km + 1);
            let l = &head[col + 1..];
            for c in j + 1..=ju {
                let at = c * ld + kv + j - c - (col + km + 1); // A(j, c) in `tail`
                let ujc = tail[at];
                if ujc == 0.0 {
                    continue;
                }
                if K > 0 && km == K {
                    let t: &mut [f64; K] = (&mut tail[at + 1..at + 1 + K]).try_into().unwrap();
                    let s: &[f64; K] = l.try_into().unwrap();
                    for k in 0..K {
                        t[k] -= s[k] * ujc;
                    }
                } else {
                    for (t, s) in tail[at + 1..=at + km].iter_mut().zip(l) {
                        *t -= s * ujc;
                    }
                }
            }
        }
        Ok(())
    }

    fn solve_slice(&self, b: &mut [f64], transpose: bool) {
        if transpose {
            return self.solve_transposed(b);
        }
        // fixed-length inner loops for the bandwidths levee's models have, as in
        // `factor_from` (the solves were 14 % of the default scene's run, perf)
        match (self.kl, self.ku) {
            (8, 8) => self.solve_with::<8, 16>(b),
            (5, 5) => self.solve_with::<5, 10>(b),
            _ => self.solve_with::<0, 0>(b),
        }
    }

    /// `Aᵀ x = b` in place: `Uᵀ` forward, then `Lᵀ` backward with the interchanges.
    fn solve_transposed(&self, b: &mut [f64]) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let kv = kl + ku;
        let ld = self.ldab();
        let ab = &self.ab[..];
        for j in 0..n {
            let col = j * ld + kv;
            let lo = j.saturating_sub(kv);
            let s: f64 = b[lo..j]
                .iter()
                .zip(&ab[col - (j - lo)..col])
                .map(|(x, u)| x * u)
                .sum();
            b[j] = (b[j] - s) / ab[col];
        }
        for j in (0..n.saturating_sub(1)).rev() {
            let km = kl.min(n - 1 - j);
            let col = j * ld + kv;
            let s: f64 = b[j + 1..=j + km]
                .iter()
                .zip(&ab[col + 1..=col + km])
                .map(|(x, l)| x * l)
                .sum();
            b[j] -= s;
            let l = self.ipiv[j];
            if l != j {
                b.swap(l, j);
            }
        }
    }

    /// `A x = b` in place (`dgbtrs`, no transpose): `L` forward with the row interchanges,
    /// then `U` backward, column by column (each column's part is contiguous). `K = kl` and
    /// `KV = kl + ku` (or 0 for any) fix the inner loops' lengths wherever a column is full.
    #[inline(always)]
    fn solve_with<const K: usize, const KV: usize>(&self, b: &mut [f64]) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let kv = kl + ku;
        let ld = self.ldab();
        let ab = &self.ab[..];
        for j in 0..n.saturating_sub(1) {
            let l = self.ipiv[j];
            if l != j {
                b.swap(l, j);
            }
            let bj = b[j];
            if bj == 0.0 {
                continue;
            }
            let col = j * ld + kv;
            if K > 0 && j + K < n {
                let t: &mut [f64; K] = (&mut b[j + 1..j + 1 + K]).try_into().unwrap();
                let s: &[f64; K] = (&ab[col + 1..col + 1 + K]).try_into().unwrap();
                for k in 0..K {
                    t[k] -= s[k] * bj;
                }
            } else {
                let km = kl.min(n - 1 - j);
                for (t, s) in b[j + 1..=j + km].iter_mut().zip(&ab[col + 1..=col + km]) {
                    *t -= s * bj;
                }
            }
        }
        for j in (0..n).rev() {
            let col = j * ld + kv;
            b[j] /= ab[col];
            let bj = b[j];
            if bj == 0.0 {
                continue;
            }
            if KV > 0 && j >= KV {
                let t: &mut [f64; KV] = (&mut b[j - KV..j]).try_into().unwrap();
                let s: &[f64; KV] = (&ab[col - KV..col]).try_into().unwrap();
                for k in 0..KV {
                    t[k] -= s[k] * bj;
                }
            } else {
                let lo = j.saturating_sub(kv);
                for (t, s) in b[lo..j].iter_mut().zip(&ab[col - (j - lo)..col]) {
                    *t -= s * bj;
                }
            }
        }
    }

    fn solve_impl(&self, x: &mut FaerVec<f64>, transpose: bool) -> Result<(), LaError> {
        if let Some(msg) = &self.failure {
            return Err(failure(msg.clone()));
        }
        if self.a.is_none() {
            return Err(failure("LU used before factorisation".into()));
        }
        let b = x.inner_mut().col_as_slice_mut(0);
        self.solve_slice(b, transpose);
        if b.iter().any(|v| !v.is_finite()) {
            return Err(failure("linear solve produced a non-finite vector".into()));
        }
        Ok(())
    }
}

impl BandedLu {
    /// Fill the band from the matrix's own values and factorise, in full (diffsol's Newton
    /// matrices: a new `c` changes every entry, so nothing is kept to compare the next with).
    pub(crate) fn refactor(&mut self) {
        let Some(a) = self.a.take() else {
            self.failure = Some("LU used before its sparsity was set".into());
            return;
        };
        let m = &a.inner()[0];
        self.factored.clear();
        self.refactor_values(m.col_ptr(), m.row_idx(), m.val());
        self.a = Some(a);
    }

    /// Fill the band from `vals` (in the matrix's pattern order) and factorise, only from the
    /// first column whose values differ from the last matrix factorised this way: the factors
    /// of the columns before it are unchanged (with partial pivoting too — step `j` reads only
    /// columns `≤ j`), and the inner Newton solve's refreshed matrices differ from the previous
    /// one only near the nodes that moved. `vals` is kept for that comparison by swapping it
    /// with the last one (so on return it holds an earlier matrix, or nothing): a copy of the
    /// ~1 MB of values per factorisation was 5 % of the default scene's run.
    pub(crate) fn refactor_owned(&mut self, vals: &mut Vec<f64>) {
        let Some(a) = self.a.take() else {
            self.failure = Some("LU used before its sparsity was set".into());
            return;
        };
        let m = &a.inner()[0];
        if self.refactor_values(m.col_ptr(), m.row_idx(), vals) {
            std::mem::swap(&mut self.factored, vals);
        } else {
            self.factored.clear();
        }
        self.a = Some(a);
    }

    /// Factorise the matrix with values `vals` in the pattern `(col_ptr, rows)` from the first
    /// column that differs from [`Self::factored`] (all of them if that is empty); whether it
    /// succeeded.
    fn refactor_values(&mut self, col_ptr: &[usize], rows: &[usize], vals: &[f64]) -> bool {
        let n = self.n;
        let first = if self.factored.len() == vals.len() {
            (0..n)
                .find(|&j| {
                    let r = col_ptr[j]..col_ptr[j + 1];
                    vals[r.clone()] != self.factored[r]
                })
                .unwrap_or(n)
        } else {
            0
        };
        if first == n {
            return self.failure.is_none(); // the matrix factorised last
        }
        let ld = self.ldab();
        self.ab[first * ld..].iter_mut().for_each(|v| *v = 0.0);
        for j in first..n {
            for k in col_ptr[j]..col_ptr[j + 1] {
                let at = self.idx(rows[k], j);
                self.ab[at] = vals[k];
            }
        }
        self.replay_onto(first);
        let result = self.factor_from(first);
        let ok = result.is_ok();
        self.failure = result
            .err()
            .map(|e| format!("banded LU failed (singular Newton matrix?): {e}"));
        ok
    }

    /// Whether the matrix's pattern is `(col_ptr, row_idx)`.
    pub(crate) fn pattern_is(&self, col_ptr: &[usize], row_idx: &[usize]) -> bool {
        self.a.as_ref().is_some_and(|a| {
            let m = &a.inner()[0];
            m.col_ptr() == col_ptr && m.row_idx() == row_idx
        })
    }

    /// Positions of the diagonal entries in the matrix's pattern.
    pub(crate) fn diagonal_positions(&self) -> Vec<usize> {
        let Some(a) = &self.a else { return Vec::new() };
        let m = &a.inner()[0];
        let mut out = Vec::new();
        for j in 0..m.ncols() {
            for k in m.col_ptr()[j]..m.col_ptr()[j + 1] {
                if m.row_idx()[k] == j {
                    out.push(k);
                }
            }
        }
        out
    }

    /// Whether the last factorisation succeeded.
    pub(crate) fn is_ok(&self) -> bool {
        self.failure.is_none()
    }

    /// Values of the last matrix set, in its pattern's order.
    pub(crate) fn matrix_values(&self) -> &[f64] {
        self.a.as_ref().map_or(&[], |a| a.inner()[0].val())
    }
}

impl LinearSolver<FaerSparseMat<f64>> for BandedLu {
    fn set_sparsity<
        C: LinearOp<T = f64, V = FaerVec<f64>, M = FaerSparseMat<f64>, C = FaerContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let a =
            FaerSparseMat::new_from_sparsity(op.nrows(), op.ncols(), op.sparsity(), *op.context());
        let m = &a.inner()[0];
        let (mut kl, mut ku) = (0usize, 0usize);
        for j in 0..m.ncols() {
            for &i in m.row_idx_of_col_raw(j) {
                if i > j {
                    kl = kl.max(i - j);
                } else {
                    ku = ku.max(j - i);
                }
            }
        }
        self.n = m.nrows();
        self.kl = kl;
        self.ku = ku;
        self.ab = vec![0.0; self.ldab() * self.n];
        self.ipiv = vec![0; self.n];
        self.reach = vec![0; self.n];
        self.factored.clear();
        self.failure = None;
        self.a = Some(a);
    }

    fn set_linearisation<
        C: LinearOp<T = f64, V = FaerVec<f64>, M = FaerSparseMat<f64>, C = FaerContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let _timer = PhaseTimer::start(Phase::Lu);
        let Some(mut a) = self.a.take() else {
            self.failure = Some("LU used before its sparsity was set".into());
            return;
        };
        op.matrix_inplace(&mut a);
        self.a = Some(a);
        self.refactor();
    }

    fn solve_in_place(&self, x: &mut FaerVec<f64>) -> Result<(), LaError> {
        timed(Phase::Solve, || self.solve_impl(x, false))
    }

    fn solve_transpose_in_place(&self, x: &mut FaerVec<f64>) -> Result<(), LaError> {
        self.solve_impl(x, true)
    }
}

#[cfg(test)]
#[path = "banded_lu_tests.rs"]
mod tests;
