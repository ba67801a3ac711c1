//! The ODE system interface every integrator works on.

/// Compressed-sparse-column pattern of a Jacobian: column `j` holds rows
/// `row_idx[col_ptr[j]..col_ptr[j + 1]]`, sorted ascending. Values are stored in the same order.
#[derive(Debug, Clone, PartialEq)]
pub struct JacobianPattern {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
}

impl JacobianPattern {
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Position of entry `(row, col)` in the value array, if stored.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let range = self.col_ptr[col]..self.col_ptr[col + 1];
        self.row_idx[range.clone()]
            .binary_search(&row)
            .ok()
            .map(|k| range.start + k)
    }

    /// `y = J x` for values `vals` stored in this pattern.
    pub fn mul(&self, vals: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (col, &xc) in x.iter().enumerate() {
            for k in self.col_ptr[col]..self.col_ptr[col + 1] {
                y[self.row_idx[k]] += vals[k] * xc;
            }
        }
    }

    /// Check structural validity (sorted rows, diagonal present, sizes).
    pub fn check(&self) -> Result<(), String> {
        if self.col_ptr.len() != self.n + 1 || self.col_ptr[0] != 0 {
            return Err("col_ptr must have n + 1 entries starting at 0".into());
        }
        if *self.col_ptr.last().unwrap_or(&0) != self.row_idx.len() {
            return Err("col_ptr[n] must equal the number of entries".into());
        }
        for col in 0..self.n {
            let rows = &self.row_idx[self.col_ptr[col]..self.col_ptr[col + 1]];
            if rows.windows(2).any(|w| w[0] >= w[1]) || rows.iter().any(|&r| r >= self.n) {
                return Err(format!("column {col}: rows not sorted or out of range"));
            }
            if rows.binary_search(&col).is_err() {
                return Err(format!("column {col}: diagonal entry missing"));
            }
        }
        Ok(())
    }
}

/// A linear invariant of an ODE system: `Σ_k weights_k f_{indices_k}(y) = 0` for every `y`
/// (a conserved volume), so that `Σ_k weights_k y_{indices_k}` is constant in time.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearInvariant {
    pub indices: Vec<usize>,
    pub weights: Vec<f64>,
}

/// An autonomous ODE system `dy/dt = f(y)` with an analytic sparse Jacobian.
///
/// Implementations must be pure: the same `y` gives the same output.
pub trait OdeSystem {
    /// Number of unknowns.
    fn len(&self) -> usize;
    /// `true` if the system has no unknowns.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// `dydt = f(y)`.
    fn rhs_inplace(&self, y: &[f64], dydt: &mut [f64]);
    /// The Jacobian's sparsity pattern: fixed for the life of the system and a superset of every
    /// entry that can be non-zero at any state. Must include the diagonal.
    fn jacobian_pattern(&self) -> JacobianPattern;
    /// `values` (laid out as [`Self::jacobian_pattern`]) `= ∂f/∂y` at `y`.
    fn jacobian_inplace(&self, y: &[f64], values: &mut [f64]);
    /// `values`, exactly the Jacobian at `y_ref` on entry, brought to the Jacobian at `y` where
    /// it matters: an implementation may update only the entries that depend on an unknown `k`
    /// with `|y_k − y_ref_k| > tol_k` and keep the others (the default recomputes all). With
    /// `tol = 0` the result must equal [`Self::jacobian_inplace`] at `y` to round-off, and any
    /// linear invariant of `f` (column sums) must survive. Used for the repeated matrix
    /// refreshes of a full Newton solve, where the state moves at a few places only.
    fn jacobian_update_inplace(&self, y: &[f64], _y_ref: &[f64], _tol: &[f64], values: &mut [f64]) {
        self.jacobian_inplace(y, values)
    }
    /// The system's linear invariants (default none). An implicit method's Newton matrix
    /// `I − cJ` then has the same invariants, and its linear solves are made to keep them
    /// exactly: with entries of size `c|J|` ~ 1e9 the round-off of the factorisation
    /// otherwise lets the invariant drift step by step.
    fn linear_invariants(&self) -> Vec<LinearInvariant> {
        Vec::new()
    }
    /// The size of a change in `y` that can switch `f` between regimes (a regularised kink),
    /// or `None` if `f` has no such switch (default).
    ///
    /// Implicit methods converge their Newton iterations to a fraction of this scale whatever
    /// the error tolerances: iterates that are only as accurate as a loose `rtol` scatter the
    /// state across the switch from step to step, and Newton then keeps failing (see
    /// [`crate::driver::newton_tolerance`]).
    fn switch_scale(&self) -> Option<f64> {
        None
    }
}
