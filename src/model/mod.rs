//! The model: the grid, the initial state, the semi-discrete two-layer system and its
//! [`physics`] (rheology, face fluxes, dual numbers). Knows nothing of scenes, files or time
//! stepping; it imports only itself and `levee_solvers`' system trait.

pub mod grid;
pub mod initial;
pub mod mesh_layout;
pub mod moving_faces;
pub mod moving_mesh;
pub mod physics;
pub mod remap;
pub mod two_layer;

pub use moving_mesh::MovingMeshModel;
pub use two_layer::{GenericRhs, TwoLayerModel};
