//! The right-hand side written once, generically: what lets the Jacobian checks evaluate a
//! discretisation in double-double arithmetic with the very code that runs in `f64`.

use crate::model::physics::real::Real;

/// A right-hand side written once in generic [`Real`] arithmetic: `f64` is
/// [`levee_solvers::OdeSystem::rhs_inplace`], double-double the finite-difference oracle of
/// the Jacobian check.
pub trait GenericRhs {
    fn rhs_generic<R: Real>(&self, y: &[R], dydt: &mut [R]);
}
