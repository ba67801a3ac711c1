//! The `levee` command line: clap parses it, and each command's module in `levee::commands`
//! (with its arguments) runs it.

use clap::{Parser, Subcommand};
use levee::commands::{
    bench, converge, exit, extreme, figures, inspect, plot, resume, run, scene, sweep, validate,
};
use std::process::ExitCode;

/// Viscous liquid spreading over a deformable granular bed (Hinton & Slim, JFM Rapids 2023).
#[derive(Parser)]
#[command(name = "levee", version, about, after_help = exit::TABLE)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Benchmark whole runs over grid sizes: median wall time of `--repeat` runs, steps, LU
    /// count, Newton iterations, phase split, peak memory; writes DIR/bench.csv, bench.png, bench.md.
    Bench(bench::Args),
    /// One benchmark run in this process, printed as a CSV line (used by `bench`).
    #[command(hide = true)]
    BenchOne(bench::OneArgs),
    /// Run a scene (the built-in figure-2 scene if none is given) and write its HDF5 file.
    Run(run::Args),
    /// Continue an interrupted, killed or failed run from its checkpoint to its end time,
    /// or extend any run (a complete one too) to a later end time, appending to the same file.
    Resume(resume::Args),
    /// Print the default scene as TOML, to copy and edit.
    Scene,
    /// Plot a run file (profiles like fig 2 + time series of x_c, L, max h_l), or a sweep's
    /// summary.csv (trapped fraction against mu_s, like fig 8a), as PNG; or with --animate a
    /// run's profiles over every saved time as an animated GIF.
    Plot(plot::Args),
    /// Run every figure scene of the paper (data/scenes/paper/) and make its PNGs.
    Figures(figures::Args),
    /// Run a scene's [sweep] (members in parallel), or plan it for a cluster, or collect it.
    Sweep(sweep::SweepArgs),
    /// Run the stiff and extreme-case suite (validation/extreme/*.toml) and write DIR/EXTREME.md.
    Extreme(extreme::Args),
    /// Run the validation suite and write DIR/REPORT.md (+ CSV and PNG files).
    Validate(validate::Args),
    /// Work–precision study: error against wall time for BDF, RK4, TR-BDF2, ESDIRK34.
    /// Without SCENE or --set, runs the default study (figure-2 scene: t = 1 on dx = 0.004,
    /// t = 16 on dx = 0.02, t = 1e5 on dx = 0.02).
    Converge(converge::Args),
    /// Print a run file's scene, status, outputs, diagnostics and solver statistics.
    Inspect(inspect::Args),
}

/// Exit codes: [`exit::TABLE`], the same for every command.
fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Bench(a) => bench::cli(a),
        Command::BenchOne(a) => bench::cli_one(a),
        Command::Run(a) => run::cli(a),
        Command::Resume(a) => resume::cli(a),
        Command::Scene => scene::cli(),
        Command::Plot(a) => plot::cli(a),
        Command::Figures(a) => figures::cli(a),
        Command::Sweep(a) => sweep::cli(a),
        Command::Extreme(a) => extreme::cli(a),
        Command::Validate(a) => validate::cli(a),
        Command::Converge(a) => converge::cli(a),
        Command::Inspect(a) => inspect::cli(a),
    }
}
