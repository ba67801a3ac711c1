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
    /// Newton solves completed with a refreshed matrix inside a linear solve (BDF with
    /// `newton_refresh`; their rhs, Jacobian and LU work is in the counts above).
    pub inner_newton_solves: u64,
    /// Wall-clock seconds spent inside the integrator (observer time excluded).
    pub wall_seconds: f64,
    /// Wall-clock seconds spent in the observer (output writing).
    pub output_seconds: f64,
    /// Seconds of `wall_seconds` spent evaluating the right-hand side.
    pub rhs_seconds: f64,
    /// Seconds spent filling the Jacobian.
    pub jacobian_seconds: f64,
    /// Seconds spent forming and factorising the Newton matrix.
    pub lu_seconds: f64,
    /// Seconds spent in the triangular solves.
    pub solve_seconds: f64,
}

/// Per-phase wall-time accumulators, filled by the linear solvers and the equations adapter
/// (which diffsol owns during a solve) and read back by the driver. Thread-local, so solves on
/// different threads (sweeps) do not mix.
pub(crate) mod phases {
    use std::cell::Cell;
    use std::time::Instant;

    #[derive(Clone, Copy, Default)]
    pub(crate) struct Phases {
        pub rhs: f64,
        pub jacobian: f64,
        pub lu: f64,
        pub solve: f64,
    }

    thread_local! {
        static PHASES: Cell<Phases> = Cell::new(Phases::default());
    }

    /// Which phase a timed call belongs to.
    #[derive(Clone, Copy)]
    pub(crate) enum Phase {
        Rhs,
        Jacobian,
        Lu,
        Solve,
    }

    /// Run `f`, adding its wall time to `phase`.
    #[inline]
    pub(crate) fn timed<T>(phase: Phase, f: impl FnOnce() -> T) -> T {
        let _timer = PhaseTimer::start(phase);
        f()
    }

    /// Adds the time from its creation to its drop to a phase (works across early returns),
    /// excluding time that nested timers recorded meanwhile (e.g. the Jacobian evaluated
    /// while diffsol forms the Newton matrix), so phases never double count.
    pub(crate) struct PhaseTimer {
        phase: Phase,
        start: Instant,
        nested_before: f64,
    }

    impl PhaseTimer {
        pub(crate) fn start(phase: Phase) -> Self {
            PhaseTimer {
                phase,
                start: Instant::now(),
                nested_before: get().total(),
            }
        }
    }

    impl Drop for PhaseTimer {
        fn drop(&mut self) {
            let nested = get().total() - self.nested_before;
            add(self.phase, self.start.elapsed().as_secs_f64() - nested);
        }
    }

    impl Phases {
        fn total(&self) -> f64 {
            self.rhs + self.jacobian + self.lu + self.solve
        }
    }

    fn add(phase: Phase, dt: f64) {
        PHASES.with(|p| {
            let mut v = p.get();
            match phase {
                Phase::Rhs => v.rhs += dt,
                Phase::Jacobian => v.jacobian += dt,
                Phase::Lu => v.lu += dt,
                Phase::Solve => v.solve += dt,
            }
            p.set(v);
        });
    }

    /// Zero the accumulators (start of a solve).
    pub(crate) fn reset() {
        PHASES.with(|p| p.set(Phases::default()));
    }

    /// Current totals.
    pub(crate) fn get() -> Phases {
        PHASES.with(|p| p.get())
    }
}

impl Statistics {
    /// Named values, for writing as attributes or CSV columns.
    pub fn named_counts(&self) -> [(&'static str, u64); 8] {
        [
            ("steps", self.steps),
            ("error_test_failures", self.error_test_failures),
            ("newton_iterations", self.newton_iterations),
            ("newton_failures", self.newton_failures),
            ("lu_factorisations", self.lu_factorisations),
            ("jacobian_evaluations", self.jacobian_evaluations),
            ("rhs_evaluations", self.rhs_evaluations),
            ("inner_newton_solves", self.inner_newton_solves),
        ]
    }
}
