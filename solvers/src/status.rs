//! Every way a solve can end.

use std::fmt;

/// Where the solver was when it stopped.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StopInfo {
    /// Time reached (last accepted step).
    pub t: f64,
    /// Last step size attempted.
    pub h: f64,
    /// Method order at the stop (1 for RK4's fixed step counts as 4).
    pub order: usize,
}

/// How a solve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Reached the end time; every output was delivered.
    Completed,
    /// The observer asked to stop (Ctrl-C, SIGTERM, wall-time limit).
    Interrupted(StopInfo),
    /// The step size fell below the minimum allowed.
    StepSizeTooSmall(StopInfo),
    /// The step budget was exhausted.
    TooManySteps { info: StopInfo, limit: u64 },
    /// Newton failed to converge too many times within one step.
    TooManyNewtonFailures(StopInfo),
    /// The local error test failed too many times within one step.
    TooManyErrorTestFailures(StopInfo),
    /// The state became NaN or infinite.
    NonFiniteState(StopInfo),
    /// The problem was rejected before any step (sizes, times).
    InvalidProblem(String),
    /// The observer failed to take an output (e.g. disk full).
    OutputFailed { info: StopInfo, reason: String },
    /// Any other solver error, with its message.
    SolverError { info: StopInfo, reason: String },
}

impl Status {
    /// `true` for [`Status::Completed`].
    pub fn is_completed(&self) -> bool {
        matches!(self, Status::Completed)
    }

    /// Short machine-readable tag, e.g. `"step_size_too_small"`.
    pub fn tag(&self) -> &'static str {
        match self {
            Status::Completed => "complete",
            Status::Interrupted(_) => "interrupted",
            Status::StepSizeTooSmall(_) => "step_size_too_small",
            Status::TooManySteps { .. } => "too_many_steps",
            Status::TooManyNewtonFailures(_) => "too_many_newton_failures",
            Status::TooManyErrorTestFailures(_) => "too_many_error_test_failures",
            Status::NonFiniteState(_) => "non_finite_state",
            Status::InvalidProblem(_) => "invalid_problem",
            Status::OutputFailed { .. } => "output_failed",
            Status::SolverError { .. } => "solver_error",
        }
    }

    /// Where the solver stopped, if it stopped early.
    pub fn info(&self) -> Option<StopInfo> {
        match self {
            Status::Completed | Status::InvalidProblem(_) => None,
            Status::Interrupted(i)
            | Status::StepSizeTooSmall(i)
            | Status::TooManyNewtonFailures(i)
            | Status::TooManyErrorTestFailures(i)
            | Status::NonFiniteState(i) => Some(*i),
            Status::TooManySteps { info, .. }
            | Status::OutputFailed { info, .. }
            | Status::SolverError { info, .. } => Some(*info),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let why = match self {
            Status::Completed => return write!(f, "complete"),
            Status::InvalidProblem(r) => return write!(f, "invalid problem: {r}"),
            Status::Interrupted(_) => "interrupted by request".to_string(),
            Status::StepSizeTooSmall(_) => "step size became too small".to_string(),
            Status::TooManySteps { limit, .. } => {
                format!("step budget of {limit} steps exhausted (raise solver.max_steps)")
            }
            Status::TooManyNewtonFailures(_) => {
                "Newton iteration failed to converge too many times in one step".to_string()
            }
            Status::TooManyErrorTestFailures(_) => {
                "local error test failed too many times in one step".to_string()
            }
            Status::NonFiniteState(_) => "state became NaN or infinite".to_string(),
            Status::OutputFailed { reason, .. } => format!("writing output failed: {reason}"),
            Status::SolverError { reason, .. } => format!("solver error: {reason}"),
        };
        let i = self.info().unwrap_or_default();
        write!(
            f,
            "{}: {why}; reached t = {:.6e}, last step size {:.3e}, order {}",
            if matches!(self, Status::Interrupted(_)) {
                "interrupted"
            } else {
                "failed"
            },
            i.t,
            i.h,
            i.order
        )
    }
}
