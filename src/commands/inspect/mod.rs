//! `levee inspect FILE`: what a run file holds, as text.

mod report;

use crate::output::lock;
use crate::output::{read_extrapolated, RunFile};
use report::{extrapolated_report, inspect_report_owned, Ownership};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// HDF5 file written by `levee run`.
    file: PathBuf,
}

/// Print the file's name and report; exit 2 if it cannot be read.
pub fn cli(a: Args) -> ExitCode {
    match RunFile::open(&a.file) {
        Ok(run) => {
            println!("{}", a.file.display());
            let owner = lock::holder(&a.file).map_or(Ownership::Free, Ownership::Held);
            print!("{}", inspect_report_owned(&run, &owner));
            match read_extrapolated(&a.file) {
                Ok((status, group)) => {
                    print!("{}", extrapolated_report(status.as_deref(), group.as_ref()))
                }
                Err(e) => {
                    eprintln!("levee inspect: {e}");
                    return ExitCode::from(2);
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee inspect: {e}");
            ExitCode::from(2)
        }
    }
}
