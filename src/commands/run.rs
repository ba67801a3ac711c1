//! `levee run [SCENE] [--set …] [-o FILE] [--force | --continue]`: one run, written to its
//! HDF5 file.

use super::exit::{self, Stop};
use crate::run::RunSummary;
use crate::run::{continue_scene, run_scene, stop_paragraph, Continued, RunError, RunOptions};
use crate::scene::Scene;
use levee_solvers::Status;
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
    /// Replace an existing output file (never one another process is writing).
    #[arg(long)]
    force: bool,
    /// If the output file already holds this scene's run: nothing to do if it is complete,
    /// resume it if it stopped (what a requeued cluster task needs). A file of another scene
    /// is still refused without --force.
    #[arg(long = "continue")]
    continue_: bool,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

/// Run the scene; SIGINT / SIGTERM stop it cleanly ([`Stop`]).
pub fn cli(a: Args) -> ExitCode {
    let scene = match Scene::load(a.scene.as_deref(), &a.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("levee run: {e}");
            return exit::refused();
        }
    };
    let stop = Stop::on_signals();
    let opts = RunOptions {
        output: a.output,
        force: a.force,
        progress: !a.quiet,
        interrupt: Some(stop.flag.clone()),
    };
    if a.continue_ {
        return match continue_scene(&scene, &opts) {
            Ok(Continued::AlreadyComplete(path)) => {
                eprintln!(
                    "{}: complete (this scene's run, already; nothing to do)",
                    path.display()
                );
                ExitCode::SUCCESS
            }
            Ok(Continued::Ran(summary)) => report_run("run", Ok(*summary), &stop),
            Err(e) => report_run("run", Err(e), &stop),
        };
    }
    report_run("run", run_scene(&scene, &opts), &stop)
}

/// Print a run's summary (and, if it stopped early, one paragraph saying why and what is
/// saved), or the one line of a refusal or a failed write; exit with the code of
/// [`exit`]: 0 complete, 1 failed (the run, or its asked-for error estimate), 2 refused,
/// 130 / 143 interrupted.
pub(super) fn report_run(cmd: &str, result: Result<RunSummary, RunError>, stop: &Stop) -> ExitCode {
    match result {
        Ok(summary) => {
            eprint!("{}", summary.report());
            let estimate_missing = summary
                .error_estimate
                .as_ref()
                .is_some_and(|e| e.result.is_err());
            match summary.status {
                Status::Completed if estimate_missing => {
                    // the run is whole, its asked-for error bar is not
                    eprintln!(
                        "\nThe run is complete but its error estimate is not: `levee resume {}` \
                         computes it.",
                        summary.path.display()
                    );
                    exit::failed()
                }
                Status::Completed => ExitCode::SUCCESS,
                Status::Interrupted(_) => {
                    eprintln!("\n{}", stop_paragraph(&summary));
                    stop.exit_code()
                }
                _ => {
                    eprintln!("\n{}", stop_paragraph(&summary));
                    exit::failed()
                }
            }
        }
        Err(e) => {
            eprintln!("levee {cmd}: {e}");
            if e.is_refusal() {
                exit::refused()
            } else {
                exit::failed()
            }
        }
    }
}
