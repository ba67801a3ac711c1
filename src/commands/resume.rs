//! `levee resume FILE [--t-end T]`: continue a run from its checkpoint, in the same file.

use super::exit::Stop;
use super::run::report_run;
use crate::run::{error_estimate, RunOptions};
use levee_solvers::Status;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// HDF5 file written by `levee run`.
    file: PathBuf,
    /// New end time (later than the time the run reached), e.g. `--t-end 1e6`; the
    /// file's scene then records it.
    #[arg(long = "t-end", value_name = "T")]
    t_end: Option<f64>,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

/// Resume the run; exit codes as `levee run`'s. A complete run whose error estimate
/// (`output.error_estimate`) was interrupted gets only the estimate.
pub fn cli(a: Args) -> ExitCode {
    let stop = Stop::on_signals();
    let opts = RunOptions {
        output: None,
        force: false,
        progress: !a.quiet,
        interrupt: Some(stop.flag.clone()),
    };
    if a.t_end.is_none() {
        match error_estimate::pending(&a.file) {
            Ok(Some(scene)) => return estimate_only(&scene, &a.file, &opts),
            Ok(None) => {}
            Err(e) => {
                eprintln!("levee resume: {e}");
                return ExitCode::from(2);
            }
        }
    }
    report_run("resume", crate::run::resume(&a.file, &opts, a.t_end), &stop)
}

/// The coarse runs and the group of a complete run file (see [`error_estimate`]).
fn estimate_only(scene: &crate::scene::Scene, file: &Path, opts: &RunOptions) -> ExitCode {
    eprintln!(
        "{}: the run is complete; computing its error estimate only",
        file.display()
    );
    match error_estimate::estimate_run(scene, file, &Status::Completed, opts.interrupt.clone()) {
        Ok(e) => {
            eprintln!(
                "  trapped fraction ({})\n  inside crests ({})",
                e.describe_last("trapped_fraction"),
                e.describe_last("inside_crests")
            );
            eprint!("{}", e.report_line());
            if e.result.is_ok() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("levee resume: {e}");
            ExitCode::from(1)
        }
    }
}
