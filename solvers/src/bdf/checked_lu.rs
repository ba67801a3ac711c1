//! Sparse LU of the Newton matrix that reports failure instead of panicking.
//!
//! diffsol's `FaerSparseLU` panics when faer cannot factorise (a singular or non-finite
//! matrix). This solver does the same faer work — symbolic analysis once, numeric
//! factorisation per Newton-matrix update, both reusing their buffers — but keeps the failure
//! and returns it from the next solve. diffsol then treats it as a Newton failure and cuts the
//! step, and the run ends with a documented status if that keeps happening.

use crate::stats::phases::{timed, Phase, PhaseTimer};
use diffsol::{
    FaerContext, FaerSparseMat, FaerVec, LaError, Matrix, MatrixCommon, Vector, VectorCommon,
};
use diffsol_la::error::LinearSolverError;
use diffsol_la::{LinearOp, LinearSolver};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::{Conj, Par};
use std::cell::RefCell;

struct Factorisation {
    a: FaerSparseMat<f64>,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    factor_scratch: MemBuffer,
    solve_scratch: RefCell<MemBuffer>,
}

/// faer sparse LU with failures as errors.
#[derive(Default)]
pub struct CheckedSparseLu {
    lu: Option<Factorisation>,
    failure: Option<String>,
}

fn failure(msg: String) -> LaError {
    LaError::LinearSolverError(LinearSolverError::Other(msg))
}

impl CheckedSparseLu {
    fn solve_impl(&self, x: &mut FaerVec<f64>, transpose: bool) -> Result<(), LaError> {
        if let Some(msg) = &self.failure {
            return Err(failure(msg.clone()));
        }
        let Some(lu) = self.lu.as_ref() else {
            return Err(failure("LU used before factorisation".into()));
        };
        let lu_ref = LuRef::new_unchecked(&lu.symbolic, &lu.numeric);
        let mut scratch = lu.solve_scratch.borrow_mut();
        let stack = MemStack::new(&mut scratch);
        let rhs = x.inner_mut().as_mut();
        if transpose {
            lu_ref.solve_transpose_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
        } else {
            lu_ref.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
        }
        if x.inner().col_as_slice(0).iter().any(|v| !v.is_finite()) {
            return Err(failure("linear solve produced a non-finite vector".into()));
        }
        Ok(())
    }
}

impl LinearSolver<FaerSparseMat<f64>> for CheckedSparseLu {
    fn set_sparsity<
        C: LinearOp<T = f64, V = FaerVec<f64>, M = FaerSparseMat<f64>, C = FaerContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let a =
            FaerSparseMat::new_from_sparsity(op.nrows(), op.ncols(), op.sparsity(), *op.context());
        self.failure = None;
        match factorize_symbolic_lu(a.inner()[0].symbolic(), Default::default()) {
            Ok(symbolic) => {
                let factor_scratch = MemBuffer::new(
                    symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
                );
                let solve_scratch = RefCell::new(MemBuffer::new(
                    symbolic
                        .solve_in_place_scratch::<f64>(1, Par::Seq)
                        .or(symbolic.solve_transpose_in_place_scratch::<f64>(1, Par::Seq)),
                ));
                self.lu = Some(Factorisation {
                    a,
                    symbolic,
                    numeric: NumericLu::new(),
                    factor_scratch,
                    solve_scratch,
                });
            }
            Err(e) => {
                self.lu = None;
                self.failure = Some(format!("symbolic LU analysis failed: {e:?}"));
            }
        }
    }

    fn set_linearisation<
        C: LinearOp<T = f64, V = FaerVec<f64>, M = FaerSparseMat<f64>, C = FaerContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let _timer = PhaseTimer::start(Phase::Lu);
        let Some(lu) = self.lu.as_mut() else {
            self.failure = Some("LU used before its sparsity was set".into());
            return;
        };
        op.matrix_inplace(&mut lu.a);
        let block = &lu.a.inner()[0];
        if block.val().iter().any(|v| !v.is_finite()) {
            self.failure = Some("Newton matrix has non-finite entries".into());
            return;
        }
        self.failure = lu
            .symbolic
            .factorize_numeric_lu(
                &mut lu.numeric,
                block.as_ref(),
                Par::Seq,
                MemStack::new(&mut lu.factor_scratch),
                Default::default(),
            )
            .err()
            .map(|e| format!("LU factorisation failed (singular Newton matrix?): {e:?}"));
    }

    fn solve_in_place(&self, x: &mut FaerVec<f64>) -> Result<(), LaError> {
        timed(Phase::Solve, || self.solve_impl(x, false))
    }

    fn solve_transpose_in_place(&self, x: &mut FaerVec<f64>) -> Result<(), LaError> {
        self.solve_impl(x, true)
    }
}
