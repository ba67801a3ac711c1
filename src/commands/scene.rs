//! `levee scene`: the default scene with every key documented, to copy and edit.

use std::process::ExitCode;

/// Print the default scene as TOML.
pub fn cli() -> ExitCode {
    print!("{}", crate::scene::documented_default());
    ExitCode::SUCCESS
}
