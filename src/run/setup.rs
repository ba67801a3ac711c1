//! Setup of one run: the scene's plain parameters (grid, yield law, alpha, initial state)
//! turned into the model the integrator solves, and the integrator the scene asks for.

use crate::analysis::diagnostics::{DiagnosticParams, Diagnostics};
use crate::model::grid::{Geometry, Grid};
use crate::model::initial::InitialDeposit;
use crate::model::initial::{initial_state, InitialState};
use crate::model::physics::flux::{FluxParams, Limiter};
use crate::model::physics::rheology::YieldFunction;
use crate::model::{Discretisation, MovingMesh, MovingMeshSettings, UniformModel};
use crate::output::OutputError;
use crate::scene::{MeshKind, Method, NewtonKind, Scene};
use levee_solvers::{Bdf, BdfSettings, Integrator, Observer, Outcome, Problem, Rk4, Statistics};
use std::ops::ControlFlow;

/// A run that could not start or could not write its file.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is unusable (exit code 2).
    #[error("{0}")]
    Input(String),
    /// The output file refused the run (exists, in use: exit code 2, see
    /// [`OutputError::is_refusal`]) or failed otherwise.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A write to the run's file failed while it ran (disk full, a write error, lost
    /// ownership): the file records `failed: …` where it could still take it. `message` is one
    /// line: what failed where, what is intact, and how to go on.
    #[error("{message}")]
    WriteFailed {
        message: String,
        failure: crate::output::WriteFailure,
    },
}

impl RunError {
    /// Whether the run was refused before anything was changed (exit code 2).
    pub fn is_refusal(&self) -> bool {
        match self {
            RunError::Input(_) => true,
            RunError::Output(e) => e.is_refusal(),
            RunError::WriteFailed { .. } => false,
        }
    }
}

/// The pieces of a run built from a scene, before integration.
///
/// With `domain.mirror` the model is solved on `x > 0` only (its [`Discretisation::grid`]),
/// while `grid`, `initial`, files and diagnostics always cover the whole domain: states handed
/// to observers by [`run_scene`](super::solve::run_scene) and
/// [`solve_in_memory`](super::solve::solve_in_memory) are whole-domain ([`Setup::expand`]).
pub struct Setup {
    /// The discretised system actually integrated.
    pub discretisation: Discretisation,
    /// Initial state on the whole domain.
    pub initial: InitialState,
    /// The whole-domain grid (equal to the solved grid unless mirrored).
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
        let mirror = scene.solves_half_domain();
        let solved = if mirror {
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
            limiter: Limiter::Minmod {
                theta: scene.regularisation.limiter_theta,
            },
            local_speed: scene.regularisation.local_speed,
            density_ratio: scene.physics.density_ratio,
        };
        // `Scene::mesh` alone decides (resume and inspect read it too)
        let discretisation = match scene.mesh() {
            MeshKind::Moving => {
                Discretisation::Moving(moving_mesh(scene, solved, &deposit, flux, mirror)?)
            }
            MeshKind::Uniform | MeshKind::Auto => {
                Discretisation::Uniform(UniformModel::new(solved, flux))
            }
        };
        Ok(Setup {
            discretisation,
            initial,
            grid,
            mirror,
        })
    }

    /// The system the integrator advances.
    pub fn system(&self) -> &dyn levee_solvers::OdeSystem {
        self.discretisation.system()
    }

    /// The uniform grid of the solved domain (the right half when mirrored): the output grid
    /// before mirroring.
    pub fn solved_grid(&self) -> &Grid {
        self.discretisation.grid()
    }

    /// The smallest cell width of the initial mesh (RK4's step).
    pub fn min_dx(&self) -> f64 {
        self.discretisation.min_width(&self.y0())
    }

    /// Initial state vector of the model (the right half when mirrored).
    pub fn y0(&self) -> Vec<f64> {
        self.discretisation.initial_state(&self.initial)
    }

    /// The solved grid's part of a whole-domain uniform state: all of it, or its right half
    /// when mirrored.
    pub fn uniform_part(&self, full: &[f64]) -> Vec<f64> {
        let skip = self.grid.cells() - self.solved_grid().cells();
        full[2 * skip..].to_vec()
    }

    /// The solver's state `y` where it is not the uniform grid's (the moving mesh), for the
    /// checkpoints a resume restarts from; `None` on the uniform grid.
    pub fn own_state<'y>(&self, y: &'y [f64]) -> Option<&'y [f64]> {
        self.discretisation.own_state(y)
    }

    /// The averages `(h_u, h_l)` of the solved cells of a model state (the moving mesh's cells,
    /// or the uniform grid's, its right half when mirrored).
    pub fn layers(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        self.discretisation.layers(y)
    }

    /// The solved cells of a model state: centres and averages `(x, h_u, h_l)`, as
    /// [`Self::layers`].
    pub fn cells_of(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (h_u, h_l) = self.layers(y);
        (self.discretisation.cell_centres(y), h_u, h_l)
    }

    /// `(∫h_u, ∫h_l)` of a model state over the solved domain (the exact discrete volumes the
    /// scheme conserves).
    pub fn volumes(&self, y: &[f64]) -> (f64, f64) {
        self.discretisation.volumes(y)
    }

    /// The warning for a moving-mesh state whose front has reached the mesh's wall guard.
    pub fn guard_warning(&self, y: &[f64]) -> Option<String> {
        let x = self.discretisation.knot_in_guard(y)?;
        Some(format!(
            "the liquid front reached the moving mesh's wall guard (knot at x = {x:.4}): the \
             mesh stops following it, liquid crosses into the small film cells and the steps \
             can grow sharply (validation/converge/MESH_STUDY.md); widen \
             domain.half_width or use domain.mesh = \"uniform\""
        ))
    }

    /// Node positions of a moving-mesh state (`None` on the uniform grid).
    pub fn mesh_nodes(&self, y: &[f64]) -> Option<Vec<f64>> {
        self.discretisation.nodes(y)
    }

    /// A model state as a whole-domain state on the uniform grid: the moving mesh remapped
    /// conservatively onto it, the right half mirrored.
    pub fn expand(&self, y: &[f64]) -> Vec<f64> {
        let y = self.discretisation.on_grid(y);
        if !self.mirror {
            return y.into_owned();
        }
        let mut full = Vec::with_capacity(2 * y.len());
        for c in (0..y.len() / 2).rev() {
            full.extend_from_slice(&y[2 * c..2 * c + 2]);
        }
        full.extend_from_slice(&y);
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
        let (h_u, h_l) = UniformModel::unpack(y);
        Diagnostics::compute_with_ratio(
            &self.grid,
            &h_u,
            &h_l,
            &self.diagnostic_params(scene),
            scene.physics.density_ratio,
        )
    }
}

/// The moving mesh of a scene on its solved grid, its knots at the deposit's edges.
fn moving_mesh(
    scene: &Scene,
    solved: Grid,
    deposit: &InitialDeposit,
    flux: FluxParams,
    mirror: bool,
) -> Result<MovingMesh, RunError> {
    if scene.domain.geometry != Geometry::Planar {
        return Err(RunError::Input(
            "the moving mesh (domain.mesh = \"moving\"): only domain.geometry = \"planar\" is supported so far \
             (the axisymmetric model runs on the uniform grid)"
                .into(),
        ));
    }
    let d = &scene.domain;
    let settings = MovingMeshSettings {
        cells: solved.cells(),
        mirror,
        liquid_fraction: d.mesh_liquid_fraction,
        match_ratio: d.mesh_match,
        relax_stretch: d.mesh_relax_stretch as u32,
        relax: d.mesh_relax,
        alpha: scene.physics.alpha,
    };
    let (film, bed) = (scene.regularisation.film, scene.bed.thickness);
    MovingMesh::of_deposit(&settings, solved, deposit, flux, film, bed).map_err(|e| {
        RunError::Input(format!(
            "the moving mesh (domain.mesh = \"auto\" or \"moving\"): {e}; domain.mesh = \
             \"uniform\" runs the scene on the fixed grid"
        ))
    })
}

/// Hands whole-domain states to an inner observer (see [`Setup::expand`]).
pub struct Expand<'a, O: Observer + ?Sized> {
    pub setup: &'a Setup,
    pub inner: &'a mut O,
}

impl<O: Observer + ?Sized> Observer for Expand<'_, O> {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        if self.setup.mirror || self.setup.discretisation.node_count().is_some() {
            self.inner.output(t, &self.setup.expand(y))
        } else {
            self.inner.output(t, y)
        }
    }
    fn step(&mut self, t: f64, h: f64, y: &[f64], stats: &Statistics) -> ControlFlow<()> {
        self.inner.step(t, h, y, stats)
    }
}

impl Setup {
    /// Advance the system this setup integrates from its initial state to `scene.t_end` with
    /// the integrator the scene asks for, reporting to `observer` the system's own states (on
    /// the moving mesh: contents and nodes, not the output grid's layers) at `output_times`.
    pub fn integrate(
        &self,
        scene: &Scene,
        output_times: &[f64],
        observer: &mut dyn Observer,
    ) -> Outcome {
        let y0 = self.y0();
        integrator(scene, self.min_dx()).integrate(
            &Problem {
                system: self.system(),
                y0: &y0,
                t0: 0.0,
                t_end: scene.t_end,
                output_times,
            },
            observer,
        )
    }
}

/// The integrator a scene asks for.
pub fn integrator(scene: &Scene, dx: f64) -> Box<dyn Integrator> {
    integrator_with_h0(scene, dx, None)
}

/// `solver.newton = "full"`: a Newton update above this error-weighted norm starts a full
/// Newton solve (the measured choice: ARCHITECTURE.md, "Design notes").
const FULL_NEWTON_THRESHOLD: f64 = 0.3;

/// The integrator a scene asks for, BDF starting with step `h0` if given (resume).
pub fn integrator_with_h0(scene: &Scene, dx: f64, h0: Option<f64>) -> Box<dyn Integrator> {
    let s = &scene.solver;
    match s.method {
        Method::Bdf => {
            let full = scene.newton() == NewtonKind::Full;
            Box::new(Bdf::new(BdfSettings {
                rtol: s.rtol,
                atol: s.atol,
                max_steps: s.max_steps as u64,
                h0,
                newton_refresh: full.then_some(FULL_NEWTON_THRESHOLD),
                pivot_threshold: s.pivot_threshold,
                // the full Newton solves refresh the matrix where it changes within a step
                update_jacobian_after_steps: if full { 5 } else { 1 },
                update_rhs_jacobian_after_steps: if full { 5 } else { 1 },
                ..BdfSettings::default()
            }))
        }
        Method::Rk4 => {
            let mut rk = Rk4::new(s.rk4_factor * dx * dx / scene.physics.alpha);
            rk.max_steps = s.max_steps as u64;
            Box::new(rk)
        }
    }
}
