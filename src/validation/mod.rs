//! The validation library: the suite's cases (`levee validate`), the work–precision and
//! mesh studies (`levee converge`), the stiff and extreme cases (`levee extreme`), and the
//! reports they write. The commands themselves are in `crate::commands`.
//!
//! Each case is a scene (overrides of the default scene) plus the bounds its measured errors
//! must meet, as data in `validation/cases/*.toml` (embedded in the binary, so the suite runs
//! from any directory), and a module of [`cases`] that measures them. [`suite::run_suite`]
//! runs them in the fast or the full mode and [`report::write_report`] writes `REPORT.md`, a
//! CSV of every table and the PNG plots. `tests/validation_fast.rs` runs the fast mode and
//! fails if a bound is crossed.

pub mod cases;
pub mod common;
pub mod double_double;
pub mod extreme;
pub mod huppert;
pub mod jacobian;
pub mod mesh_study;
pub mod report;
pub mod saved;
pub mod suite;
pub mod summary;
pub mod work_precision;

pub use common::scene_with;
