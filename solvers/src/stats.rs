//! Solver statistics, as data.

/// What a solve cost. Counters are cumulative over the solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Statistics {
    /// Accepted steps.
    pub steps: u64,
    /// Steps rejected by the local error test.
    pub error_test_failures: u64,
    /// Newton iterations (implicit methods).
    pub newton_iterations: u64,
    /// Newton convergence failures (implicit methods).
    pub newton_failures: u64,
    /// LU factorisations of the iteration matrix (implicit methods).
    pub lu_factorisations: u64,
    /// Evaluations of the Jacobian `∂f/∂y`.
    pub jacobian_evaluations: u64,
    /// Evaluations of the right-hand side `f`.
    pub rhs_evaluations: u64,
    /// Wall-clock seconds spent inside the integrator (observer time excluded).
    pub wall_seconds: f64,
    /// Wall-clock seconds spent in the observer (output writing).
    pub output_seconds: f64,
}

impl Statistics {
    /// Named values, for writing as attributes or CSV columns.
    pub fn named_counts(&self) -> [(&'static str, u64); 7] {
        [
            ("steps", self.steps),
            ("error_test_failures", self.error_test_failures),
            ("newton_iterations", self.newton_iterations),
            ("newton_failures", self.newton_failures),
            ("lu_factorisations", self.lu_factorisations),
            ("jacobian_evaluations", self.jacobian_evaluations),
            ("rhs_evaluations", self.rhs_evaluations),
        ]
    }
}
