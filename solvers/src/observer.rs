//! What an integrator reports to while it runs.

use crate::Statistics;
use std::ops::ControlFlow;

/// Receives the state at every requested output time, and a progress call after every
/// accepted step (which can ask the integrator to stop).
pub trait Observer {
    /// The state `y` at output time `t`. An error stops the solve with
    /// [`crate::Status::OutputFailed`].
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String>;
    /// Called after every accepted step with the current time, step size, state and
    /// statistics. Return `ControlFlow::Break(())` to stop ([`crate::Status::Interrupted`]).
    fn step(&mut self, _t: f64, _h: f64, _y: &[f64], _stats: &Statistics) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Ignores everything.
pub struct NullObserver;

impl Observer for NullObserver {
    fn output(&mut self, _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
}

/// Keeps every output in memory (tests, convergence studies).
#[derive(Default, Debug, Clone)]
pub struct Recorder {
    pub times: Vec<f64>,
    pub states: Vec<Vec<f64>>,
}

impl Observer for Recorder {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        self.times.push(t);
        self.states.push(y.to_vec());
        Ok(())
    }
}
