//! Setup of one run: the scene's plain parameters (grid, yield law, alpha, initial state)
//! turned into the model the integrator solves, and the integrator the scene asks for.

use crate::analysis::diagnostics::{DiagnosticParams, Diagnostics};
use crate::model::grid::Grid;
use crate::model::initial::InitialDeposit;
use crate::model::initial::{initial_state, InitialState};
use crate::model::moving_mesh::MeshLayout;
use crate::model::physics::flux::FluxParams;
use crate::model::physics::rheology::YieldFunction;
use crate::model::remap::remap;
use crate::model::{MovingMeshModel, TwoLayerModel};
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
    /// With `domain.mesh = "moving"`: the system actually integrated (`model` then only
    /// describes the uniform output grid).
    pub moving: Option<MovingMeshModel>,
    /// Initial state of the moving mesh (empty on the uniform grid).
    moving_y0: Vec<f64>,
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
        // `Scene::mesh` alone decides (resume and inspect read it too)
        let (moving, moving_y0) = match scene.mesh() {
            MeshKind::Moving => {
                let (m, y0) = moving_model(scene, &deposit, flux, mirror)?;
                (Some(m), y0)
            }
            MeshKind::Uniform | MeshKind::Auto => (None, Vec::new()),
        };
        Ok(Setup {
            model: TwoLayerModel::new(model_grid, flux),
            initial,
            grid,
            mirror,
            moving,
            moving_y0,
        })
    }

    /// The system the integrator advances.
    pub fn system(&self) -> &dyn levee_solvers::OdeSystem {
        match &self.moving {
            Some(m) => m,
            None => &self.model,
        }
    }

    /// The smallest cell width of the initial mesh (RK4's step).
    pub fn min_dx(&self) -> f64 {
        match &self.moving {
            Some(m) => m.min_width(&self.moving_y0),
            None => self.model.grid.dx,
        }
    }

    /// Initial state vector of the model (the right half when mirrored).
    pub fn y0(&self) -> Vec<f64> {
        if self.moving.is_some() {
            return self.moving_y0.clone();
        }
        self.uniform_part(&TwoLayerModel::pack(&self.initial.h_u, &self.initial.h_l))
    }

    /// The uniform model's part of a whole-domain state: all of it, or its right half when
    /// mirrored.
    pub fn uniform_part(&self, full: &[f64]) -> Vec<f64> {
        let skip = self.grid.cells() - self.model.cells();
        full[2 * skip..].to_vec()
    }

    /// The solver's state `y` where it is not the uniform grid's (the moving mesh), for the
    /// checkpoints a resume restarts from; `None` on the uniform grid.
    pub fn own_state<'y>(&self, y: &'y [f64]) -> Option<&'y [f64]> {
        self.moving.as_ref().map(|_| y)
    }

    /// The averages `(h_u, h_l)` of the solved cells of a model state (the moving mesh's cells,
    /// or the uniform grid's, its right half when mirrored).
    pub fn layers(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        match &self.moving {
            Some(m) => {
                let (_, h_u, h_l) = m.unpack(y);
                (h_u, h_l)
            }
            None => TwoLayerModel::unpack(y),
        }
    }

    /// The solved cells of a model state: centres and averages `(x, h_u, h_l)`, as
    /// [`Self::layers`].
    pub fn cells_of(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (h_u, h_l) = self.layers(y);
        let x = match &self.moving {
            Some(m) => m.nodes(y).windows(2).map(|w| 0.5 * (w[0] + w[1])).collect(),
            None => self.model.grid.x.clone(),
        };
        (x, h_u, h_l)
    }

    /// `(∫h_u, ∫h_l)` of a model state over the solved domain (the exact discrete volumes the
    /// scheme conserves).
    pub fn volumes(&self, y: &[f64]) -> (f64, f64) {
        match &self.moving {
            Some(m) => {
                let (x, h_u, h_l) = m.unpack(y);
                let vol = |h: &[f64]| {
                    h.iter()
                        .zip(x.windows(2))
                        .map(|(h, w)| h * (w[1] - w[0]))
                        .sum()
                };
                (vol(&h_u), vol(&h_l))
            }
            None => {
                let (h_u, h_l) = self.layers(y);
                (
                    self.model.grid.integrate(&h_u),
                    self.model.grid.integrate(&h_l),
                )
            }
        }
    }

    /// The warning for a moving-mesh state whose front has reached the mesh's wall guard.
    pub fn guard_warning(&self, y: &[f64]) -> Option<String> {
        let x = self.moving.as_ref()?.knot_in_guard(y)?;
        Some(format!(
            "the liquid front reached the moving mesh's wall guard (knot at x = {x:.4}): the \
             mesh stops following it, liquid crosses into the small film cells and the steps \
             can grow sharply (validation/converge/MESH_STUDY.md); widen \
             domain.half_width or use domain.mesh = \"uniform\""
        ))
    }

    /// Node positions of a moving-mesh state (`None` on the uniform grid).
    pub fn mesh_nodes(&self, y: &[f64]) -> Option<Vec<f64>> {
        self.moving.as_ref().map(|m| m.nodes(y))
    }

    /// A model state as a whole-domain state on the uniform grid: the moving mesh remapped
    /// conservatively onto it, the right half mirrored.
    pub fn expand(&self, y: &[f64]) -> Vec<f64> {
        let remapped;
        let y = match &self.moving {
            Some(m) => {
                let (x, h_u, h_l) = m.unpack(y);
                let target = self.model.grid.edges();
                remapped =
                    TwoLayerModel::pack(&remap(&x, &h_u, &target), &remap(&x, &h_l, &target));
                &remapped[..]
            }
            None => y,
        };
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

/// A knot stops this fraction of the solved domain's width from a wall (less where a front
/// starts closer to a wall than that). Once a knot slows, the liquid crosses the film cells
/// ahead of it one by one, ~20 steps each, as on a fixed grid; but the nearer the wall it
/// stops, the smaller those film cells (the film zone is squeezed), and the harder a front
/// that does reach the wall is to follow. The rigid bed of figure 2 (μ_s = 5, t = 1e5, front
/// at x = 9.34; `levee run --set physics.mu_s=5 --set domain.cells=N`) took, at N = 500 /
/// 2000, 1 661 / 3 763 steps with a guard of 0.05 and a slowing band of a tenth
/// ([`crate::model::moving_mesh`]), 1 167 / 2 443 with 0.01 or 0.02 and a twentieth
/// (0.03: 2 456 at N = 2000); the extreme case α = 1e3 (front at the wall by t = 1e4)
/// 4 092 steps with 0.05 and a tenth, 7 032 / 5 203 / 5 120 with 0.01 / 0.02 / 0.03 and a
/// twentieth, and with 0.01 and a fiftieth α = 25 went below h_u = 0 (−8.5e-6) in the
/// squeezed film cells.
const GUARD_FRACTION: f64 = 0.02;

/// The moving-mesh model of a scene on `[0, X]` (mirrored) or `[−X, X]`, its knots at the
/// deposit's edges, and its initial state.
fn moving_model(
    scene: &Scene,
    deposit: &InitialDeposit,
    flux: FluxParams,
    mirror: bool,
) -> Result<(MovingMeshModel, Vec<f64>), RunError> {
    if scene.domain.geometry != crate::model::grid::Geometry::Planar {
        return Err(RunError::Input(
            "the moving mesh (domain.mesh = \"moving\"): only domain.geometry = \"planar\" is supported so far \
             (the axisymmetric model runs on the uniform grid)"
                .into(),
        ));
    }
    let x = scene.domain.half_width;
    let a = if mirror { 0.0 } else { -x };
    let (lo, hi) = deposit.support();
    let d = &scene.domain;
    let fronts: Vec<f64> = if mirror { vec![hi] } else { vec![lo, hi] };
    // the guard, unless the fronts would then start inside it (a wide mirrored domain, a
    // deposit near a wall): then half the largest guard that leaves them outside
    let largest = fronts
        .iter()
        .map(|&f| (f - a).min(0.5 * (x - f)))
        .fold(f64::INFINITY, f64::min);
    let guard = if GUARD_FRACTION * (x - a) < largest {
        GUARD_FRACTION * (x - a)
    } else {
        0.5 * largest
    };
    let layout = MeshLayout {
        a,
        b: x,
        cells: if mirror {
            scene.cells() / 2
        } else {
            scene.cells()
        },
        fronts,
        mirror_left: mirror,
        liquid_fraction: d.mesh_liquid_fraction,
        match_ratio: d.mesh_match,
        // the mesh has to keep up with the liquid front, faster at large α: the largest time
        // that still follows it, measured on the extreme suite, is 0.3–1 at α = 1 and
        // 3e-3–1e-2 at α = 1e3, so it scales as α^(−2/3) (a margin of 3–10 at both ends)
        relax_time: d.mesh_relax * scene.physics.alpha.max(1.0).powf(-2.0 / 3.0),
        guard,
    };
    let m = MovingMeshModel::new(&layout, flux).map_err(|e| {
        RunError::Input(format!(
            "{e}; domain.mesh = \"uniform\" runs the scene on the fixed grid"
        ))
    })?;
    let x = m.initial_nodes();
    let film = scene.regularisation.film;
    let h_u: Vec<f64> = deposit.cell_averages(x).iter().map(|d| d + film).collect();
    let h_l = vec![scene.bed.thickness; h_u.len()];
    let y0 = m.pack(&h_u, &h_l);
    if !y0.iter().all(|v| v.is_finite()) {
        return Err(RunError::Input(
            "the moving mesh (domain.mesh = \"auto\" or \"moving\"): the initial cell contents \
             overflow (bed.thickness or the deposit too large for f64 on this mesh); \
             domain.mesh = \"uniform\" runs the scene on the fixed grid"
                .into(),
        ));
    }
    Ok((m, y0))
}

/// Hands whole-domain states to an inner observer (see [`Setup::expand`]).
pub struct Expand<'a, O: Observer + ?Sized> {
    pub setup: &'a Setup,
    pub inner: &'a mut O,
}

impl<O: Observer + ?Sized> Observer for Expand<'_, O> {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        if self.setup.mirror || self.setup.moving.is_some() {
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
/// Newton solve. Figure 2 on the moving mesh (N = 2500, t = 1e5, whole refreshes;
/// BENCHMARKS.md): 0.3 / 1 / 3 took 2 785 / 2 872 / 4 736 steps with 16 / 63 / 1 477 Newton
/// failures.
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
