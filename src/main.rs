//! The `levee` command line.

use clap::{Parser, Subcommand};
use levee::output::{inspect_report, RunFile};
use levee::run::{run_scene, RunError, RunOptions};
use levee::scene::{Scene, DEFAULT_SCENE_TOML};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Viscous liquid spreading over a deformable granular bed (Hinton & Slim, JFM Rapids 2023).
#[derive(Parser)]
#[command(name = "levee", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (the built-in figure-2 scene if none is given) and write its HDF5 file.
    Run {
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
    },
    /// Print the default scene as TOML, to copy and edit.
    Scene,
    /// Print a run file's scene, status, outputs, diagnostics and solver statistics.
    Inspect {
        /// HDF5 file written by `levee run`.
        file: PathBuf,
    },
}

/// Exit code 2: bad input. Exit code 1: the run or I/O failed.
fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Scene => {
            print!("{DEFAULT_SCENE_TOML}");
            ExitCode::SUCCESS
        }
        Command::Inspect { file } => match RunFile::open(&file) {
            Ok(run) => {
                println!("{}", file.display());
                print!("{}", inspect_report(&run));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("levee inspect: {e}");
                ExitCode::from(2)
            }
        },
        Command::Run {
            scene,
            set,
            output,
            force,
            quiet,
        } => {
            let scene = match &scene {
                Some(path) => Scene::from_file(path, &set),
                None => Scene::from_toml_str(DEFAULT_SCENE_TOML, &set),
            };
            let scene = match scene {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("levee run: {e}");
                    return ExitCode::from(2);
                }
            };
            let interrupt = Arc::new(AtomicBool::new(false));
            let flag = interrupt.clone();
            // Ctrl-C / SIGTERM: finish the current step, write everything, mark `interrupted`
            let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
            let opts = RunOptions {
                output,
                force,
                progress: !quiet,
                interrupt: Some(interrupt),
            };
            match run_scene(&scene, &opts) {
                Ok(summary) => {
                    eprint!("{}", summary.report());
                    if summary.status.is_completed() {
                        ExitCode::SUCCESS
                    } else {
                        ExitCode::from(1)
                    }
                }
                Err(RunError::Input(e)) => {
                    eprintln!("levee run: {e}");
                    ExitCode::from(2)
                }
                Err(e @ RunError::Output(levee::output::OutputError::Exists { .. })) => {
                    eprintln!("levee run: {e}");
                    ExitCode::from(2)
                }
                Err(e) => {
                    eprintln!("levee run: {e}");
                    ExitCode::from(1)
                }
            }
        }
    }
}
