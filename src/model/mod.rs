//! The model: the grid, the initial state, the semi-discrete two-layer system on one of its
//! [`Discretisation`]s and its [`physics`] (rheology, face fluxes, dual numbers). Knows nothing
//! of scenes, files or time stepping; it imports only itself and `levee_solvers`' system trait.
//!
//! - `uniform/` — the paper's fixed cell-centred grid;
//! - `moving/` — nodes that follow the liquid fronts (layout, face-state partials, builder);
//! - `discretisation` — the choice between them, as one type;
//! - `remap` — conservative remap between meshes.

pub mod discretisation;
pub mod generic_rhs;
pub mod grid;
pub mod initial;
pub mod moving;
pub mod physics;
pub mod remap;
pub mod uniform;

pub use discretisation::Discretisation;
pub use generic_rhs::GenericRhs;
pub use moving::build::{MovingMesh, MovingMeshSettings};
pub use moving::MovingMeshModel;
pub use uniform::UniformModel;
