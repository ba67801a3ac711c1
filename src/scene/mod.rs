//! The run description ("scene"): what to simulate and how.
//!
//! A scene is a TOML document with the top-level keys `name` and `t_end` and
//! the sections `[physics]`, `[bed]`, `[deposit]`, `[domain]`,
//! `[regularisation]`, `[solver]` and `[output]`. Every key is optional: a
//! scene names only what it changes relative to the built-in default, which
//! is the run of figure 2 of Hinton & Slim (2023) and is listed, with
//! comments, in `data/scenes/figure2.toml` ([`DEFAULT_SCENE_TOML`]).
//! Unknown sections or keys are errors.
//!
//! The table of [`keys`] is the reference of the format: meaning, default and allowed range
//! of every key (`levee scene` prints it as the documented default scene). All lengths
//! are scaled by the initial granular bed thickness `L` and times by the
//! granular shearing time scale `T_g` (paper, eq. 2.10). Float keys accept
//! TOML integers (`t_end = 100`).
//!
//! Scenes are loaded with [`Scene::from_file`] or [`Scene::from_toml_str`],
//! both of which take command-line overrides of the form `section.key=value`
//! (or `key=value` for the top-level keys), apply them, and then validate the
//! result ([`Scene::validate`]).
//!
//! Files: [`types`] (the section structs and derived quantities), [`keys`] (the table),
//! [`load`] (parsing, overrides, error messages), `validate` (ranges from the table and the
//! named rules between keys), [`dimensional`] (`[physical]`) and [`sweep`] (`[sweep]`). The
//! scene imports only the model's plain types (deposit shape and profile); nothing of runs.

pub mod dimensional;
pub mod keys;
pub mod load;
pub mod sweep;
pub mod types;
mod validate;

#[cfg(test)]
mod tests;

pub use keys::documented_default;
pub use load::{SceneError, DEFAULT_SCENE_TOML};
pub use types::*;
