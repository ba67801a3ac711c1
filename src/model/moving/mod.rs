//! The two-layer model on a mesh that moves with the liquid front (conservative ALE finite
//! volumes).
//!
//! On a fixed grid the liquid front crosses the cells one by one, and every arrival — the
//! cell's thickness rising from the film like `(t − t_a)^{1/3}` — costs the error control ~20
//! steps, so the step count grows like `N`. Here the mesh nodes are unknowns of the same ODE
//! system, and one node per front (a *knot*) moves so that no liquid crosses it: the front
//! never reaches a new cell.
//!
//! **States.** Per cell `c` (interleaved, so the Jacobian is banded):
//! `(q_u,c, q_l,c, x_{c+1})` with the cell contents `q = Δx_c h_c / Δ_ref` (`Δ_ref` the mean
//! cell width) and the cell's right node. The end nodes are fixed (the last cell's node slot
//! has zero rate). The contents obey, exactly as finite volumes in ALE form,
//!
//! ```text
//! dq_c/dt = −(F_{c+1} − F_c) / Δ_ref,    F_i = Q_i − (V_i⁺ w_i⁺ + V_i⁻ w_i⁻)
//! ```
//!
//! with `Q_i` the Kurganov–Tadmor flux at node `i` on the non-uniform mesh, `V_i = dx_i/dt`, and
//! the material the moving node sweeps taken upwind relative to its motion (`w⁺`, the limited
//! state of the cell it moves into, when `V > 0`), which keeps every term positivity-preserving.
//! `Σ q_c Δ_ref` of each layer is a linear invariant: conserved to round-off whatever the node
//! velocities are.
//!
//! **Node velocities.** A knot `k` moves with `V = Q_u / w_u⁺` (or `/ w_u⁻` when `Q_u < 0`), so
//! that `F_u = 0`: the liquid behind it is a material volume. It is slowed smoothly to rest
//! before it comes within a guard distance of a wall, and while the cell ahead of it is
//! squeezed (a front faster than its neighbours relax), so that no cell closes. Every other
//! node relaxes towards equidistribution of a fixed cell weight `ρ_c` within its zone (a
//! moving-mesh PDE of Huang & Russell's MMPDE5 type, discretised in the node index):
//!
//! ```text
//! V_i = (ρ_i Δ_i − ρ_{i−1} Δ_{i−1}) / (½(ρ_i + ρ_{i−1}) τ_z),   τ_z = π² τ / n_z²
//! ```
//!
//! so that the slowest mode of a zone of `n_z` cells relaxes in time `τ` (`mesh_relax`) and the
//! zone's cells keep their order (no tangling). Cells are uniform (`ρ = 1`) in the liquid zone
//! between the knots and geometrically graded (`ρ_c = r^{−d}`, `d` cells from the knot) in the
//! film zones between a knot and a wall, matched at the knot at the start.
//!
//! **Jacobian.** Every node `i` contributes three functions, `F_u, F_l, V`, of the 13 unknowns
//! of cells `i−2 … i+1` and nodes `i−2 … i+2`; they are written once in generic [`Real`]
//! arithmetic (the right-hand side) and differentiated exactly in two stages: each layer's
//! face states by hand over its 9 unknowns ([`faces`]), then the flux and
//! the node velocity on `Dual<8>` over the states and the middle nodes, chained. On
//! `Dual<13>` throughout, the Jacobian cost a third more. The pattern is a band of ±8.

pub mod build;
pub mod faces;
pub mod layout;

use crate::model::generic_rhs::GenericRhs;
use crate::model::physics::flux::{kt_flux, FaceStates, FluxParams, STENCIL};
use crate::model::physics::real::{Dual, Real};
use faces::{node, WindowGeometry, LOCAL};
pub use layout::{MeshLayout, NodeKind};
use levee_solvers::{JacobianPattern, LinearInvariant, OdeSystem};

/// Unknowns per cell: `q_u`, `q_l`, right node.
const PER_CELL: usize = 3;
/// Unknowns of one node's terms (cells `i−2 … i+1`, nodes `i−2 … i+2`).
const WINDOW: usize = 13;

/// The semi-discrete two-layer model on a moving mesh.
#[derive(Debug, Clone)]
pub struct MovingMeshModel {
    pub flux: FluxParams,
    a: f64,
    b: f64,
    cells: usize,
    dref: f64,
    /// Per node `0..=N`: its role.
    kinds: Vec<NodeKind>,
    /// Per cell: equidistribution weight `ρ_c`.
    weight: Vec<f64>,
    /// Initial node positions.
    nodes0: Vec<f64>,
    /// Per node: the inverse of its initial mean cell width `½(x_{i+1} − x_{i−1})`.
    inv_width0: Vec<f64>,
    /// A relaxing node stretched `s` times relaxes `s^stretch_power` times slower
    /// ([`MovingMeshModel::relax_velocity`]).
    stretch_power: u32,
    pattern: JacobianPattern,
    /// Per node `1..N−1` (index `i − 1`) and window slot: the value position of the node's
    /// first row in that column; its five rows `3i − 3 … 3i + 1` follow it contiguously.
    positions: Vec<[usize; WINDOW]>,
}

impl MovingMeshModel {
    /// The model on the initial mesh of `layout`.
    pub fn new(layout: &MeshLayout, flux: FluxParams) -> Result<Self, String> {
        let (nodes0, kinds, weight) = layout.build()?;
        let n = layout.cells;
        let len = PER_CELL * n;
        // pattern: every node's window feeds the rows of its two cells and its own node row
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); len];
        for i in 1..n {
            let rows = Self::rows_of(i);
            for s in 0..WINDOW {
                if let Some(g) = Self::global(i, s, n) {
                    cols[g].extend_from_slice(&rows);
                }
            }
        }
        for (c, col) in cols.iter_mut().enumerate() {
            col.push(c);
            col.sort_unstable();
            col.dedup();
        }
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for col in &cols {
            row_idx.extend_from_slice(col);
            col_ptr.push(row_idx.len());
        }
        let pattern = JacobianPattern {
            n: len,
            col_ptr,
            row_idx,
        };
        let mut positions = Vec::with_capacity(n - 1);
        for i in 1..n {
            let first = PER_CELL * (i - 1);
            let mut pos = [usize::MAX; WINDOW];
            for (s, p) in pos.iter_mut().enumerate() {
                if let Some(g) = Self::global(i, s, n) {
                    *p = pattern.position(first, g).expect("in pattern");
                    for k in 1..5 {
                        assert_eq!(pattern.position(first + k, g), Some(*p + k));
                    }
                }
            }
            positions.push(pos);
        }
        let mut inv_width0 = vec![0.0; n + 1];
        for i in 1..n {
            inv_width0[i] = 2.0 / (nodes0[i + 1] - nodes0[i - 1]);
        }
        let stretch_power = layout.relax_stretch;
        Ok(MovingMeshModel {
            inv_width0,
            stretch_power,
            flux,
            a: layout.a,
            b: layout.b,
            cells: n,
            dref: (layout.b - layout.a) / n as f64,
            kinds,
            weight,
            nodes0,
            pattern,
            positions,
        })
    }

    /// Rows fed by node `i`: `q_u, q_l` of cell `i−1`, node `i`'s own row, `q_u, q_l` of cell
    /// `i` — the five consecutive rows `3i − 3 … 3i + 1`.
    fn rows_of(i: usize) -> [usize; 5] {
        std::array::from_fn(|k| PER_CELL * (i - 1) + k)
    }

    /// Global index of window slot `s` of node `i` (window starts at `3i − 7`), if it is an
    /// unknown (not outside the state, not the fixed last node).
    #[inline]
    fn global(i: usize, s: usize, n: usize) -> Option<usize> {
        let g = (PER_CELL * i + s) as isize - 7;
        (g >= 0 && (g as usize) < PER_CELL * n && g as usize != PER_CELL * n - 1)
            .then_some(g as usize)
    }

    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Position of node `k` (0 … N) in a state: the walls are fixed, the others unknowns.
    #[inline(always)]
    fn node_at<R: Real>(&self, y: &[R], k: usize) -> R {
        if k == 0 {
            R::cst(self.a)
        } else if k == self.cells {
            R::cst(self.b)
        } else {
            y[PER_CELL * (k - 1) + 2]
        }
    }

    /// Node positions `x_0 … x_N` of a state.
    pub fn nodes(&self, y: &[f64]) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.cells + 1);
        x.push(self.a);
        for c in 0..self.cells - 1 {
            x.push(y[PER_CELL * c + 2]);
        }
        x.push(self.b);
        x
    }

    /// Indices of the knots (the nodes that follow the fronts).
    pub fn knots(&self) -> Vec<usize> {
        (0..self.kinds.len())
            .filter(|&i| matches!(self.kinds[i], NodeKind::Knot { .. }))
            .collect()
    }

    /// The first knot of a state that has entered the guard band it is moving into (where it
    /// is slowed to rest before a wall or the other front, so that liquid starts to cross it
    /// into the small film cells): its position, or `None`.
    pub fn knot_in_guard(&self, y: &[f64]) -> Option<f64> {
        let x = self.nodes(y);
        (0..x.len()).find_map(|i| match self.kinds[i] {
            NodeKind::Knot { lo, hi } => {
                let direction = x[i] - self.nodes0[i];
                (direction != 0.0 && guard_factor(x[i], lo, hi, direction) < 1.0).then_some(x[i])
            }
            _ => None,
        })
    }

    /// Initial node positions.
    pub fn initial_nodes(&self) -> &[f64] {
        &self.nodes0
    }

    /// The state with cell averages `(h_u, h_l)` on the initial mesh.
    pub fn pack(&self, h_u: &[f64], h_l: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; PER_CELL * self.cells];
        for c in 0..self.cells {
            let w = (self.nodes0[c + 1] - self.nodes0[c]) / self.dref;
            y[PER_CELL * c] = h_u[c] * w;
            y[PER_CELL * c + 1] = h_l[c] * w;
            y[PER_CELL * c + 2] = self.nodes0[c + 1];
        }
        y
    }

    /// Node positions and cell averages `(h_u, h_l)` of a state.
    pub fn unpack(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let x = self.nodes(y);
        let mut h_u = Vec::with_capacity(self.cells);
        let mut h_l = Vec::with_capacity(self.cells);
        for c in 0..self.cells {
            let w = self.dref / (x[c + 1] - x[c]);
            h_u.push(y[PER_CELL * c] * w);
            h_l.push(y[PER_CELL * c + 1] * w);
        }
        (x, h_u, h_l)
    }

    /// Smallest cell width of a state.
    pub fn min_width(&self, y: &[f64]) -> f64 {
        self.nodes(y)
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
    }

    /// Where the five nodes `i−2 … i+2` of node `i`'s window come from: node `k` itself
    /// (`None`), or beyond a wall its mirror image `offset − x_k` (`Some(offset)`).
    #[inline(always)]
    fn window_nodes(&self, i: usize) -> [(usize, Option<f64>); 5] {
        let n = self.cells as isize;
        let mut nodes = [(0, None); 5];
        for (j, node) in nodes.iter_mut().enumerate() {
            let k = i as isize - 2 + j as isize;
            *node = if k < 0 {
                ((-k) as usize, Some(2.0 * self.a))
            } else if k > n {
                ((2 * n - k) as usize, Some(2.0 * self.b))
            } else {
                (k as usize, None)
            };
        }
        nodes
    }

    /// Cells `i−2 … i+1` of node `i`'s window, mirrored beyond the ends.
    #[inline(always)]
    fn window_cells(&self, i: usize) -> [usize; 4] {
        let n = self.cells as isize;
        let mut cells = [0; 4];
        for (j, cell) in cells.iter_mut().enumerate() {
            let c = i as isize - 2 + j as isize;
            *cell = if c < 0 {
                (-c - 1) as usize
            } else if c >= n {
                (2 * n - 1 - c) as usize
            } else {
                c as usize
            };
        }
        cells
    }

    /// `F_u, F_l, V` of node `i` (1 ≤ i ≤ N−1) from accessors of the contents `q(cell, comp)`
    /// and node positions `x(node)` (the window's, [`Self::window_cells`],
    /// [`Self::window_nodes`]).
    #[inline(always)]
    fn node_terms<R: Real>(
        &self,
        i: usize,
        q: impl Fn(usize, usize) -> R,
        x: impl Fn(usize) -> R,
    ) -> [R; 3] {
        let xs: [R; 5] = self.window_nodes(i).map(|(k, mirror)| match mirror {
            None => x(k),
            Some(offset) => R::cst(offset) - x(k),
        });
        let cells = self.window_cells(i);
        let mut w = [R::cst(0.0); STENCIL];
        let mut xc = [R::cst(0.0); 4];
        let mut dx = [R::cst(0.0); 4];
        for (k, &c) in cells.iter().enumerate() {
            let width = xs[k + 1] - xs[k];
            let inv = width.recip().scale(self.dref);
            w[2 * k] = q(c, 0) * inv;
            w[2 * k + 1] = q(c, 1) * inv;
            xc[k] = (xs[k] + xs[k + 1]).scale(0.5);
            dx[k] = width;
        }
        let st = FaceStates::nonuniform(self.flux.limiter, &w, &xc, &dx);
        self.node_outputs(i, &st, &[xs[1], xs[2], xs[3]])
    }

    /// `F_u, F_l, V` of node `i` from its face states and the positions of nodes `i−1, i, i+1`.
    #[inline(always)]
    fn node_outputs<R: Real>(&self, i: usize, st: &FaceStates<R>, mid: &[R; 3]) -> [R; 3] {
        let (qu, ql) = kt_flux(&self.flux, st);
        let v = match self.kinds[i] {
            NodeKind::Fixed => R::cst(0.0),
            NodeKind::Knot { lo, hi } => {
                let carried = if qu.re() >= 0.0 { st.up } else { st.um };
                let speed = qu * carried.recip();
                let d = speed.re();
                speed * guard_factor(mid[1], lo, hi, d) * self.room_factor(i, mid, lo, hi, d)
            }
            NodeKind::Relax { rate } => {
                let (wl, wr) = (self.weight[i - 1], self.weight[i]);
                let v = ((mid[2] - mid[1]).scale(wr) - (mid[1] - mid[0]).scale(wl))
                    .scale(2.0 * rate / (wl + wr));
                self.relax_velocity(i, v, mid)
            }
        };
        // a node exactly at rest (an equidistributed zone: V = 0 to the last bit) takes the
        // V > 0 side, so the Jacobian keeps the ALE term's derivative −w⁺ dV/dx there; with
        // both sides zeroed it lost entries of size w n²/τ and Newton failed step after step
        let pos = |v: R| if v.re() >= 0.0 { v } else { R::cst(0.0) };
        let neg = |v: R| if v.re() < 0.0 { v } else { R::cst(0.0) };
        let f_u = qu - (pos(v) * st.up + neg(v) * st.um);
        let f_l = ql - (pos(v) * st.lp + neg(v) * st.lm);
        [f_u, f_l, v]
    }
}

impl GenericRhs for MovingMeshModel {
    fn rhs_generic<R: Real>(&self, y: &[R], dydt: &mut [R]) {
        let n = self.cells;
        let inv = 1.0 / self.dref;
        let zero = R::cst(0.0);
        let x = |k: usize| self.node_at(y, k);
        let q = |c: usize, comp: usize| y[PER_CELL * c + comp];
        let (mut fu_left, mut fl_left) = (zero, zero);
        for c in 0..n {
            let (fu, fl, v) = if c + 1 < n {
                let [fu, fl, v] = self.node_terms(c + 1, q, x);
                (fu, fl, v)
            } else {
                (zero, zero, zero)
            };
            dydt[PER_CELL * c] = -(fu - fu_left).scale(inv);
            dydt[PER_CELL * c + 1] = -(fl - fl_left).scale(inv);
            dydt[PER_CELL * c + 2] = v;
            fu_left = fu;
            fl_left = fl;
        }
    }
}

impl MovingMeshModel {
    /// A relaxing node's velocity `v` slowed by its stretch: `v / s^p` while its two cells'
    /// mean width is `s > 1` times its initial one, `v` otherwise (the equidistributed
    /// positions are the same; only the approach to them is slower).
    ///
    /// Why: a zone's fastest mode relaxes at ~4 n_z² / (π² τ), 4e7 per unit time at
    /// N = 8000, so a step of length `h` carries round-off of order `h` times that times
    /// ε |x| into a node, while Newton's tolerance shrinks like 1/N with the switch scale:
    /// the ratio grows like h N³, and late in a fine run Newton fails step after step
    /// (figure 2 at N = 8000: 5 457 of 5 534 Newton failures and 9 331 of 14 107 steps after
    /// t = 1e3; with p = 4, 8 523 steps and the same results). Late in a run the liquid zone has stretched
    /// with its front (7× at t = 1e5) and its front has slowed (its time scale ~ t), so a
    /// slower relaxation there costs no accuracy; a squeezed zone (the film ahead of a front)
    /// keeps its rate.
    #[inline(always)]
    fn relax_velocity<R: Real>(&self, i: usize, v: R, mid: &[R; 3]) -> R {
        if self.stretch_power == 0 {
            return v;
        }
        let stretch = (mid[2] - mid[0]).scale(0.5 * self.inv_width0[i]);
        if stretch.re() <= 1.0 {
            return v;
        }
        let mut f = stretch;
        for _ in 1..self.stretch_power {
            f = f * stretch;
        }
        v * f.recip()
    }
}

/// A knot slows while the cell ahead is below this fraction of its evenly squeezed width, and
/// stops at half of it ([`MovingMeshModel::room_factor`]).
const ROOM_FRACTION: f64 = 0.5;

impl MovingMeshModel {
    /// Keeps knot `i` from overrunning the node ahead of it (the cell between them must not
    /// close): 1 while that cell is at least [`ROOM_FRACTION`] of the width it would have if
    /// the zone ahead, up to `hi` (or down to `lo`), had been squeezed evenly since the start,
    /// 0 at half that. A front faster than the film zone's relaxation — a heavy deposit's —
    /// otherwise tangled the mesh: with 70 % of the cells between the fronts, the knot of
    /// the heavy-deposit extreme case passed its neighbour at t = 0.0295 and the run stopped.
    #[inline]
    fn room_factor<R: Real>(&self, i: usize, mid: &[R; 3], lo: f64, hi: f64, direction: f64) -> R {
        let x0 = &self.nodes0;
        let (gap, even) = if direction >= 0.0 {
            let scale = (x0[i + 1] - x0[i]) / (hi - x0[i]);
            (mid[2] - mid[1], (R::cst(hi) - mid[1]).scale(scale))
        } else {
            let scale = (x0[i] - x0[i - 1]) / (x0[i] - lo);
            (mid[1] - mid[0], (mid[1] - R::cst(lo)).scale(scale))
        };
        if !(even.re() > 0.0) {
            return R::cst(1.0);
        }
        let floor = ROOM_FRACTION * 0.5;
        smoothstep((gap * even.recip() - R::cst(floor)).scale(1.0 / floor))
    }
}

/// `3s² − 2s³` on `[0, 1]` (C¹), 0 below, 1 above.
#[inline]
fn smoothstep<R: Real>(s: R) -> R {
    if s.re() >= 1.0 {
        R::cst(1.0)
    } else if s.re() <= 0.0 {
        R::cst(0.0)
    } else {
        s * s * (R::cst(3.0) - s.scale(2.0))
    }
}

/// A knot slows to rest over this fraction of its zone `[lo, hi]` before reaching `lo` or
/// `hi`: narrow, since a slowed knot lets the liquid cross cells (see `GUARD_FRACTION` in
/// `run::setup` for the measurements).
const SLOWING_BAND: f64 = 0.05;

/// Smoothly brings a knot to rest as it nears `lo` (moving down) or `hi` (moving up): 1 until
/// it is within the slowing band of them, 0 at `lo` or `hi`.
#[inline]
fn guard_factor<R: Real>(x: R, lo: f64, hi: f64, direction: f64) -> R {
    let band = SLOWING_BAND * (hi - lo).abs().max(1e-300);
    let gap = if direction >= 0.0 {
        R::cst(hi) - x
    } else {
        x - R::cst(lo)
    };
    smoothstep(gap.scale(1.0 / band))
}

impl OdeSystem for MovingMeshModel {
    fn len(&self) -> usize {
        PER_CELL * self.cells
    }

    fn rhs_inplace(&self, y: &[f64], dydt: &mut [f64]) {
        self.rhs_generic(y, dydt);
    }

    fn jacobian_pattern(&self) -> JacobianPattern {
        self.pattern.clone()
    }

    /// Each layer's volume `Σ_c q_c Δ_ref`.
    fn linear_invariants(&self) -> Vec<LinearInvariant> {
        (0..2)
            .map(|comp| LinearInvariant {
                indices: (0..self.cells).map(|c| PER_CELL * c + comp).collect(),
                weights: vec![1.0; self.cells],
            })
            .collect()
    }

    /// As on the uniform grid, `√δ` times the smallest initial cell width.
    fn switch_scale(&self) -> Option<f64> {
        let dmin = self
            .nodes0
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        self.flux.yield_fn.transition_width().map(|w| w * dmin)
    }

    fn jacobian_inplace(&self, y: &[f64], values: &mut [f64]) {
        values.iter_mut().for_each(|v| *v = 0.0);
        for i in 1..self.cells {
            self.add_node_jacobian(i, y, 1.0, values);
        }
    }

    /// Node `i`'s terms depend on the unknowns of its window: for a node one of them moved by
    /// more than its tolerance, its contribution at `y_ref` is taken out of `values` and its
    /// contribution at `y` put in — both whole (the flux leaving one cell enters the next), so
    /// the columns still sum to zero over each layer's rows and the matrix keeps conserving.
    fn jacobian_update_inplace(&self, y: &[f64], y_ref: &[f64], tol: &[f64], values: &mut [f64]) {
        let n = self.cells;
        for i in 1..n {
            let moved = (0..WINDOW)
                .any(|s| Self::global(i, s, n).is_some_and(|g| (y[g] - y_ref[g]).abs() > tol[g]));
            if moved {
                self.add_node_jacobian(i, y_ref, -1.0, values);
                self.add_node_jacobian(i, y, 1.0, values);
            }
        }
    }
}

impl MovingMeshModel {
    /// Add `sign` times node `i`'s derivatives at `y` to `values` (rows `q_u, q_l` of cell
    /// `i−1`, of cell `i`, node `i`'s own row): each layer's face states with their partials
    /// by hand ([`WindowGeometry::layer`]), the flux and node velocity on `Dual<8>` over the
    /// states and the middle three nodes, chained to the window's 13 unknowns.
    #[inline]
    fn add_node_jacobian(&self, i: usize, y: &[f64], sign: f64, values: &mut [f64]) {
        let n = self.cells;
        let inv = 1.0 / self.dref;
        let base = (PER_CELL * i) as isize - 7;
        let slot = |g: usize| (g as isize - base) as usize;
        let nodes = self.window_nodes(i);
        let x = |k: usize| self.node_at(y, k);
        // each window node's position, its slot and the sign of its image (the walls are
        // fixed: no slot)
        let mut xs = [0.0; 5];
        let mut node_slot = [None; 5];
        for ((xj, ns), (k, mirror)) in xs.iter_mut().zip(node_slot.iter_mut()).zip(nodes) {
            *xj = match mirror {
                None => x(k),
                Some(offset) => offset - x(k),
            };
            let sign = if mirror.is_some() { -1.0 } else { 1.0 };
            *ns = (k != 0 && k != n).then(|| (slot(PER_CELL * (k - 1) + 2), sign));
        }
        let cells = self.window_cells(i);
        let mut q = [[0.0; 4]; 2];
        for (k, &c) in cells.iter().enumerate() {
            q[0][k] = y[PER_CELL * c];
            q[1][k] = y[PER_CELL * c + 1];
        }
        let geo = WindowGeometry::new(&xs, self.dref);
        let limiter = self.flux.limiter;
        let (u, l) = (geo.layer(limiter, &q[0]), geo.layer(limiter, &q[1]));
        let d = if self.flux.two_densities() {
            self.node_partials::<9>(i, &geo, &u, &l, &xs, &cells, &slot, &node_slot)
        } else {
            self.node_partials::<8>(i, &geo, &u, &l, &xs, &cells, &slot, &node_slot)
        };
        let [fu, fl, v] = &d;
        let pos = &self.positions[i - 1];
        for s in 0..WINDOW {
            if pos[s] == usize::MAX {
                continue;
            }
            let (du, dl) = (sign * fu[s] * inv, sign * fl[s] * inv);
            // F leaves cell i−1 and enters cell i; rows as in `rows_of`
            let block = &mut values[pos[s]..pos[s] + 5];
            block[0] -= du;
            block[1] -= dl;
            block[2] += sign * v[s];
            block[3] += du;
            block[4] += dl;
        }
    }

    /// Node `i`'s three outputs' partials over the window: the flux and node velocity on
    /// `Dual<K>` over the face states `(w⁻_u, w⁻_l, w⁺_u, w⁺_l, s)` — with the bed slope `s_l`
    /// as a sixth when `r ≠ 1` (`K = 9`) — and the middle three nodes, chained through each
    /// layer's hand-written partials. `K = 8` is the paper's model, operation for operation.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn node_partials<const K: usize>(
        &self,
        i: usize,
        geo: &WindowGeometry,
        u: &faces::LayerFace,
        l: &faces::LayerFace,
        xs: &[f64; 5],
        cells: &[usize; 4],
        slot: &impl Fn(usize) -> usize,
        node_slot: &[Option<(usize, f64)>; 5],
    ) -> [[f64; WINDOW]; 3] {
        let z = |k: usize, v: f64| Dual::<K>::var(v, k);
        // first of the three node seeds; the bed slope's seed (K = 9) sits before them
        let nb = K - 3;
        let sl = (l.w2 - l.w1) * geo.inv_mid();
        let st = FaceStates {
            um: z(0, u.m),
            lm: z(1, l.m),
            up: z(2, u.p),
            lp: z(3, l.p),
            s: z(4, ((u.w2 + l.w2) - (u.w1 + l.w1)) * geo.inv_mid()),
            sl: if K == 9 { z(5, sl) } else { Dual::cst(sl) },
        };
        let out = self.node_outputs(i, &st, &[z(nb, xs[1]), z(nb + 1, xs[2]), z(nb + 2, xs[3])]);
        // each output's partials over the window: through both layers' states and the slopes,
        // and directly through the middle three nodes
        let mut d = [[0.0; WINDOW]; 3];
        for (o, row) in out.iter().zip(d.iter_mut()) {
            let g = o.d;
            let mut local = [[0.0; LOCAL]; 2];
            let layers = [(u, g[0], g[2]), (l, g[1], g[3])];
            for ((f, m, p), lo) in layers.into_iter().zip(local.iter_mut()) {
                for j in 0..LOCAL {
                    lo[j] = m * f.dm[j] + p * f.dp[j] + g[4] * f.dslope[j];
                }
            }
            if K == 9 {
                for j in 0..LOCAL {
                    local[1][j] += g[5] * l.dslope[j];
                }
            }
            for k in 1..=3 {
                local[0][node(k)] += g[nb + k - 1];
            }
            for (k, &c) in cells.iter().enumerate() {
                row[slot(PER_CELL * c)] += local[0][k];
                row[slot(PER_CELL * c + 1)] += local[1][k];
            }
            for (k, ns) in node_slot.iter().enumerate() {
                if let Some((sl, sg)) = *ns {
                    row[sl] += sg * (local[0][node(k)] + local[1][node(k)]);
                }
            }
        }
        d
    }
}

#[cfg(test)]
mod tests;
