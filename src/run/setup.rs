//! Setup of one run: the scene's plain parameters (grid, yield law, alpha, initial state)
//! turned into the model the integrator solves, and the integrator the scene asks for.

use crate::analysis::diagnostics::{DiagnosticParams, Diagnostics};
use crate::model::grid::Grid;
use crate::model::initial::{initial_state, InitialState};
use crate::model::physics::flux::FluxParams;
use crate::model::physics::rheology::YieldFunction;
use crate::model::TwoLayerModel;
use crate::output::OutputError;
use crate::scene::{Method, Scene};
use levee_solvers::{Bdf, BdfSettings, Integrator, Observer, Rk4, Statistics};
use std::ops::ControlFlow;

/// A run that could not start or could not write its file.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is unusable (exit code 2).
    #[error("{0}")]
    Input(String),
    /// Writing the output failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The pieces of a run built from a scene, before integration.
///
/// With `domain.mirror` the model is solved on `x > 0` only (`model.grid`), while `grid`,
/// `initial`, files and diagnostics always cover the whole domain: states handed to observers
/// by [`run_scene`](super::solve::run_scene) and
/// [`solve_in_memory`](super::solve::solve_in_memory) are whole-domain ([`Setup::expand`]).
pub struct Setup {
    /// The semi-discrete system actually integrated.
    pub model: TwoLayerModel,
    /// Initial state on the whole domain.
    pub initial: InitialState,
    /// The whole-domain grid (equal to `model.grid` unless mirrored).
    pub grid: Grid,
    /// Solving the right half with a mirror condition at `x = 0`.
    pub mirror: bool,
}

impl Setup {
    /// Grid, model and initial state of a scene.
    pub fn new(scene: &Scene) -> Result<Setup, RunError> {
        scene
            .validate()
            .map_err(|e| RunError::Input(e.to_string()))?;
        let grid = scene.grid();
        let deposit = scene.deposit.initial().map_err(RunError::Input)?;
        let initial = initial_state(
            &grid,
            &deposit,
            scene.regularisation.film,
            scene.bed.thickness,
        )
        .map_err(RunError::Input)?;
        let mirror = scene.domain.mirror;
        let model_grid = if mirror {
            grid.right_half()
        } else {
            grid.clone()
        };
        let flux = FluxParams {
            yield_fn: YieldFunction {
                mu_s: scene.physics.mu_s,
                delta: scene.regularisation.delta,
            },
            alpha: scene.physics.alpha,
            dx: grid.dx,
            limiter: Default::default(),
            local_speed: scene.regularisation.local_speed,
        };
        Ok(Setup {
            model: TwoLayerModel::new(model_grid, flux),
            initial,
            grid,
            mirror,
        })
    }

    /// Initial state vector of the model (the right half when mirrored).
    pub fn y0(&self) -> Vec<f64> {
        let skip = self.grid.cells() - self.model.cells();
        TwoLayerModel::pack(&self.initial.h_u[skip..], &self.initial.h_l[skip..])
    }

    /// A model state as a whole-domain state (mirrored copy of the right half).
    pub fn expand(&self, y: &[f64]) -> Vec<f64> {
        if !self.mirror {
            return y.to_vec();
        }
        let mut full = Vec::with_capacity(2 * y.len());
        for c in (0..y.len() / 2).rev() {
            full.extend_from_slice(&y[2 * c..2 * c + 2]);
        }
        full.extend_from_slice(y);
        full
    }

    /// What the diagnostics need besides the layers.
    pub fn diagnostic_params(&self, scene: &Scene) -> DiagnosticParams {
        DiagnosticParams {
            centre: scene.deposit.centre,
            film: scene.regularisation.film,
            deposit_volume: self.initial.deposit_volume,
            mu_s: scene.physics.mu_s,
            bed: scene.bed.thickness,
        }
    }

    /// Diagnostics of a whole-domain state vector.
    pub fn diagnostics(&self, scene: &Scene, y: &[f64]) -> Diagnostics {
        let (h_u, h_l) = TwoLayerModel::unpack(y);
        Diagnostics::compute(&self.grid, &h_u, &h_l, &self.diagnostic_params(scene))
    }
}

/// Hands whole-domain states to an inner observer (see [`Setup::expand`]).
pub struct Expand<'a, O: Observer + ?Sized> {
    pub setup: &'a Setup,
    pub inner: &'a mut O,
}

impl<O: Observer + ?Sized> Observer for Expand<'_, O> {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        if self.setup.mirror {
            self.inner.output(t, &self.setup.expand(y))
        } else {
            self.inner.output(t, y)
        }
    }
    fn step(&mut self, t: f64, h: f64, y: &[f64], stats: &Statistics) -> ControlFlow<()> {
        self.inner.step(t, h, y, stats)
    }
}

/// The integrator a scene asks for.
pub fn integrator(scene: &Scene, dx: f64) -> Box<dyn Integrator> {
    integrator_with_h0(scene, dx, None)
}

/// The integrator a scene asks for, BDF starting with step `h0` if given (resume).
pub fn integrator_with_h0(scene: &Scene, dx: f64, h0: Option<f64>) -> Box<dyn Integrator> {
    let s = &scene.solver;
    match s.method {
        Method::Bdf => Box::new(Bdf::new(BdfSettings {
            rtol: s.rtol,
            atol: s.atol,
            max_steps: s.max_steps as u64,
            h0,
            ..BdfSettings::default()
        })),
        Method::Rk4 => {
            let mut rk = Rk4::new(s.rk4_factor * dx * dx / scene.physics.alpha);
            rk.max_steps = s.max_steps as u64;
            Box::new(rk)
        }
    }
}
