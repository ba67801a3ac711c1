//! `levee resume FILE [--t-end T]`: continue a run from its checkpoint, in the same file.

use super::exit::Stop;
use super::run::report_run;
use crate::run::RunOptions;
use std::path::PathBuf;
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

/// Resume the run; exit codes as `levee run`'s.
pub fn cli(a: Args) -> ExitCode {
    let stop = Stop::on_signals();
    let opts = RunOptions {
        output: None,
        force: false,
        progress: !a.quiet,
        interrupt: Some(stop.flag.clone()),
    };
    report_run("resume", crate::run::resume(&a.file, &opts, a.t_end), &stop)
}
