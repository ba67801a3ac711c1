//! diffsol's singly diagonally implicit Runge–Kutta methods (TR-BDF2, ESDIRK34) on an
//! [`OdeSystem`](crate::OdeSystem) with its analytic sparse Jacobian.
//!
//! Same adapter ([`crate::bdf`]'s `Equations`) and linear solvers as [`crate::Bdf`]; outputs come
//! from diffsol's dense interpolation, and the end time is hit exactly (diffsol's stop time).
//! One-step methods: unlike BDF they need no history, so their cost per step is several Newton
//! solves (one per implicit stage) but they restart cheaply after a step-size cut.

use crate::bdf::equations::M;
use crate::bdf::{BandedLu, CheckedSparseLu, LinearSolverKind};
use crate::driver::{build_problem, drive, not_started, start_clock, Common};
use crate::{Integrator, Observer, Outcome, Problem, Status};
use diffsol::LinearSolver;

/// Which SDIRK tableau.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SdirkMethod {
    /// TR-BDF2 (order 2, L-stable, embedded order-3 error estimate).
    TrBdf2,
    /// ESDIRK34 (order 3, four stages, L-stable).
    Esdirk34,
}

/// SDIRK settings. Every field has a documented default ([`SdirkSettings::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdirkSettings {
    /// Relative tolerance (default 1e-6), in (0, 1).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-8), > 0.
    pub atol: f64,
    /// Step budget (default 10 000 000).
    pub max_steps: u64,
    /// Initial step size; `None` lets diffsol estimate it (default).
    pub h0: Option<f64>,
    /// Steps between Newton matrix updates (default 1, as for [`crate::BdfSettings`]).
    pub update_jacobian_after_steps: usize,
    /// Steps between fresh Jacobian evaluations (default 1).
    pub update_rhs_jacobian_after_steps: usize,
    /// Linear solver of the Newton systems (default banded).
    pub linear_solver: LinearSolverKind,
    /// Newton convergence test scale (default 0.2, diffsol's), capped for systems with a
    /// switch scale ([`crate::driver::newton_tolerance`]).
    pub newton_tolerance: f64,
}

impl Default for SdirkSettings {
    fn default() -> Self {
        SdirkSettings {
            rtol: 1e-6,
            atol: 1e-8,
            max_steps: 10_000_000,
            h0: None,
            update_jacobian_after_steps: 1,
            update_rhs_jacobian_after_steps: 1,
            linear_solver: LinearSolverKind::Banded,
            newton_tolerance: 0.2,
        }
    }
}

impl SdirkSettings {
    /// Check every field against its allowed range; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.rtol > 0.0 && self.rtol < 1.0) {
            return Err(format!("rtol = {}: must be in (0, 1)", self.rtol));
        }
        if !(self.atol > 0.0 && self.atol.is_finite()) {
            return Err(format!("atol = {}: must be a finite number > 0", self.atol));
        }
        if let Some(h0) = self.h0 {
            if !(h0 > 0.0 && h0.is_finite()) {
                return Err(format!("h0 = {h0}: must be a finite number > 0"));
            }
        }
        if !(self.newton_tolerance > 0.0 && self.newton_tolerance.is_finite()) {
            return Err(format!(
                "newton_tolerance = {}: must be a finite number > 0",
                self.newton_tolerance
            ));
        }
        if self.max_steps == 0 {
            return Err("max_steps must be >= 1".into());
        }
        Ok(())
    }
}

/// A diffsol SDIRK integrator.
#[derive(Debug, Clone, Copy)]
pub struct Sdirk {
    pub method: SdirkMethod,
    pub settings: SdirkSettings,
}

impl Sdirk {
    pub fn new(method: SdirkMethod, settings: SdirkSettings) -> Self {
        Sdirk { method, settings }
    }
    /// TR-BDF2 with the given settings.
    pub fn tr_bdf2(settings: SdirkSettings) -> Self {
        Sdirk::new(SdirkMethod::TrBdf2, settings)
    }
    /// ESDIRK34 with the given settings.
    pub fn esdirk34(settings: SdirkSettings) -> Self {
        Sdirk::new(SdirkMethod::Esdirk34, settings)
    }
}

impl Integrator for Sdirk {
    fn name(&self) -> &'static str {
        match self.method {
            SdirkMethod::TrBdf2 => "tr-bdf2",
            SdirkMethod::Esdirk34 => "esdirk34",
        }
    }

    fn integrate(&self, problem: &Problem<'_>, observer: &mut dyn Observer) -> Outcome {
        match self.settings.linear_solver {
            LinearSolverKind::Banded => self.integrate_with::<BandedLu>(problem, observer),
            LinearSolverKind::SparseLu => self.integrate_with::<CheckedSparseLu>(problem, observer),
        }
    }
}

impl Sdirk {
    fn integrate_with<LS: LinearSolver<M>>(
        &self,
        problem: &Problem<'_>,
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
        let ode = match build_problem(problem, s.validate(), &common, None) {
            Ok(ode) => ode,
            Err(status) => return not_started(problem, status),
        };
        match self.method {
            SdirkMethod::TrBdf2 => match ode.tr_bdf2::<LS>() {
                Ok(solver) => drive(solver, problem, observer, start, s.max_steps),
                Err(e) => not_started(problem, Status::InvalidProblem(e.to_string())),
            },
            SdirkMethod::Esdirk34 => match ode.esdirk34::<LS>() {
                Ok(solver) => drive(solver, problem, observer, start, s.max_steps),
                Err(e) => not_started(problem, Status::InvalidProblem(e.to_string())),
            },
        }
    }
}
