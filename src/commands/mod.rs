//! The command-line edge beyond a single run: `plot` (and its `--animate`), `figures`, `sweep`, `bench` and
//! `extreme`. May import every layer below; nothing below imports it.

pub mod animate;
pub mod bench;
pub mod figures;
pub mod plot;
mod run_view;
pub mod sweep;
