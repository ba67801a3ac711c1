//! The physics of the two-layer model: rheology and face fluxes. Knows nothing of time
//! stepping or grids beyond one face's stencil.

pub mod density;
pub mod flux;
pub mod real;
pub mod rheology;
