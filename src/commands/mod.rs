//! The command-line edge: one module per `levee` command, each with its clap arguments and
//! an entry point `cli` that runs the command and returns its exit code (2: bad input, 1: the
//! run or I/O failed). `src/main.rs` only parses and dispatches. May import every layer below;
//! nothing below imports it.

pub mod animate;
pub mod bench;
pub mod converge;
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

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The command line as typed, `levee …`, for the provenance a report records.
pub fn command_line() -> String {
    std::iter::once("levee".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A flag that Ctrl-C or SIGTERM sets: a run polls it, finishes its current step, writes
/// everything and marks itself `interrupted` instead of dying with nothing saved.
pub fn interrupt_flag() -> Arc<AtomicBool> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = interrupt.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    interrupt
}

/// Print `log` lines of a long command on stderr.
fn log_to_stderr(line: &str) {
    eprintln!("{line}");
}
