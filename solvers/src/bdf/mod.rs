//! diffsol's adaptive variable-order BDF on an [`OdeSystem`](crate::OdeSystem) with its analytic sparse Jacobian.
//!
//! Outputs are produced by diffsol's dense interpolation between accepted steps, so requested
//! output times never force extra steps; the end time is hit exactly (diffsol's stop time).

mod banded_lu;
mod checked_lu;
pub(crate) mod equations;
pub(crate) mod newton_refresh;

pub use banded_lu::BandedLu;
pub use checked_lu::CheckedSparseLu;
pub use newton_refresh::NewtonLu;

use crate::driver::{build_problem, drive, not_started, start_clock, Common};
use crate::{Integrator, Observer, Outcome, Problem, Status};
use diffsol::LinearSolver;
use equations::M;

/// Linear solver for the Newton systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolverKind {
    /// Banded LU with partial pivoting, bandwidths read from the Jacobian pattern (default).
    #[default]
    Banded,
    /// faer's general sparse LU (symbolic analysis once, numeric per update).
    SparseLu,
}

/// BDF settings. Every field has a documented default ([`BdfSettings::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BdfSettings {
    /// Relative tolerance of the local error test (default 1e-6), in (0, 1).
    pub rtol: f64,
    /// Absolute tolerance, same for every unknown (default 1e-8), > 0.
    pub atol: f64,
    /// Step budget for the whole solve (default 10 000 000; diffsol's own default of 5000 is
    /// far too small for t = 1e5).
    pub max_steps: u64,
    /// Initial step size; `None` lets diffsol estimate it (default).
    pub h0: Option<f64>,
    /// Proportional gain of diffsol's PI step-size controller (default 0: pure I control,
    /// diffsol's default). 0.4 gives Gustafsson-style PI control.
    pub pi_proportional: f64,
    /// Integral gain of the step-size controller (default 0.5).
    pub pi_integral: f64,
    /// Newton iterations per attempt (default 10).
    pub max_newton_iterations: usize,
    /// Newton failures allowed within one step before giving up (default 20).
    pub max_newton_failures: usize,
    /// Newton convergence test scale (default 0.2, diffsol's), capped for systems with a
    /// switch scale ([`crate::driver::newton_tolerance`]).
    pub newton_tolerance: f64,
    /// Largest step growth factor (default 2).
    pub max_growth: f64,
    /// Steps between Newton matrix updates (default 1; diffsol's is 20).
    ///
    /// A stiff system whose Jacobian changes sharply with the state (a regularised switch that
    /// turns on across a small change of the state) makes modified Newton with a stale matrix
    /// fail and cut the step; a matrix refreshed every step avoids that (the measurement is in
    /// levee's ARCHITECTURE.md, "Design notes").
    pub update_jacobian_after_steps: usize,
    /// Steps between fresh Jacobian evaluations (default 1; diffsol's is 50).
    pub update_rhs_jacobian_after_steps: usize,
    /// Linear solver of the Newton systems (default banded).
    pub linear_solver: LinearSolverKind,
    /// A Newton update whose error-weighted norm exceeds this is replaced by the correction of
    /// a full Newton solve with the matrix refreshed at every inner iterate (default `None`:
    /// diffsol's modified Newton alone; banded solver only; see [`newton_refresh`]).
    pub newton_refresh: Option<f64>,
    /// The banded LU keeps the diagonal as the pivot while it is at least this fraction of the
    /// largest entry below it (default [`PIVOT_THRESHOLD`]; 1 is LAPACK's partial pivoting),
    /// in (0, 1].
    pub pivot_threshold: f64,
}

/// The default [`BdfSettings::pivot_threshold`]: UMFPACK's for its symmetric strategy (which
/// prefers the diagonal). Each row interchange lets the upper factor reach further, up to twice
/// a column's work; keeping the diagonal while it is not much smaller than the largest entry
/// below it interchanges far fewer rows and bounds the multipliers by 1/threshold (the
/// measurement is in levee's ARCHITECTURE.md, "Design notes").
pub const PIVOT_THRESHOLD: f64 = 1e-3;

impl Default for BdfSettings {
    fn default() -> Self {
        BdfSettings {
            rtol: 1e-6,
            atol: 1e-8,
            max_steps: 10_000_000,
            h0: None,
            pi_proportional: 0.0,
            pi_integral: 0.5,
            max_newton_iterations: 10,
            max_newton_failures: 20,
            newton_tolerance: 0.2,
            max_growth: 2.0,
            update_jacobian_after_steps: 1,
            update_rhs_jacobian_after_steps: 1,
            linear_solver: LinearSolverKind::Banded,
            newton_refresh: None,
            pivot_threshold: PIVOT_THRESHOLD,
        }
    }
}

impl BdfSettings {
    /// Check every field against its allowed range; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {v}: must be a finite number > 0"))
            }
        };
        if !(self.rtol > 0.0 && self.rtol < 1.0) {
            return Err(format!("rtol = {}: must be in (0, 1)", self.rtol));
        }
        pos("atol", self.atol)?;
        pos("newton_tolerance", self.newton_tolerance)?;
        if let Some(h0) = self.h0 {
            pos("h0", h0)?;
        }
        if !(self.max_growth > 1.0 && self.max_growth.is_finite()) {
            return Err(format!("max_growth = {}: must be > 1", self.max_growth));
        }
        if !(self.pi_proportional.is_finite() && self.pi_proportional >= 0.0) {
            return Err(format!(
                "pi_proportional = {}: must be >= 0",
                self.pi_proportional
            ));
        }
        pos("pi_integral", self.pi_integral)?;
        if !(self.pivot_threshold > 0.0 && self.pivot_threshold <= 1.0) {
            return Err(format!(
                "pivot_threshold = {}: must be in (0, 1]",
                self.pivot_threshold
            ));
        }
        if self.max_steps == 0 || self.max_newton_iterations == 0 {
            return Err("max_steps and max_newton_iterations must be >= 1".into());
        }
        Ok(())
    }
}

/// A linear solver for diffsol's Newton that may keep the system's linear invariants and run
/// the inner Newton solve of [`newton_refresh`] (only the banded LU does).
trait NewtonSolver<'p>: LinearSolver<M> {
    fn for_system(
        _sys: &'p dyn crate::OdeSystem,
        _inner: Option<(newton_refresh::SharedTrace, newton_refresh::InnerSettings)>,
        _pivot_threshold: f64,
    ) -> Self {
        Self::default()
    }
}

impl<'p> NewtonSolver<'p> for NewtonLu<'p> {
    fn for_system(
        sys: &'p dyn crate::OdeSystem,
        inner: Option<(newton_refresh::SharedTrace, newton_refresh::InnerSettings)>,
        pivot_threshold: f64,
    ) -> Self {
        NewtonLu::new(sys, inner, pivot_threshold)
    }
}

impl NewtonSolver<'_> for CheckedSparseLu {}

/// The BDF integrator.
#[derive(Debug, Clone, Copy, Default)]
pub struct Bdf {
    pub settings: BdfSettings,
}

impl Bdf {
    pub fn new(settings: BdfSettings) -> Self {
        Bdf { settings }
    }
}

impl Integrator for Bdf {
    fn name(&self) -> &'static str {
        "bdf"
    }

    fn integrate(&self, problem: &Problem<'_>, observer: &mut dyn Observer) -> Outcome {
        match self.settings.linear_solver {
            LinearSolverKind::Banded => self.integrate_with::<NewtonLu>(problem, observer),
            LinearSolverKind::SparseLu => self.integrate_with::<CheckedSparseLu>(problem, observer),
        }
    }
}

impl Bdf {
    fn integrate_with<'p, LS: NewtonSolver<'p>>(
        &self,
        problem: &Problem<'p>,
        observer: &mut dyn Observer,
    ) -> Outcome {
        let start = start_clock();
        let s = &self.settings;
        let common = Common {
            rtol: s.rtol,
            atol: s.atol,
            h0: s.h0,
            max_steps: s.max_steps,
            update_jacobian_after_steps: s.update_jacobian_after_steps,
            update_rhs_jacobian_after_steps: s.update_rhs_jacobian_after_steps,
            newton_tolerance: s.newton_tolerance,
        };
        // the banded LU reads diffsol's iterates: to keep the invariants, and for inner solves
        let trace = (s.linear_solver == LinearSolverKind::Banded)
            .then(newton_refresh::SharedTrace::default);
        let mut ode = match build_problem(problem, s.validate(), &common, trace.clone()) {
            Ok(ode) => ode,
            Err(status) => return not_started(problem, status),
        };
        let o = &mut ode.ode_options;
        o.max_nonlinear_solver_iterations = s.max_newton_iterations;
        o.max_nonlinear_solver_failures = s.max_newton_failures;
        o.max_timestep_growth = Some(s.max_growth);
        o.pi_control_proportional = s.pi_proportional;
        o.pi_control_integral = s.pi_integral;

        let solver = ode.bdf_state::<LS>().and_then(|state| {
            let inner = trace.clone().map(|t| {
                let settings = newton_refresh::InnerSettings {
                    threshold: s.newton_refresh,
                    tolerance: newton_refresh::INNER_TOLERANCE_FACTOR
                        * ode.ode_options.nonlinear_solver_tolerance,
                    max_iterations: s.max_newton_iterations,
                    rtol: s.rtol,
                    atol: s.atol,
                };
                (t, settings)
            });
            let lu = LS::for_system(problem.system, inner, s.pivot_threshold);
            diffsol::Bdf::<_, LS>::new(&ode, state, lu)
        });
        // bound to a local so the solver (which borrows `ode`) is dropped before `ode`
        #[allow(clippy::let_and_return)]
        let outcome = match solver {
            Ok(solver) => drive(solver, problem, observer, start, s.max_steps),
            Err(e) => not_started(problem, Status::InvalidProblem(e.to_string())),
        };
        outcome
    }
}
