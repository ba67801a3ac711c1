//! The semi-discrete two-layer model: conservative finite volumes on a cell-centred grid.
//!
//! State vector ordered by cell, `y = (h_u,0, h_l,0, h_u,1, h_l,1, …)`, so the Jacobian is
//! block-banded. Each layer obeys `dh_j/dt = −(A_{j+½} Q_{j+½} − A_{j−½} Q_{j−½}) / V_j` with
//! the face fluxes of [`crate::model::physics::flux`], the face areas `A` and cell volumes `V`
//! of the grid's [`crate::model::grid::Geometry`] (`A = 1`, `V = Δx` planar; `A = r`,
//! `V = r_j Δx` on annuli) and `Q = 0` on the two end faces (the axis `r = 0` is one, with
//! mirror ghosts), so the discrete volume `Σ V_j h_j` of each layer is conserved to round-off
//! whatever the fluxes are.
//!
//! The Jacobian is assembled from the exact derivatives of every face flux (see
//! [`crate::model::physics::real`]); its pattern, a block-pentadiagonal band of 2×2 blocks
//! (cells `j−2 … j+2`), is fixed and covers every limiter and yield branch.

use crate::model::generic_rhs::GenericRhs;
use crate::model::grid::Grid;
use crate::model::physics::flux::{face_flux, FluxParams, STENCIL};
use crate::model::physics::real::{Dual, Real};
use levee_solvers::{JacobianPattern, LinearInvariant, OdeSystem};

/// The semi-discrete two-layer model on a grid.
#[derive(Debug, Clone)]
pub struct UniformModel {
    pub grid: Grid,
    pub flux: FluxParams,
    /// First stored row of each column (column-major band).
    first_row: Vec<usize>,
    pattern: JacobianPattern,
}

/// Cells spanned by the Jacobian band on each side.
const BAND: usize = 2;

impl UniformModel {
    pub fn new(grid: Grid, flux: FluxParams) -> Self {
        let n = grid.cells();
        let mut col_ptr = Vec::with_capacity(2 * n + 1);
        let mut row_idx = Vec::new();
        let mut first_row = Vec::with_capacity(2 * n);
        col_ptr.push(0);
        for c in 0..n {
            let lo = c.saturating_sub(BAND);
            let hi = (c + BAND).min(n - 1);
            for _comp in 0..2 {
                first_row.push(2 * lo);
                row_idx.extend(2 * lo..2 * hi + 2);
                col_ptr.push(row_idx.len());
            }
        }
        let pattern = JacobianPattern {
            n: 2 * n,
            col_ptr,
            row_idx,
        };
        UniformModel {
            grid,
            flux,
            first_row,
            pattern,
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.grid.cells()
    }

    /// Interleave layer thicknesses into a state vector.
    pub fn pack(h_u: &[f64], h_l: &[f64]) -> Vec<f64> {
        h_u.iter().zip(h_l).flat_map(|(u, l)| [*u, *l]).collect()
    }

    /// Split a state vector into `(h_u, h_l)`.
    pub fn unpack(y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let h_u = y.iter().step_by(2).copied().collect();
        let h_l = y.iter().skip(1).step_by(2).copied().collect();
        (h_u, h_l)
    }

    /// Cell of stencil slot `k` (0..4) of face `j+½`, with mirror ghosts at the ends.
    #[inline]
    fn stencil_cell(&self, j: usize, k: usize) -> usize {
        let n = self.cells() as isize;
        let c = j as isize - 1 + k as isize;
        if c < 0 {
            -c - 1
        } else if c >= n {
            2 * n - 1 - c
        } else {
            c
        }
        .clamp(0, n - 1) as usize
    }

    /// Face fluxes `(Q_u, Q_l)` of the interior face `j+½` (0 ≤ j < N−1).
    #[inline]
    fn face_values<R: Real>(&self, y: &[R], j: usize) -> (R, R) {
        let mut w = [R::cst(0.0); STENCIL];
        for k in 0..4 {
            let c = self.stencil_cell(j, k);
            w[2 * k] = y[2 * c];
            w[2 * k + 1] = y[2 * c + 1];
        }
        face_flux(&self.flux, &w)
    }
}

impl GenericRhs for UniformModel {
    fn rhs_generic<R: Real>(&self, y: &[R], dydt: &mut [R]) {
        let n = self.cells();
        let g = &self.grid;
        let zero = R::cst(0.0);
        let (mut qu_left, mut ql_left) = (zero, zero);
        for j in 0..n {
            // area-weighted fluxes A Q (A = 1 planar: exactly the unweighted scheme)
            let (qu_right, ql_right) = if j + 1 < n {
                let (a, b) = self.face_values(y, j);
                (a.scale(g.face_area[j]), b.scale(g.face_area[j]))
            } else {
                (zero, zero)
            };
            dydt[2 * j] = -(qu_right - qu_left).scale(g.inv_volume[j]);
            dydt[2 * j + 1] = -(ql_right - ql_left).scale(g.inv_volume[j]);
            qu_left = qu_right;
            ql_left = ql_right;
        }
    }
}

impl UniformModel {
    /// Fluxes `Q` (not weighted by the face area) at every face, `N + 1` values per layer
    /// including the zero end faces (diagnostics and tests).
    pub fn fluxes(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.cells();
        let mut qu = vec![0.0; n + 1];
        let mut ql = vec![0.0; n + 1];
        for j in 0..n - 1 {
            let (a, b) = self.face_values(y, j);
            qu[j + 1] = a;
            ql[j + 1] = b;
        }
        (qu, ql)
    }

    #[inline]
    fn position(&self, row: usize, col: usize) -> usize {
        self.pattern.col_ptr[col] + row - self.first_row[col]
    }
}

impl OdeSystem for UniformModel {
    fn len(&self) -> usize {
        2 * self.cells()
    }

    fn rhs_inplace(&self, y: &[f64], dydt: &mut [f64]) {
        self.rhs_generic(y, dydt);
    }

    fn jacobian_pattern(&self) -> JacobianPattern {
        self.pattern.clone()
    }

    /// Each layer's volume `Σ_j V_j h_j` (`V_j` the cell's volume in the grid's geometry).
    fn linear_invariants(&self) -> Vec<LinearInvariant> {
        let n = self.cells();
        (0..2)
            .map(|comp| LinearInvariant {
                indices: (0..n).map(|j| 2 * j + comp).collect(),
                weights: self.grid.inv_volume[..n].iter().map(|v| 1.0 / v).collect(),
            })
            .collect()
    }

    /// A slope change of `√δ` switches a face between rigid and yielded; across one cell that
    /// is a change of `√δ Δx` in `H`.
    fn switch_scale(&self) -> Option<f64> {
        self.flux
            .yield_fn
            .transition_width()
            .map(|w| w * self.grid.dx)
    }

    fn jacobian_inplace(&self, y: &[f64], values: &mut [f64]) {
        values.iter_mut().for_each(|v| *v = 0.0);
        let n = self.cells();
        let g = &self.grid;
        for j in 0..n - 1 {
            // seeded in place (as in `MovingMeshModel::add_node_jacobian`)
            let mut w = [Dual::<STENCIL>::cst(0.0); STENCIL];
            let mut cols = [0usize; STENCIL];
            for k in 0..4 {
                let c = self.stencil_cell(j, k);
                for comp in 0..2 {
                    let slot = 2 * k + comp;
                    w[slot].v = y[2 * c + comp];
                    w[slot].d[slot] = 1.0;
                    cols[slot] = 2 * c + comp;
                }
            }
            let (qu, ql) = face_flux(&self.flux, &w);
            // A Q_{j+½} leaves cell j and enters cell j+1
            let (out, inn) = (g.inv_volume[j], g.inv_volume[j + 1]);
            for (slot, &col) in cols.iter().enumerate() {
                for (comp, q) in [(0, &qu), (1, &ql)] {
                    let d = q.d[slot] * g.face_area[j];
                    if d != 0.0 {
                        values[self.position(2 * j + comp, col)] -= d * out;
                        values[self.position(2 * (j + 1) + comp, col)] += d * inn;
                    }
                }
            }
        }
    }
}
