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
    /// Benchmark whole runs over grid sizes: median wall time of `--repeat` runs, steps, LU
    /// count, Newton iterations, phase split, peak memory; writes DIR/bench.csv, bench.png, bench.md.
    Bench {
        /// Scene file (default: the built-in scene).
        scene: Option<PathBuf>,
        /// Override a scene key (repeatable).
        #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
        /// Grid sizes N (comma separated).
        #[arg(long, value_delimiter = ',', default_value = "1000,2500,5000")]
        cells: Vec<usize>,
        /// Runs per size (the median is reported).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Output directory.
        #[arg(long, default_value = "bench")]
        out: PathBuf,
    },
    /// One benchmark run in this process, printed as a CSV line (used by `bench`).
    #[command(hide = true)]
    BenchOne {
        scene: Option<PathBuf>,
        #[arg(short = 's', long = "set")]
        set: Vec<String>,
    },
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
    /// Continue an interrupted, killed or failed run from its checkpoint to its end time,
    /// or extend any run (a complete one too) to a later end time, appending to the same file.
    Resume {
        /// HDF5 file written by `levee run`.
        file: PathBuf,
        /// New end time (later than the time the run reached), e.g. `--t-end 1e6`; the
        /// file's scene then records it.
        #[arg(long = "t-end", value_name = "T")]
        t_end: Option<f64>,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Print the default scene as TOML, to copy and edit.
    Scene,
    /// Plot a run file (profiles like fig 2 + time series of x_c, L, max h_l), or a sweep's
    /// summary.csv (trapped fraction against mu_s, like fig 8a), as PNG; or with --animate a
    /// run's profiles over every saved time as an animated GIF.
    Plot {
        /// HDF5 file written by `levee run`, or a sweep's summary.csv.
        file: PathBuf,
        /// Snapshot times (nearest output times are used). Default: 0, 0.1, 50, 1000, 1e5.
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        times: Vec<f64>,
        /// Output PNG (default: FILE with extension .png).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Instead of the PNG, write an animated GIF of the profiles over every saved time.
        #[arg(long, value_name = "OUT.gif", conflicts_with_all = ["times", "output"])]
        animate: Option<PathBuf>,
        /// No progress bar (with --animate).
        #[arg(short, long)]
        quiet: bool,
    },
    /// Run every figure scene of the paper (data/scenes/paper/) and make its PNGs.
    Figures {
        /// Output directory.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
        /// Only the figures whose names contain one of these strings (e.g. fig2, fig8a).
        #[arg(long = "only", value_name = "NAME")]
        only: Vec<String>,
        /// Override a key of every figure scene (e.g. `--set domain.dx=0.02` for a quick look).
        #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
        /// Threads for sweep members (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Run a scene's [sweep] (members in parallel), or plan it for a cluster, or collect it.
    Sweep {
        /// Scene file with a [sweep] section (not needed with --collect).
        scene: Option<PathBuf>,
        /// Override a scene key (repeatable).
        #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
        /// Output directory of the members' files and summary.csv (default: the scene's name).
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Write one scene file per member, commands.txt and a Slurm job-array script into
        /// DIR instead of running.
        #[arg(long, value_name = "DIR")]
        plan: Option<PathBuf>,
        /// Build DIR/summary.csv from the members' HDF5 files in DIR.
        #[arg(long, value_name = "DIR", conflicts_with = "plan")]
        collect: Option<PathBuf>,
        /// Command the plan's scripts use to call levee (default: this executable).
        #[arg(long)]
        levee: Option<String>,
    },
    /// Run the stiff and extreme-case suite (validation/extreme/*.toml) and write DIR/EXTREME.md.
    Extreme {
        /// Directory for EXTREME.md.
        #[arg(long, default_value = "validation")]
        out: PathBuf,
        /// Run only the cases whose names contain one of these strings.
        #[arg(long = "only", value_name = "NAME")]
        only: Vec<String>,
        /// Wall-time limit of one case, in seconds.
        #[arg(long, default_value_t = levee::validation::extreme::CASE_WALL_LIMIT_S)]
        case_limit: f64,
        /// Override a scene key in every case, e.g. `--set domain.mesh='"moving"'` (repeatable).
        #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run the validation suite and write DIR/REPORT.md (+ CSV and PNG files).
    Validate {
        /// Run the full suite (expensive; the committed report) instead of the fast subset.
        #[arg(long)]
        full: bool,
        /// Output directory.
        #[arg(long, default_value = "validation-out")]
        out: PathBuf,
        /// With --full: skip the stiff/extreme-case section.
        #[arg(long)]
        no_extreme: bool,
        /// Run only this case (repeatable): huppert, huppert_axisym, stage1, conservation,
        /// conservation_axisym, jacobian, bdf_vs_rk4, grid, regularisation, converged_alpha
        /// (with --full only), extreme. The report still includes every case whose results an
        /// earlier run kept in DIR/results/.
        #[arg(long = "only", value_name = "CASE")]
        only: Vec<String>,
        /// Skip the cases whose results are already kept in DIR/results/ (resume a stopped
        /// suite).
        #[arg(long)]
        resume: bool,
    },
    /// Work–precision study: error against wall time for BDF, RK4, TR-BDF2, ESDIRK34.
    /// Without SCENE or --set, runs the default study (figure-2 scene: t = 1 on dx = 0.004,
    /// t = 16 on dx = 0.02, t = 1e5 on dx = 0.02).
    Converge {
        /// Scene file (TOML); default: the built-in scene.
        scene: Option<PathBuf>,
        /// Override a scene key (repeatable).
        #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
        /// Methods, comma-separated: bdf,rk4,tr-bdf2,esdirk34.
        #[arg(long, value_delimiter = ',')]
        methods: Option<Vec<String>>,
        /// Tolerances (rtol; atol = rtol/100) of the implicit methods, comma-separated.
        #[arg(long, value_delimiter = ',')]
        tolerances: Option<Vec<f64>>,
        /// RK4 step factors (dt = factor dx^2 / alpha), comma-separated.
        #[arg(long, value_delimiter = ',')]
        rk4_factors: Option<Vec<f64>>,
        /// Timing repeats (best of N).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Output directory.
        #[arg(long, default_value = "converge-out")]
        out: PathBuf,
        /// Run only the study with this label (repeatable); the report still
        /// includes every study an earlier run kept in DIR/results/.
        #[arg(long = "only", value_name = "LABEL")]
        only: Vec<String>,
        /// Skip the studies already kept in DIR/results/ (resume a stopped study).
        #[arg(long)]
        resume: bool,
        /// Instead of the method study: the moving mesh against the uniform grid at each of
        /// `--cells`, both against the converged `--reference` run file (DIR/MESH_STUDY.md).
        #[arg(long, requires = "reference")]
        mesh_study: bool,
        /// Reference run file of the mesh study (a uniform fine-grid run of the same scene).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Cell counts of the mesh study, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "250,500,1000,2000")]
        cells: Vec<usize>,
        /// Meshes of the mesh study, comma-separated: uniform,moving.
        #[arg(long, value_delimiter = ',', default_value = "uniform,moving")]
        meshes: Vec<String>,
        /// Comparison times of the mesh study (output times of the reference), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "16,1000,100000")]
        times: Vec<f64>,
    },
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
        Command::Validate {
            full,
            out,
            no_extreme,
            only,
            resume,
        } => {
            let mode = if full {
                levee::validation::cases::Mode::Full
            } else {
                levee::validation::cases::Mode::Fast
            };
            let cmd = command_line();
            let mut log = |s: &str| eprintln!("{s}");
            let options = levee::validation::ValidateOptions {
                mode,
                out: &out,
                command_line: &cmd,
                with_extreme: !no_extreme,
                only: &only,
                resume,
            };
            match levee::validation::validate_command(&options, &mut log) {
                Ok((_, failures)) => {
                    eprintln!("wrote {}", out.join("REPORT.md").display());
                    for f in &failures {
                        eprintln!("FAILED {f}");
                    }
                    if failures.is_empty() {
                        ExitCode::SUCCESS
                    } else {
                        ExitCode::from(1)
                    }
                }
                Err(e) => {
                    eprintln!("levee validate: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Command::Converge {
            scene,
            set,
            methods,
            tolerances,
            rk4_factors,
            repeats,
            out,
            only,
            resume,
            mesh_study,
            reference,
            cells,
            meshes,
            times,
        } => {
            if mesh_study {
                let mut kinds = Vec::new();
                for m in &meshes {
                    kinds.push(match m.as_str() {
                        "uniform" => levee::scene::MeshKind::Uniform,
                        "moving" => levee::scene::MeshKind::Moving,
                        other => {
                            eprintln!("levee converge: --meshes: unknown mesh {other:?} (uniform or moving)");
                            return ExitCode::from(2);
                        }
                    });
                }
                let scene = match scene.as_deref() {
                    Some(p) => levee::scene::Scene::from_file(p, &set),
                    None => levee::scene::Scene::from_toml_str("", &set),
                };
                let scene = match scene {
                    Ok(s) => s,
                    Err(e) => {
                        eprintln!("levee converge: {e}");
                        return ExitCode::from(2);
                    }
                };
                let cmd = command_line();
                let reference = reference.expect("clap requires --reference");
                let mut log = |s: &str| eprintln!("{s}");
                let study = levee::validation::mesh_study::MeshStudy {
                    scene,
                    cells,
                    meshes: kinds,
                    reference,
                    times,
                };
                return match levee::validation::mesh_study::mesh_study_command(
                    &study, &out, &cmd, &mut log,
                ) {
                    Ok(_) => ExitCode::SUCCESS,
                    Err(e) => {
                        eprintln!("levee converge --mesh-study: {e}");
                        ExitCode::from(1)
                    }
                };
            }
            let studies = match levee::validation::converge::studies_from_args(
                scene.as_deref(),
                &set,
                methods,
                tolerances,
                rk4_factors,
                repeats,
            ) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("levee converge: {e}");
                    return ExitCode::from(2);
                }
            };
            let cmd = command_line();
            let mut log = |s: &str| eprintln!("{s}");
            match levee::validation::converge_command(&studies, &out, &cmd, &only, resume, &mut log)
            {
                Ok(_) => {
                    eprintln!("wrote {}", out.join("CONVERGE.md").display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("levee converge: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Command::Bench {
            scene,
            set,
            cells,
            repeat,
            out,
        } => match levee::commands::bench::bench(scene.as_deref(), &set, &cells, repeat, &out) {
            Ok(md) => {
                let _ = std::fs::write(out.join("bench.md"), &md);
                print!("{md}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("levee bench: {e}");
                ExitCode::from(1)
            }
        },
        Command::BenchOne { scene, set } => {
            let scene = match &scene {
                Some(path) => Scene::from_file(path, &set),
                None => Scene::from_toml_str(DEFAULT_SCENE_TOML, &set),
            };
            match scene
                .map_err(|e| e.to_string())
                .and_then(|s| levee::commands::bench::bench_one(&s))
            {
                Ok(row) => {
                    println!("{}", row.csv());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("levee bench-one: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Scene => {
            print!("{}", levee::scene::documented_default());
            ExitCode::SUCCESS
        }
        Command::Plot {
            file,
            times,
            output,
            animate,
            quiet,
        } => levee::commands::plot::cli(&file, &times, output, animate, quiet),
        Command::Figures {
            out,
            only,
            set,
            threads,
        } => levee::commands::figures::cli(&out, &only, &set, threads),
        Command::Sweep {
            scene,
            set,
            out,
            threads,
            plan,
            collect,
            levee,
        } => levee::commands::sweep::cli(levee::commands::sweep::SweepArgs {
            scene,
            set,
            out,
            threads,
            plan,
            collect,
            levee,
        }),
        Command::Extreme {
            out,
            only,
            case_limit,
            set,
        } => match levee::validation::extreme::run_cases(&out, &only, &set, case_limit) {
            Ok(table) => {
                print!("{table}");
                eprintln!("wrote {}", out.join("EXTREME.md").display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("levee extreme: {e}");
                ExitCode::from(1)
            }
        },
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
            report_run("run", run_scene(&scene, &opts))
        }
        Command::Resume { file, t_end, quiet } => {
            let interrupt = Arc::new(AtomicBool::new(false));
            let flag = interrupt.clone();
            let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
            let opts = RunOptions {
                output: None,
                force: false,
                progress: !quiet,
                interrupt: Some(interrupt),
            };
            report_run("resume", levee::run::resume(&file, &opts, t_end))
        }
    }
}

/// Print a run's summary (and, if it stopped early, one paragraph saying why and what is
/// saved); exit 0 if complete, 1 if it failed or was interrupted, 2 for bad input.
/// The command line as typed, `levee …` (recorded in reports).
fn command_line() -> String {
    std::iter::once("levee".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}

fn report_run(cmd: &str, result: Result<levee::run::RunSummary, RunError>) -> ExitCode {
    match result {
        Ok(summary) => {
            eprint!("{}", summary.report());
            if summary.status.is_completed() {
                ExitCode::SUCCESS
            } else {
                eprintln!("\n{}", levee::run::stop_paragraph(&summary));
                ExitCode::from(1)
            }
        }
        Err(RunError::Input(e)) => {
            eprintln!("levee {cmd}: {e}");
            ExitCode::from(2)
        }
        Err(e @ RunError::Output(levee::output::OutputError::Exists { .. })) => {
            eprintln!("levee {cmd}: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("levee {cmd}: {e}");
            ExitCode::from(1)
        }
    }
}
