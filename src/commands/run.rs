//! `levee run [SCENE] [--set …] [-o FILE]`: one run, written to its HDF5 file.

use super::interrupt_flag;
use crate::output::OutputError;
use crate::run::{run_scene, stop_paragraph, RunError, RunOptions, RunSummary};
use crate::scene::Scene;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML). Default: the built-in scene printed by `levee scene`.
    scene: Option<PathBuf>,
    /// Override a scene key, e.g. `--set physics.alpha=10` (repeatable).
    #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Output file (default: the scene's `output.file`, or `<name>.h5`).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

/// Run the scene; Ctrl-C stops it cleanly (see [`interrupt_flag`]).
pub fn cli(a: Args) -> ExitCode {
    let scene = match Scene::load(a.scene.as_deref(), &a.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("levee run: {e}");
            return ExitCode::from(2);
        }
    };
    let opts = RunOptions {
        output: a.output,
        force: a.force,
        progress: !a.quiet,
        interrupt: Some(interrupt_flag()),
    };
    report_run("run", run_scene(&scene, &opts))
}

/// Print a run's summary (and, if it stopped early, one paragraph saying why and what is
/// saved); exit 0 if complete, 1 if it failed or was interrupted (its error estimate too, when
/// asked for), 2 for bad input (a bad scene, or an output file that exists).
pub(super) fn report_run(cmd: &str, result: Result<RunSummary, RunError>) -> ExitCode {
    match result {
        Ok(summary) => {
            eprint!("{}", summary.report());
            let estimate_missing = summary
                .error_estimate
                .as_ref()
                .is_some_and(|e| e.result.is_err());
            if summary.status.is_completed() && estimate_missing {
                // the run is whole, its asked-for error bar is not
                eprintln!(
                    "\nThe run is complete but its error estimate is not: `levee resume {}` \
                     computes it.",
                    summary.path.display()
                );
                ExitCode::from(1)
            } else if summary.status.is_completed() {
                ExitCode::SUCCESS
            } else {
                eprintln!("\n{}", stop_paragraph(&summary));
                ExitCode::from(1)
            }
        }
        Err(RunError::Input(e)) => {
            eprintln!("levee {cmd}: {e}");
            ExitCode::from(2)
        }
        Err(e @ RunError::Output(OutputError::Exists { .. })) => {
            eprintln!("levee {cmd}: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("levee {cmd}: {e}");
            ExitCode::from(1)
        }
    }
}
