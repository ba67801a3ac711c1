//! The command-line edge: one module per `levee` command, each with its clap arguments and
//! an entry point `cli` that runs the command and returns its exit code ([`exit`]: 0 complete,
//! 1 failed while running, 2 refused, 130/143 interrupted). `src/main.rs` only parses and
//! dispatches. May import every layer below; nothing below imports it.

pub mod animate;
pub mod bench;
pub mod converge;
pub mod exit;
pub mod extreme;
pub mod figures;
pub mod inspect;
pub mod mesh_study;
pub mod plot;
pub mod resume;
pub mod run;
mod run_view;
pub mod scene;
pub mod sweep;
pub mod validate;

/// The command line as typed, `levee …`, for the provenance a report records.
pub fn command_line() -> String {
    std::iter::once("levee".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Print `log` lines of a long command on stderr.
fn log_to_stderr(line: &str) {
    eprintln!("{line}");
}
