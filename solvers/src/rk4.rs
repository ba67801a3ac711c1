//! Classical fourth-order explicit Runge–Kutta with a fixed step.
//!
//! The reference method of the paper (Appendix A). Steps are shortened only to land exactly on
//! output times and the end time, so outputs need no interpolation.

use crate::stats::phases::{self, timed, Phase};
use crate::{check_problem, Integrator, Observer, Outcome, Problem, Statistics, Status, StopInfo};
use std::ops::ControlFlow;
use std::time::Instant;

/// Fixed-step RK4.
#[derive(Debug, Clone, Copy)]
pub struct Rk4 {
    /// Step size (> 0).
    pub dt: f64,
    /// Step budget; the solve stops with [`Status::TooManySteps`] beyond it.
    pub max_steps: u64,
}

impl Rk4 {
    pub fn new(dt: f64) -> Self {
        Rk4 {
            dt,
            max_steps: u64::MAX,
        }
    }

    /// Number of steps needed to reach `t_end` from `t0` (for cost extrapolation).
    pub fn steps_needed(&self, t0: f64, t_end: f64) -> f64 {
        ((t_end - t0) / self.dt).ceil()
    }
}

impl Integrator for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }

    fn integrate(&self, problem: &Problem<'_>, observer: &mut dyn Observer) -> Outcome {
        let start = crate::driver::start_clock();
        let mut stats = Statistics::default();
        let mut y = problem.y0.to_vec();
        let finish = |status, stats: Statistics, t, y| Outcome {
            status,
            stats,
            t,
            y,
        };
        if let Err(e) = check_problem(problem) {
            return finish(Status::InvalidProblem(e), stats, problem.t0, y);
        }
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return finish(
                Status::InvalidProblem(format!("RK4 step {} must be finite and > 0", self.dt)),
                stats,
                problem.t0,
                y,
            );
        }
        let sys = problem.system;
        let n = sys.len();
        let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
        );
        let mut t = problem.t0;
        let mut next_out = 0;
        let outputs = problem.output_times;
        let mut output_seconds = 0.0;
        loop {
            // deliver outputs that coincide with the current time
            while next_out < outputs.len() && outputs[next_out] <= t {
                let o = Instant::now();
                if let Err(reason) = observer.output(outputs[next_out], &y) {
                    stats.wall_seconds = start.elapsed().as_secs_f64() - output_seconds;
                    let info = StopInfo {
                        t,
                        h: self.dt,
                        order: 4,
                    };
                    return finish(Status::OutputFailed { info, reason }, stats, t, y);
                }
                output_seconds += o.elapsed().as_secs_f64();
                next_out += 1;
            }
            if t >= problem.t_end {
                break;
            }
            if stats.steps >= self.max_steps {
                stats.wall_seconds = start.elapsed().as_secs_f64() - output_seconds;
                let info = StopInfo {
                    t,
                    h: self.dt,
                    order: 4,
                };
                let limit = self.max_steps;
                return finish(Status::TooManySteps { info, limit }, stats, t, y);
            }
            // land exactly on the next output or the end
            let target = outputs
                .get(next_out)
                .copied()
                .unwrap_or(problem.t_end)
                .min(problem.t_end);
            let mut h = self.dt;
            let mut t_new = t + h;
            if t_new >= target - 1e-12 * self.dt {
                h = target - t;
                t_new = target;
            }
            timed(Phase::Rhs, || sys.rhs_inplace(&y, &mut k1));
            axpy(&y, 0.5 * h, &k1, &mut tmp);
            timed(Phase::Rhs, || sys.rhs_inplace(&tmp, &mut k2));
            axpy(&y, 0.5 * h, &k2, &mut tmp);
            timed(Phase::Rhs, || sys.rhs_inplace(&tmp, &mut k3));
            axpy(&y, h, &k3, &mut tmp);
            timed(Phase::Rhs, || sys.rhs_inplace(&tmp, &mut k4));
            stats.rhs_evaluations += 4;
            let c = h / 6.0;
            let mut finite = true;
            for i in 0..n {
                y[i] += c * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                finite &= y[i].is_finite();
            }
            t = t_new;
            stats.steps += 1;
            if !finite {
                stats.wall_seconds = start.elapsed().as_secs_f64() - output_seconds;
                let info = StopInfo { t, h, order: 4 };
                return finish(Status::NonFiniteState(info), stats, t, y);
            }
            stats.wall_seconds = start.elapsed().as_secs_f64() - output_seconds;
            if let ControlFlow::Break(()) = observer.step(t, h, &y, &stats) {
                let info = StopInfo { t, h, order: 4 };
                return finish(Status::Interrupted(info), stats, t, y);
            }
        }
        stats.wall_seconds = start.elapsed().as_secs_f64() - output_seconds;
        stats.output_seconds = output_seconds;
        stats.rhs_seconds = phases::get().rhs;
        finish(Status::Completed, stats, t, y)
    }
}

/// `out = y + a x`.
fn axpy(y: &[f64], a: f64, x: &[f64], out: &mut [f64]) {
    for ((o, yi), xi) in out.iter_mut().zip(y).zip(x) {
        *o = yi + a * xi;
    }
}
