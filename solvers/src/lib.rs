//! Time integrators for levee.
//!
//! This crate knows nothing of granular physics. A problem is any autonomous ODE system
//! `dy/dt = f(y)` implementing [`OdeSystem`], with an analytic sparse Jacobian whose pattern is
//! fixed for the life of the system. Every integrator implements [`Integrator`]: it advances a
//! [`Problem`] to its end time, hands the state at every requested output time to an
//! [`Observer`], and returns an [`Outcome`] carrying a [`Status`] (how the solve ended) and
//! [`Statistics`] (what it cost).
//!
//! * [`Bdf`] — diffsol's variable-order adaptive BDF with a checked sparse LU.
//! * [`Rk4`] — classical fixed-step explicit Runge–Kutta, the reference of convergence studies.

// Numerical kernels index several arrays in lock-step (LAPACK-style loops, stencils), and
// `!(x > y)` is the deliberate NaN-rejecting form of range checks.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod bdf;
mod driver;
pub mod observer;
pub mod rk4;
pub mod samples;
pub mod sdirk;
pub mod stats;
pub mod status;
pub mod system;

pub use bdf::{Bdf, BdfSettings, LinearSolverKind};
pub use driver::{newton_tolerance, SWITCH_FRACTION};
pub use observer::{NullObserver, Observer, Recorder};
pub use rk4::Rk4;
pub use stats::Statistics;
pub use status::{Status, StopInfo};
pub use system::{JacobianPattern, LinearInvariant, OdeSystem};

/// An initial-value problem: advance `system` from `y0` at `t0` to `t_end`, reporting the state
/// at each of `output_times` (sorted, within `(t0, t_end]`).
pub struct Problem<'a> {
    pub system: &'a dyn OdeSystem,
    pub y0: &'a [f64],
    pub t0: f64,
    pub t_end: f64,
    pub output_times: &'a [f64],
}

/// How a solve ended, what it cost, and the last state it reached.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub status: Status,
    pub stats: Statistics,
    /// Time of `y` (the last accepted step, or `t_end` on completion).
    pub t: f64,
    /// Last state reached.
    pub y: Vec<f64>,
}

/// A time integrator.
pub trait Integrator {
    /// Short method name, e.g. `"bdf"`.
    fn name(&self) -> &'static str;
    /// Advance `problem` to its end time.
    fn integrate(&self, problem: &Problem<'_>, observer: &mut dyn Observer) -> Outcome;
}

/// Check the problem's own consistency before integrating (sizes, times).
pub(crate) fn check_problem(problem: &Problem<'_>) -> Result<(), String> {
    let n = problem.system.len();
    if problem.y0.len() != n {
        return Err(format!(
            "initial state has {} entries, system has {n}",
            problem.y0.len()
        ));
    }
    if !(problem.t_end > problem.t0) {
        return Err(format!(
            "end time {} is not after start time {}",
            problem.t_end, problem.t0
        ));
    }
    let mut last = problem.t0;
    for &t in problem.output_times {
        if !(t > last || (t == last && t > problem.t0)) || t > problem.t_end {
            return Err(format!(
                "output times must increase within ({}, {}]; got {t} after {last}",
                problem.t0, problem.t_end
            ));
        }
        last = t;
    }
    if problem.y0.iter().any(|v| !v.is_finite()) {
        return Err("initial state is not finite".into());
    }
    Ok(())
}
