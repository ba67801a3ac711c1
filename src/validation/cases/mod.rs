//! The suite's cases. Each is a data file, `validation/cases/<name>.toml` (the scene as
//! overrides of the default scene, its parameters and the bounds of its measured numbers in
//! each mode: [`Case`], [`case_file`]), and a module here, named by what it checks, whose
//! `run` measures those numbers. [`super::suite`] runs them in order.

pub mod analytic_jacobian;
pub mod bdf_vs_rk4;
pub mod case_file;
pub mod conservation;
pub mod conservation_axisym;
pub mod converged_alpha;
pub mod density_conservation;
pub mod density_flux;
pub mod density_one;
pub mod grid_convergence;
pub mod huppert_similarity;
pub mod regularisation_sensitivity;
pub mod stage1_shape;

pub use case_file::{runs_in, Bound, Case, MeshChoice, Mode, CASE_FILES};
