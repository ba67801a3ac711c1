//! One run: the setup of the model from a scene ([`setup`]), the integrator loop writing the
//! HDF5 file ([`solve`]), and checkpoints with resume ([`checkpoint`]). Imports the scene, the
//! model, the analysis and the output layers; nothing below it imports it.

pub mod checkpoint;
pub mod error_estimate;
pub mod setup;
pub mod solve;

pub use setup::{integrator, integrator_with_h0, Expand, RunError, Setup};
pub use solve::{
    continue_owned, continue_scene, resume, run_scene, solve_in_memory, status_text,
    stop_paragraph, Continued, RunOptions, RunSummary,
};
