//! The bridge from [`OdeSystem`] to diffsol's operator traits.
//!
//! diffsol's closure builder discovers sparsity by probing with n×n dense vectors, which is
//! infeasible at 40 000 unknowns. Here the pattern comes from the system itself, and the
//! Jacobian values are refilled in place on every evaluation.

use crate::stats::phases::{self, timed, Phase};
use crate::{JacobianPattern, OdeSystem, Statistics};
use diffsol::{
    ConstantOp, FaerContext, FaerSparseMat, FaerVec, Matrix, NonLinearOp, NonLinearOpJacobian,
    OdeEquations, OdeEquationsRef, Op, UnitCallable, Vector, VectorCommon,
};
use faer::sparse::SymbolicSparseColMat;
use std::cell::{Cell, RefCell};

pub(crate) type T = f64;
pub(crate) type V = FaerVec<f64>;
pub(crate) type M = FaerSparseMat<f64>;
pub(crate) type C = FaerContext;

/// An [`OdeSystem`] dressed as diffsol [`OdeEquations`], counting its evaluations.
pub(crate) struct Equations<'a> {
    sys: &'a dyn OdeSystem,
    y0: Vec<f64>,
    pattern: JacobianPattern,
    ctx: C,
    pub(crate) rhs_calls: Cell<u64>,
    pub(crate) jac_calls: Cell<u64>,
    jac_scratch: RefCell<Vec<f64>>,
    /// What the banded LU of [`super::newton_refresh`] reads of diffsol's iterates (to keep
    /// the invariants and for inner Newton solves).
    trace: Option<super::newton_refresh::SharedTrace>,
}

impl<'a> Equations<'a> {
    pub(crate) fn new(
        sys: &'a dyn OdeSystem,
        y0: &[f64],
        trace: Option<super::newton_refresh::SharedTrace>,
    ) -> Result<Self, String> {
        let pattern = sys.jacobian_pattern();
        if pattern.n != sys.len() {
            return Err(format!(
                "Jacobian pattern is {}×{}, system has {} unknowns",
                pattern.n,
                pattern.n,
                sys.len()
            ));
        }
        pattern.check()?;
        if let Some(t) = &trace {
            t.borrow_mut().j_lin = vec![0.0; pattern.nnz()];
        }
        Ok(Equations {
            trace,
            sys,
            y0: y0.to_vec(),
            jac_scratch: RefCell::new(vec![0.0; pattern.nnz()]),
            pattern,
            ctx: C::default(),
            rhs_calls: Cell::new(0),
            jac_calls: Cell::new(0),
        })
    }

    fn sparsity(&self) -> SymbolicSparseColMat<usize> {
        let n = self.pattern.n;
        SymbolicSparseColMat::new_checked(
            n,
            n,
            self.pattern.col_ptr.clone(),
            None,
            self.pattern.row_idx.clone(),
        )
    }
}

macro_rules! impl_op {
    ($ty:ty, $eq:ident, $nparams:expr) => {
        impl Op for $ty {
            type T = T;
            type V = V;
            type M = M;
            type C = C;
            fn nstates(&self) -> usize {
                self.$eq().sys.len()
            }
            fn nout(&self) -> usize {
                self.$eq().sys.len()
            }
            fn nparams(&self) -> usize {
                $nparams
            }
            fn context(&self) -> &C {
                &self.$eq().ctx
            }
        }
    };
}

impl<'a> Equations<'a> {
    fn me(&self) -> &Equations<'a> {
        self
    }
}

/// The right-hand side operator.
pub(crate) struct Rhs<'b, 'a> {
    eq: &'b Equations<'a>,
}
impl<'a> Rhs<'_, 'a> {
    fn me(&self) -> &Equations<'a> {
        self.eq
    }
}

/// The initial condition.
pub(crate) struct Init<'b, 'a> {
    eq: &'b Equations<'a>,
}
impl<'a> Init<'_, 'a> {
    fn me(&self) -> &Equations<'a> {
        self.eq
    }
}

impl_op!(Equations<'_>, me, 0);
impl_op!(Rhs<'_, '_>, me, 0);
impl_op!(Init<'_, '_>, me, 0);

fn slice(v: &V) -> &[f64] {
    v.inner().col_as_slice(0)
}
fn slice_mut(v: &mut V) -> &mut [f64] {
    v.inner_mut().col_as_slice_mut(0)
}

impl NonLinearOp for Rhs<'_, '_> {
    fn call_inplace(&self, x: &V, _t: T, y: &mut V) {
        self.eq.rhs_calls.set(self.eq.rhs_calls.get() + 1);
        timed(Phase::Rhs, || {
            self.eq.sys.rhs_inplace(slice(x), slice_mut(y))
        });
        if let Some(t) = &self.eq.trace {
            let mut t = t.borrow_mut();
            t.x.clear();
            t.x.extend_from_slice(slice(x));
            t.f.clear();
            t.f.extend_from_slice(slice(y));
        }
    }
}

impl NonLinearOpJacobian for Rhs<'_, '_> {
    fn jac_mul_inplace(&self, x: &V, _t: T, v: &V, y: &mut V) {
        let mut vals = self.eq.jac_scratch.borrow_mut();
        self.eq.jac_calls.set(self.eq.jac_calls.get() + 1);
        timed(Phase::Jacobian, || {
            self.eq.sys.jacobian_inplace(slice(x), &mut vals)
        });
        self.eq.pattern.mul(&vals, slice(v), slice_mut(y));
    }

    fn jacobian_sparsity(&self) -> Option<<M as Matrix>::Sparsity> {
        Some(self.eq.sparsity())
    }

    fn jacobian_inplace(&self, x: &V, _t: T, y: &mut M) {
        self.eq.jac_calls.set(self.eq.jac_calls.get() + 1);
        let mats = y.inner_mut();
        let vals = mats[0].val_mut();
        timed(Phase::Jacobian, || {
            self.eq.sys.jacobian_inplace(slice(x), vals)
        });
        if let Some(t) = &self.eq.trace {
            t.borrow_mut().j_lin.copy_from_slice(vals);
        }
    }
}

impl ConstantOp for Init<'_, '_> {
    fn call_inplace(&self, _t: T, y: &mut V) {
        slice_mut(y).copy_from_slice(&self.eq.y0);
    }
}

impl<'b, 'a> OdeEquationsRef<'b> for Equations<'a> {
    type Mass = UnitCallable<M>;
    type Rhs = Rhs<'b, 'a>;
    type Root = UnitCallable<M>;
    type Init = Init<'b, 'a>;
    type Out = UnitCallable<M>;
    type Reset = UnitCallable<M>;
}

impl<'a> OdeEquations for Equations<'a> {
    fn rhs(&self) -> Rhs<'_, 'a> {
        Rhs { eq: self }
    }
    fn mass(&self) -> Option<UnitCallable<M>> {
        None
    }
    fn init(&self) -> Init<'_, 'a> {
        Init { eq: self }
    }
    fn set_params(&mut self, _p: &V) {}
    fn get_params(&self, _p: &mut V) {}
}

/// Statistics of a diffsol solve on [`Equations`]: diffsol's counters, the adapter's
/// evaluation counts, and the phase timers (reset with [`phases::reset`] at the start).
pub(crate) fn collect_statistics(
    d: &diffsol::ode_solver::OdeSolverStatistics,
    eq: &Equations<'_>,
    wall_seconds: f64,
    output_seconds: f64,
) -> Statistics {
    let p = phases::get();
    let extra = eq.trace.as_ref().map(|t| {
        let t = t.borrow();
        (t.extra_rhs, t.extra_jacobians, t.extra_lus, t.inner_solves)
    });
    let (extra_rhs, extra_jac, extra_lu, inner) = extra.unwrap_or_default();
    Statistics {
        steps: d.number_of_steps as u64,
        error_test_failures: d.number_of_error_test_failures as u64,
        newton_iterations: d.number_of_nonlinear_solver_iterations as u64,
        newton_failures: d.number_of_nonlinear_solver_fails as u64,
        lu_factorisations: d.number_of_linear_solver_setups as u64 + extra_lu,
        jacobian_evaluations: eq.jac_calls.get() + extra_jac,
        rhs_evaluations: eq.rhs_calls.get() + extra_rhs,
        inner_newton_solves: inner,
        wall_seconds,
        output_seconds,
        rhs_seconds: p.rhs,
        jacobian_seconds: p.jacobian,
        lu_seconds: p.lu,
        solve_seconds: p.solve,
    }
}

/// Copy a diffsol vector into a plain slice.
pub(crate) fn to_slice(v: &V) -> &[f64] {
    slice(v)
}

/// A diffsol vector of length `n`.
pub(crate) fn zeros(n: usize) -> V {
    V::zeros(n, C::default())
}
