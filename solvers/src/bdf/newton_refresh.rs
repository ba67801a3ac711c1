//! Newton through a switching stiff mode: when a Newton update of diffsol's BDF is far larger
//! than the error tolerance, the linear solve returns instead the correction of a full Newton
//! solve (the matrix `I − cJ` refreshed at every inner iterate).
//!
//! diffsol's BDF keeps the Newton matrix of the step's start for every iteration (modified
//! Newton). Where the Jacobian changes by orders of magnitude within a step — a stiff mode
//! switching on inside the step, as levee's granular layer does when a face starts to yield —
//! modified Newton diverges at the rate of that change (measured: rates 1e2–1e3) and the step
//! is cut by 0.3 again and again, until it is shorter than the stiff mode's time scale. True
//! Newton converges there in a few iterations. [`NewtonLu`] gives diffsol's Newton that
//! behaviour without changing diffsol: [`super::equations::Equations`] records the iterate the
//! residual `G(x) = x + ψ − c f(x)` was last evaluated at (with `f(x)`), so that from `G(x_k)`
//! (the right-hand side of the solve) `G(y) = G(x_k) + (y − x_k) − c (f(y) − f(x_k))` is known
//! for any `y`. The returned correction takes diffsol's next iterate to the converged point,
//! where its own convergence test then sees an update below tolerance; if the inner solve does
//! not converge, the plain modified-Newton update is returned and diffsol proceeds as before.
//! The first matrix of an inner solve is a whole Jacobian at `x_k`; the later ones are brought
//! from it only where the iterate moved ([`crate::OdeSystem::jacobian_update_inplace`]), since
//! such a switch is local.
//!
//! The same LU keeps the system's linear invariants ([`crate::OdeSystem::linear_invariants`])
//! exactly in every converging update: `I − cJ` has them (`wᵀ(I − cJ) = wᵀ`), but with entries
//! of size `c|J|` ~ 1e12 the factorisation's round-off does not.

use super::banded_lu::BandedLu;
use crate::stats::phases::{timed, Phase};
use crate::{LinearInvariant, OdeSystem};
use diffsol::{FaerContext, FaerSparseMat, FaerVec, LaError, Vector, VectorCommon};
use diffsol_la::{LinearOp, LinearSolver};
use std::cell::{Cell, RefCell};
use std::rc::Rc;

/// What [`super::equations::Equations`] records for the linear solver.
#[derive(Debug, Default)]
pub(crate) struct Trace {
    /// The last point the right-hand side was evaluated at, and `f` there.
    pub x: Vec<f64>,
    pub f: Vec<f64>,
    /// Jacobian values at diffsol's last linearisation point (to recover `c` of `I − cJ`).
    pub j_lin: Vec<f64>,
    /// Work done inside the linear solver: inner solves, and their rhs, Jacobian and LU counts.
    pub inner_solves: u64,
    pub extra_rhs: u64,
    pub extra_jacobians: u64,
    pub extra_lus: u64,
}

pub(crate) type SharedTrace = Rc<RefCell<Trace>>;

/// The inner solve stops when its update is below this many times diffsol's Newton tolerance:
/// diffsol's own next iteration, at the returned point with the matrix refreshed there, then
/// converges it (quadratically). A tighter factor costs Jacobians, a looser one Newton failures
/// (levee's ARCHITECTURE.md, "Design notes").
pub(crate) const INNER_TOLERANCE_FACTOR: f64 = 10.0;

/// After the first, the inner solve's matrices are refreshed only where the iterate moved from
/// `x_k` by more than this many error weights (`atol + rtol |y|`;
/// [`crate::OdeSystem::jacobian_update_inplace`]): the switch is local, so a partial refresh
/// touches few unknowns. A looser tolerance leaves the matrix stale and costs steps; a Jacobian
/// kept across inner solves would recompute nearly everything anyway (levee's ARCHITECTURE.md,
/// "Design notes").
pub(crate) const PARTIAL_REFRESH: f64 = 3.0;

/// Linear solves whose update has an error-weighted norm up to this keep the system's
/// invariants exactly ([`NewtonLu::keep_invariants`]). Only converging updates are mended: the
/// wild updates of diverging iterations carry large invariant errors, and mending them makes
/// those iterations worse (levee's ARCHITECTURE.md, "Design notes").
pub(crate) const KEEP_INVARIANTS_BELOW: f64 = 1.0;

/// Settings of the inner Newton solve.
#[derive(Debug, Clone, Copy)]
pub(crate) struct InnerSettings {
    /// Error-weighted norm of a modified-Newton update above which the inner solve runs
    /// (`None`: never; the LU then only keeps the invariants).
    pub threshold: Option<f64>,
    /// Converged when an inner update's weighted norm is below this.
    pub tolerance: f64,
    pub max_iterations: usize,
    pub rtol: f64,
    pub atol: f64,
}

struct Inner<'a> {
    sys: &'a dyn OdeSystem,
    trace: SharedTrace,
    settings: InnerSettings,
}

/// The banded LU of the Newton matrix, with the inner Newton solve described above.
#[derive(Default)]
pub struct NewtonLu<'a> {
    lu: RefCell<BandedLu>,
    inner: Option<Inner<'a>>,
    /// `c` of diffsol's Newton matrix `I − cJ`, recovered at each linearisation.
    c: Cell<f64>,
    /// Positions of the diagonal in the pattern.
    diagonal: Vec<usize>,
    /// Work arrays of the inner solve, laid out as the pattern: the Jacobian, the one at `x_k`,
    /// the Newton matrix.
    scratch: RefCell<[Vec<f64>; 3]>,
    /// The right-hand side of the last solve (`G(x_k)`), kept for the inner solve.
    rhs: RefCell<Vec<f64>>,
    /// The system's linear invariants, which every solve keeps exactly.
    invariants: Vec<LinearInvariant>,
}

impl<'a> NewtonLu<'a> {
    /// The LU for `sys`'s Newton matrices, keeping its linear invariants, and with the inner
    /// solve if `inner` is given.
    pub(crate) fn new(
        sys: &'a dyn OdeSystem,
        inner: Option<(SharedTrace, InnerSettings)>,
        pivot_threshold: f64,
    ) -> Self {
        NewtonLu {
            lu: RefCell::new(BandedLu::default().with_pivot_threshold(pivot_threshold)),
            inner: inner.map(|(trace, settings)| Inner {
                sys,
                trace,
                settings,
            }),
            invariants: sys.linear_invariants(),
            ..Default::default()
        }
    }

    /// Make `x`, a solution of `A x = b` for a Newton matrix with the system's invariants
    /// (`wᵀA = wᵀ`), keep them exactly — `wᵀx = wᵀb` — by the change `λ w_k |x_k|` (each
    /// component in proportion to itself, so that unknowns the update leaves alone stay
    /// alone). Only an update within [`KEEP_INVARIANTS_BELOW`] of the iterate `y` is mended:
    /// there the difference is the solve's round-off, which with entries of size `c|J|`
    /// ~ 1e12 reaches the invariant's last digits step after step; a wild update of a
    /// diverging iteration is left as the factorisation gives it.
    fn keep_invariants(&self, b: &[f64], x: &mut [f64], y: &[f64]) {
        let Some(inner) = &self.inner else { return };
        if y.len() != x.len() || weighted_norm(x, y, &inner.settings) > KEEP_INVARIANTS_BELOW {
            return;
        }
        for inv in &self.invariants {
            let (mut wb, mut wx, mut wwx) = (0.0, 0.0, 0.0);
            for (&k, &w) in inv.indices.iter().zip(&inv.weights) {
                wb += w * b[k];
                wx += w * x[k];
                wwx += w * w * x[k].abs();
            }
            let lambda = (wb - wx) / wwx;
            if lambda.is_finite() {
                for (&k, &w) in inv.indices.iter().zip(&inv.weights) {
                    x[k] += lambda * w * x[k].abs();
                }
            }
        }
    }
}

fn weighted_norm(d: &[f64], y: &[f64], s: &InnerSettings) -> f64 {
    let sum: f64 = d
        .iter()
        .zip(y)
        .map(|(d, y)| {
            let w = d / (s.atol + s.rtol * y.abs());
            w * w
        })
        .sum();
    (sum / d.len().max(1) as f64).sqrt()
}

impl NewtonLu<'_> {
    /// Refactorise at `y`: the Jacobian into `jac` — in full, or brought from `y_ref` where the
    /// state moved by more than `tol` — and `I − cJ` into `m`.
    fn refresh_at(
        &self,
        inner: &Inner<'_>,
        t: &mut Trace,
        y: &[f64],
        partial: Option<(&[f64], &[f64])>,
        jac: &mut [f64],
        m: &mut Vec<f64>,
    ) -> bool {
        let c = self.c.get();
        timed(Phase::Jacobian, || match partial {
            None => inner.sys.jacobian_inplace(y, jac),
            Some((y_ref, tol)) => inner.sys.jacobian_update_inplace(y, y_ref, tol, jac),
        });
        t.extra_jacobians += 1;
        // (the LU keeps the values it factorises by swapping them with `m`'s)
        m.clear();
        m.extend(jac.iter().map(|j| -c * j));
        for &k in &self.diagonal {
            m[k] += 1.0;
        }
        t.extra_lus += 1;
        let mut lu = self.lu.borrow_mut();
        timed(Phase::Lu, || lu.refactor_owned(m));
        lu.is_ok()
    }

    /// `G(y)` from `G(x_k)` into `g` (one rhs evaluation into `f`).
    #[allow(clippy::too_many_arguments)]
    fn residual(
        &self,
        inner: &Inner<'_>,
        t: &mut Trace,
        y: &[f64],
        g_k: &[f64],
        (x_k, f_k): (&[f64], &[f64]),
        f: &mut [f64],
        g: &mut [f64],
    ) {
        let c = self.c.get();
        timed(Phase::Rhs, || inner.sys.rhs_inplace(y, f));
        t.extra_rhs += 1;
        for k in 0..y.len() {
            g[k] = g_k[k] + (y[k] - x_k[k]) - c * (f[k] - f_k[k]);
        }
    }

    /// The full Newton correction for the residual `g_k = G(x_k)` at the last iterate `x_k`,
    /// or `None` if it does not converge.
    fn inner_solve(&self, inner: &Inner<'_>, g_k: &[f64]) -> Option<Vec<f64>> {
        let s = &inner.settings;
        let mut t = inner.trace.borrow_mut();
        t.inner_solves += 1;
        let (x_k, f_k) = (t.x.clone(), t.f.clone());
        let n = x_k.len();
        // from x_k itself, not from the wild first iterate x_k − d0: on the uniform grid that
        // start converged to spurious points (h < 0, where the mobility vanishes) and the
        // error test then rejected the step (N = 2500: 37 183 steps against 18 601)
        let mut y = x_k.clone();
        let (mut f, mut e, mut b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let nnz = t.j_lin.len();
        let mut scratch = self.scratch.borrow_mut();
        let [jac, base, m] = &mut *scratch;
        for v in [&mut *jac, &mut *base, &mut *m] {
            v.resize(nnz, 0.0);
        }
        let mut tol = vec![0.0; n];
        for it in 0..s.max_iterations {
            if y.iter().any(|v| !v.is_finite()) {
                return None;
            }
            if it == 0 {
                e.copy_from_slice(g_k);
            } else {
                self.residual(inner, &mut t, &y, g_k, (&x_k, &f_k), &mut f, &mut e);
            }
            // the first matrix in full at x_k; later ones only where the iterate moved
            let partial = (it > 0).then(|| {
                for (tk, yk) in tol.iter_mut().zip(&y) {
                    *tk = PARTIAL_REFRESH * (s.atol + s.rtol * yk.abs());
                }
                (x_k.as_slice(), tol.as_slice())
            });
            if it > 0 {
                jac.copy_from_slice(base);
            }
            if !self.refresh_at(inner, &mut t, &y, partial, jac, m) {
                return None;
            }
            if it == 0 {
                base.copy_from_slice(jac);
            }
            b.copy_from_slice(&e);
            self.lu.borrow().solve(&mut e);
            self.keep_invariants(&b, &mut e, &y);
            for (y, e) in y.iter_mut().zip(&e) {
                *y -= e;
            }
            let norm = weighted_norm(&e, &y, s);
            if !norm.is_finite() {
                return None;
            }
            if norm < s.tolerance {
                return Some(x_k.iter().zip(&y).map(|(a, b)| a - b).collect());
            }
        }
        None
    }
}

impl LinearSolver<FaerSparseMat<f64>> for NewtonLu<'_> {
    fn set_sparsity<
        C: LinearOp<T = f64, V = FaerVec<f64>, M = FaerSparseMat<f64>, C = FaerContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let lu = self.lu.get_mut();
        lu.set_sparsity(op);
        self.diagonal = lu.diagonal_positions();
        if let Some(inner) = &self.inner {
            // the Jacobian's values must be laid out as the Newton matrix's
            let p = inner.sys.jacobian_pattern();
            if !lu.pattern_is(&p.col_ptr, &p.row_idx) || self.diagonal.len() != p.n {
                self.inner = None;
            }
        }
    }

    fn set_linearisation<
        C: LinearOp<T = f64, V = FaerVec<f64>, M = FaerSparseMat<f64>, C = FaerContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let lu = self.lu.get_mut();
        lu.set_linearisation(op);
        if let Some(inner) = &self.inner {
            // c from the diagonal entry with the largest |J|: A_kk = 1 − c J_kk
            let t = inner.trace.borrow();
            let a = lu.matrix_values();
            let (mut best, mut c) = (0.0, 0.0);
            for &k in &self.diagonal {
                if t.j_lin[k].abs() > best {
                    best = t.j_lin[k].abs();
                    c = (1.0 - a[k]) / t.j_lin[k];
                }
            }
            // no diagonal Jacobian entry to read c from: no inner solves at this matrix
            self.c.set(if best > 0.0 && c.is_finite() {
                c
            } else {
                f64::NAN
            });
        }
    }

    fn solve_in_place(&self, x: &mut FaerVec<f64>) -> Result<(), LaError> {
        let mut g_k = self.rhs.borrow_mut();
        g_k.clear();
        g_k.extend_from_slice(x.inner().col_as_slice(0));
        self.lu.borrow().solve_in_place(x)?;
        let Some(inner) = &self.inner else {
            return Ok(());
        };
        self.keep_invariants(
            &g_k,
            x.inner_mut().col_as_slice_mut(0),
            &inner.trace.borrow().x,
        );
        let Some(threshold) = inner.settings.threshold else {
            return Ok(());
        };
        let big = {
            let t = inner.trace.borrow();
            t.x.len() == g_k.len()
                && self.c.get().is_finite()
                && weighted_norm(x.inner().col_as_slice(0), &t.x, &inner.settings) > threshold
        };
        if big {
            match self.inner_solve(inner, &g_k) {
                Some(mut d) => {
                    // each inner solve keeps them, so the total correction does exactly too
                    self.keep_invariants(&g_k, &mut d, &inner.trace.borrow().x);
                    x.inner_mut().col_as_slice_mut(0).copy_from_slice(&d)
                }
                None => {
                    // back to the step's own matrix; the plain update stands
                    inner.trace.borrow_mut().extra_lus += 1;
                    let mut lu = self.lu.borrow_mut();
                    timed(Phase::Lu, || lu.refactor());
                }
            }
        }
        Ok(())
    }

    fn solve_transpose_in_place(&self, x: &mut FaerVec<f64>) -> Result<(), LaError> {
        self.lu.borrow().solve_transpose_in_place(x)
    }
}
