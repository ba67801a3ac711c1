//! levee: a viscous liquid spreading over a deformable granular bed.
//!
//! The two-layer thin-film model of Hinton & Slim (JFM Rapids 2023), discretised by
//! conservative finite volumes with Kurganov–Tadmor face states, with an analytic sparse
//! Jacobian, advanced by diffsol's BDF (or RK4 for reference).
//!
//! Layout: [`physics`] (rheology, face fluxes) → [`model`] (the semi-discrete system on a
//! [`grid`]) → `levee_solvers` (time integrators, physics-free) → [`run`] (scene to file) with
//! [`scene`] and [`output`] at the edge.

// Numerical kernels index several arrays in lock-step (LAPACK-style loops, stencils), and
// `!(x > y)` is the deliberate NaN-rejecting form of range checks.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod checkpoint;
pub mod diagnostics;
pub mod dimensional;
pub mod extreme;
pub mod figures;
pub mod grid;
pub mod initial;
pub mod model;
pub mod output;
pub mod physics;
pub mod plot;
pub mod run;
pub mod scene;
pub mod stages;
pub mod sweep;
pub mod validation;
