//! levee: a viscous liquid spreading over a deformable granular bed.
//!
//! The two-layer thin-film model of Hinton & Slim (JFM Rapids 2023), discretised by
//! conservative finite volumes with Kurganov–Tadmor face states, with an analytic sparse
//! Jacobian, advanced by diffsol's BDF (or RK4 for reference).
//!
//! Layers (see ARCHITECTURE.md, whose table `.ci/imports.py` enforces): [`commands`] →
//! [`validation`] → [`run`] → [`scene`] / [`analysis`] / [`output`] → [`model`] →
//! [`model::physics`], with [`plot`] (drawing) importing nothing of levee; `levee_solvers`
//! holds the physics-free time integrators.

// Numerical kernels index several arrays in lock-step (LAPACK-style loops, stencils), and
// `!(x > y)` is the deliberate NaN-rejecting form of range checks.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod commands;
pub mod model;
pub mod output;
pub mod plot;
pub mod run;
pub mod scene;
pub mod validation;
