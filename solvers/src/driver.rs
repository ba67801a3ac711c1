//! The stepping loop shared by every diffsol method (BDF, SDIRK): stop time, interpolated
//! outputs without extra steps, the end time hit exactly, statistics, and a [`Status`] for every
//! way the loop can end.

use crate::bdf::equations::{collect_statistics, to_slice, zeros, Equations, M};
use crate::{check_problem, Observer, Outcome, Problem, Statistics, Status, StopInfo};
use diffsol::error::OdeSolverError;
use diffsol::{DiffsolError, OdeBuilder, OdeSolverMethod, OdeSolverProblem, OdeSolverStopReason};
use std::ops::ControlFlow;
use std::time::Instant;

/// Tolerances and budgets that every diffsol method takes.
pub(crate) struct Common {
    pub rtol: f64,
    pub atol: f64,
    pub h0: Option<f64>,
    pub max_steps: u64,
    pub update_jacobian_after_steps: usize,
    pub update_rhs_jacobian_after_steps: usize,
    /// Newton convergence test scale before the switch-scale cap ([`newton_tolerance`]).
    pub newton_tolerance: f64,
}

/// Fraction of the system's switch scale ([`crate::OdeSystem::switch_scale`]) to which Newton
/// iterates are converged.
pub const SWITCH_FRACTION: f64 = 0.3;

/// The Newton convergence tolerance used for a system: `base`, capped so that converged
/// iterates are accurate to [`SWITCH_FRACTION`] × `switch_scale` in absolute terms.
///
/// diffsol measures Newton updates in the error norm (weights `atol + rtol |y|`, so about `rtol`
/// for unknowns of order one): a test scale `base` leaves an error of about `base · rtol`.
/// With a loose `rtol` that error exceeds the width of a regularised switch, the converged
/// state lands on either side of it from step to step and Newton fails again and again: the
/// loose-tolerance case (rtol = 1e-3, yield width √δ Δx = 6e-7) took 36 432 steps to t = 100
/// with `base` alone and 2 426 with the cap (the default tolerances: 2 282). The cap is floored
/// at an absolute accuracy of 1e-13, far above round-off and far below any tolerance.
pub fn newton_tolerance(base: f64, switch_scale: Option<f64>, rtol: f64) -> f64 {
    match switch_scale {
        Some(scale) if scale.is_finite() && scale > 0.0 => {
            let capped = SWITCH_FRACTION * scale / rtol;
            capped.max(1e-13 / rtol).min(base)
        }
        _ => base,
    }
}

/// The outcome of a solve that never took a step.
pub(crate) fn not_started(problem: &Problem<'_>, status: Status) -> Outcome {
    Outcome {
        status,
        stats: Statistics::default(),
        t: problem.t0,
        y: problem.y0.to_vec(),
    }
}

/// Start a solve's clock and phase timers.
pub(crate) fn start_clock() -> Instant {
    crate::stats::phases::reset();
    Instant::now()
}

/// Check the problem and the method's settings (`settings_ok`), wrap the system as diffsol
/// equations and build diffsol's problem with the common options set.
pub(crate) fn build_problem<'a>(
    problem: &Problem<'a>,
    settings_ok: Result<(), String>,
    c: &Common,
    trace: Option<crate::bdf::newton_refresh::SharedTrace>,
) -> Result<OdeSolverProblem<Equations<'a>>, Status> {
    check_problem(problem)
        .and(settings_ok)
        .map_err(Status::InvalidProblem)?;
    let eqn = Equations::new(problem.system, problem.y0, trace).map_err(Status::InvalidProblem)?;
    let mut builder = OdeBuilder::<M>::new()
        .rtol(c.rtol)
        .atol([c.atol])
        .t0(problem.t0);
    if let Some(h0) = c.h0 {
        builder = builder.h0(h0);
    }
    let mut ode = builder
        .build_from_eqn(eqn)
        .map_err(|e| Status::InvalidProblem(e.to_string()))?;
    let o = &mut ode.ode_options;
    o.max_number_timesteps = usize::try_from(c.max_steps).unwrap_or(usize::MAX);
    o.update_jacobian_after_steps = c.update_jacobian_after_steps;
    o.update_rhs_jacobian_after_steps = c.update_rhs_jacobian_after_steps;
    o.nonlinear_solver_tolerance =
        newton_tolerance(c.newton_tolerance, problem.system.switch_scale(), c.rtol);
    Ok(ode)
}

/// Map a diffsol error onto a documented status.
pub(crate) fn status_from_error(e: &DiffsolError, info: StopInfo, limit: u64) -> Status {
    match e {
        DiffsolError::OdeSolverError(OdeSolverError::StepSizeTooSmall { .. }) => {
            Status::StepSizeTooSmall(info)
        }
        DiffsolError::OdeSolverError(OdeSolverError::TooManyTimesteps { .. }) => {
            Status::TooManySteps { info, limit }
        }
        DiffsolError::OdeSolverError(OdeSolverError::TooManyNonlinearSolverFailures { .. }) => {
            Status::TooManyNewtonFailures(info)
        }
        DiffsolError::OdeSolverError(OdeSolverError::TooManyErrorTestFailures { .. }) => {
            Status::TooManyErrorTestFailures(info)
        }
        other => Status::SolverError {
            info,
            reason: other.to_string(),
        },
    }
}

/// Step any diffsol method over [`Equations`] to the end time, delivering interpolated outputs.
pub(crate) fn drive<'a, S: OdeSolverMethod<'a, Equations<'a>>>(
    mut solver: S,
    problem: &Problem<'_>,
    observer: &mut dyn Observer,
    start: Instant,
    max_steps: u64,
) -> Outcome
where
    Equations<'a>: 'a,
{
    let collect = |solver: &S, output_seconds: f64| {
        let wall = start.elapsed().as_secs_f64() - output_seconds;
        collect_statistics(
            solver.get_statistics(),
            &solver.problem().eqn,
            wall,
            output_seconds,
        )
    };
    let info_of = |solver: &S| StopInfo {
        t: solver.state().t,
        h: solver.state().h,
        order: solver.order(),
    };
    let finish = |solver: &S, status: Status, output_seconds: f64| Outcome {
        status,
        stats: collect(solver, output_seconds),
        t: solver.state().t,
        y: to_slice(solver.state().y).to_vec(),
    };
    if let Err(e) = solver.set_stop_time(problem.t_end) {
        let info = info_of(&solver);
        return finish(&solver, status_from_error(&e, info, max_steps), 0.0);
    }
    let mut buf = zeros(problem.system.len());
    let mut next_out = 0;
    let outputs = problem.output_times;
    let mut output_seconds = 0.0;
    loop {
        let reason = match solver.step() {
            Ok(r) => r,
            Err(e) => {
                let info = info_of(&solver);
                return finish(
                    &solver,
                    status_from_error(&e, info, max_steps),
                    output_seconds,
                );
            }
        };
        let t = solver.state().t;
        if to_slice(solver.state().y).iter().any(|v| !v.is_finite()) {
            let info = info_of(&solver);
            return finish(&solver, Status::NonFiniteState(info), output_seconds);
        }
        let done = matches!(reason, OdeSolverStopReason::TstopReached);
        while next_out < outputs.len() && (outputs[next_out] <= t || done) {
            let to = outputs[next_out];
            let clock = Instant::now();
            let state: &[f64] = if done && to >= t {
                to_slice(solver.state().y)
            } else {
                if let Err(e) = solver.interpolate_inplace(to, &mut buf) {
                    let info = info_of(&solver);
                    let reason = format!("interpolation at t = {to}: {e}");
                    return finish(
                        &solver,
                        Status::SolverError { info, reason },
                        output_seconds,
                    );
                }
                to_slice(&buf)
            };
            if let Err(reason) = observer.output(to, state) {
                let info = info_of(&solver);
                return finish(
                    &solver,
                    Status::OutputFailed { info, reason },
                    output_seconds,
                );
            }
            output_seconds += clock.elapsed().as_secs_f64();
            next_out += 1;
        }
        if done {
            return finish(&solver, Status::Completed, output_seconds);
        }
        let stats = collect(&solver, output_seconds);
        let (t, h) = (solver.state().t, solver.state().h);
        if let ControlFlow::Break(()) = observer.step(t, h, to_slice(solver.state().y), &stats) {
            let info = info_of(&solver);
            return finish(&solver, Status::Interrupted(info), output_seconds);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::newton_tolerance;

    #[test]
    fn newton_tolerance_is_capped_by_the_switch_scale_and_floored() {
        // no switch: the base scale
        assert_eq!(newton_tolerance(0.2, None, 1e-3), 0.2);
        // a wide switch leaves the base scale alone
        assert_eq!(newton_tolerance(0.2, Some(1.0), 1e-6), 0.2);
        // a narrow one caps it at 0.3 scale / rtol
        let t = newton_tolerance(0.2, Some(6.3e-7), 1e-3);
        assert!((t - 0.3 * 6.3e-7 / 1e-3).abs() < 1e-15, "{t}");
        // never below an absolute accuracy of 1e-13
        assert_eq!(newton_tolerance(0.2, Some(1e-30), 1e-6), 1e-13 / 1e-6);
        // a meaningless scale is ignored
        assert_eq!(newton_tolerance(0.2, Some(f64::NAN), 1e-6), 0.2);
        assert_eq!(newton_tolerance(0.2, Some(0.0), 1e-6), 0.2);
    }
}
