//! The one choice of how the domain is cut into cells: the paper's fixed uniform grid, or a
//! mesh whose nodes follow the liquid fronts. Everything a run needs that depends on that
//! choice — the system integrated, its state layout and initial state, the layers, volumes
//! and nodes of a state, and its remap onto the uniform output grid — is a method here, so a
//! third discretisation is one more variant and its folder.

use crate::model::grid::Grid;
use crate::model::initial::InitialState;
use crate::model::moving::build::MovingMesh;
use crate::model::moving::MovingMeshModel;
use crate::model::physics::flux::FluxParams;
use crate::model::remap::remap;
use crate::model::uniform::UniformModel;
use levee_solvers::OdeSystem;
use std::borrow::Cow;

/// How the solved domain is discretised.
#[derive(Debug, Clone)]
pub enum Discretisation {
    /// The paper's fixed cell-centred grid (Appendix A).
    Uniform(UniformModel),
    /// Conservative ALE finite volumes on nodes that follow the liquid fronts.
    Moving(MovingMesh),
}

impl Discretisation {
    /// The semi-discrete system the integrator advances.
    pub fn system(&self) -> &dyn OdeSystem {
        match self {
            Discretisation::Uniform(m) => m,
            Discretisation::Moving(m) => &m.model,
        }
    }

    /// The fixed-grid model, if that is the discretisation (cases that check the paper's
    /// scheme itself).
    pub fn uniform(&self) -> Option<&UniformModel> {
        match self {
            Discretisation::Uniform(m) => Some(m),
            Discretisation::Moving(_) => None,
        }
    }

    /// The moving-mesh model, if that is the discretisation.
    pub fn moving(&self) -> Option<&MovingMeshModel> {
        match self {
            Discretisation::Uniform(_) => None,
            Discretisation::Moving(m) => Some(&m.model),
        }
    }

    /// The face-flux parameters, to vary a scheme choice (limiter, local speed) in a study.
    pub fn flux_mut(&mut self) -> &mut FluxParams {
        match self {
            Discretisation::Uniform(m) => &mut m.flux,
            Discretisation::Moving(m) => &mut m.model.flux,
        }
    }

    /// The uniform grid of the solved domain: the model's own grid, or the grid a moving mesh
    /// is remapped onto for output.
    pub fn grid(&self) -> &Grid {
        match self {
            Discretisation::Uniform(m) => &m.grid,
            Discretisation::Moving(m) => &m.grid,
        }
    }

    /// The initial state vector, given the initial layers on the whole domain (of which a
    /// uniform solve takes its cells, the right half when mirrored; the moving mesh has its
    /// own cell averages on its initial nodes).
    pub fn initial_state(&self, whole: &InitialState) -> Vec<f64> {
        match self {
            Discretisation::Uniform(m) => {
                let skip = whole.h_u.len() - m.cells();
                UniformModel::pack(&whole.h_u[skip..], &whole.h_l[skip..])
            }
            Discretisation::Moving(m) => m.y0.clone(),
        }
    }

    /// The cell averages `(h_u, h_l)` of a state on its own cells.
    pub fn layers(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        match self {
            Discretisation::Uniform(_) => UniformModel::unpack(y),
            Discretisation::Moving(m) => {
                let (_, h_u, h_l) = m.model.unpack(y);
                (h_u, h_l)
            }
        }
    }

    /// The centres of a state's cells.
    pub fn cell_centres(&self, y: &[f64]) -> Vec<f64> {
        match self {
            Discretisation::Uniform(m) => m.grid.x.clone(),
            Discretisation::Moving(m) => m
                .model
                .nodes(y)
                .windows(2)
                .map(|w| 0.5 * (w[0] + w[1]))
                .collect(),
        }
    }

    /// `(∫h_u, ∫h_l)` of a state over the solved domain: the exact discrete volumes the
    /// scheme conserves.
    pub fn volumes(&self, y: &[f64]) -> (f64, f64) {
        match self {
            Discretisation::Uniform(m) => {
                let (h_u, h_l) = UniformModel::unpack(y);
                (m.grid.integrate(&h_u), m.grid.integrate(&h_l))
            }
            Discretisation::Moving(m) => {
                let (x, h_u, h_l) = m.model.unpack(y);
                let vol = |h: &[f64]| {
                    h.iter()
                        .zip(x.windows(2))
                        .map(|(h, w)| h * (w[1] - w[0]))
                        .sum()
                };
                (vol(&h_u), vol(&h_l))
            }
        }
    }

    /// The mesh nodes of a state, where they move (`None` on the fixed grid).
    pub fn nodes(&self, y: &[f64]) -> Option<Vec<f64>> {
        match self {
            Discretisation::Uniform(_) => None,
            Discretisation::Moving(m) => Some(m.model.nodes(y)),
        }
    }

    /// Number of mesh nodes stored with every output (`None` on the fixed grid).
    pub fn node_count(&self) -> Option<usize> {
        match self {
            Discretisation::Uniform(_) => None,
            Discretisation::Moving(m) => Some(m.model.cells() + 1),
        }
    }

    /// The state a checkpoint must keep besides the output grid's layers to restart exactly:
    /// the moving mesh's own state, `None` on the fixed grid (its layers are its state).
    pub fn own_state<'y>(&self, y: &'y [f64]) -> Option<&'y [f64]> {
        match self {
            Discretisation::Uniform(_) => None,
            Discretisation::Moving(_) => Some(y),
        }
    }

    /// The smallest cell width of a state (RK4's step scale).
    pub fn min_width(&self, y: &[f64]) -> f64 {
        match self {
            Discretisation::Uniform(m) => m.grid.dx,
            Discretisation::Moving(m) => m.model.min_width(y),
        }
    }

    /// A state as layers interleaved on the uniform grid of the solved domain
    /// ([`Self::grid`]): itself on the fixed grid, remapped conservatively from a moving mesh.
    pub fn on_grid<'y>(&self, y: &'y [f64]) -> Cow<'y, [f64]> {
        match self {
            Discretisation::Uniform(_) => Cow::Borrowed(y),
            Discretisation::Moving(m) => {
                let (x, h_u, h_l) = m.model.unpack(y);
                let target = m.grid.edges();
                Cow::Owned(UniformModel::pack(
                    &remap(&x, &h_u, &target),
                    &remap(&x, &h_l, &target),
                ))
            }
        }
    }

    /// Where a front has entered the moving mesh's wall guard (its knot's position), if it has.
    pub fn knot_in_guard(&self, y: &[f64]) -> Option<f64> {
        match self {
            Discretisation::Uniform(_) => None,
            Discretisation::Moving(m) => m.model.knot_in_guard(y),
        }
    }
}
