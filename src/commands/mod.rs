//! The command-line edge beyond a single run: `plot`, `figures`, `sweep`, `bench` and
//! `extreme`. May import every layer below; nothing below imports it.

pub mod bench;
pub mod figures;
pub mod plot;
pub mod sweep;
