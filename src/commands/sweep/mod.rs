//! Parameter sweeps: a scene's optional `[sweep]` section lists values of `mu_s`, `alpha` and
//! the deposit `shape`; the members are the scenes of every combination (the section itself
//! removed), each an independent run.
//!
//! * `levee sweep SCENE` runs the members in parallel (rayon; one thread per core unless
//!   `--threads N`), one HDF5 file per member in the output directory, and writes the
//!   summary table `summary.csv`. A member whose file is complete and was made from the same
//!   member scene is not recomputed, and one that stopped is resumed from its checkpoint, so
//!   an interrupted sweep goes on where it stopped.
//! * `levee sweep SCENE --plan DIR` writes, instead, one scene file per member, the list of
//!   their `levee run … --continue` commands (`commands.txt`) and a Slurm job-array script
//!   (`sweep.slurm`, one array task per member); after the cluster has run them,
//!   `levee sweep --collect DIR` builds the same summary table from the members' HDF5 files.
//!
//! Sweeps that share a directory (two terminals, a re-submitted array, a requeued task) take
//! each member through its file's lock ([`OwnerLock`]): a member is run by whichever process
//! holds its lock, and only if it is not complete from its scene. A sweep that finds a member
//! held by another process goes on with the others, then waits for that one and takes its
//! outcome (complete, or failed) as its own; it resumes the member itself only if the holder
//! stopped without an outcome (interrupted, killed). Waiting rather than skipping is what
//! lets every sweep on the directory end with the whole summary and the same exit code; the
//! summary is written to a temporary file and renamed, so a reader never sees half of one.
//!
//! With several grid spacings (`dx = [...]`) every parameter point is run on each grid and the
//! summary also gets `richardson.csv`: per point, the Richardson estimate of the trapped
//! fraction with its error bar ([`crate::analysis::richardson`]), which `levee plot` draws.
//!
//! With `equal_volume = true` (default) a member whose shape differs from the base scene's gets
//! the deposit height that keeps the base deposit's volume (same half-width), as figs 7 and 8a
//! compare triangular and quartic deposits of the same volume.

use crate::analysis::diagnostics::DIAGNOSTICS;
use crate::model::initial::{shape_volume, Mound};
use crate::output::lock::{self, Claim, WAIT_POLL};
use crate::output::{OwnerLock, RunFile};
use crate::run::{continue_owned, Continued, RunOptions};
use crate::scene::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

mod summary;

pub use summary::{
    estimates_csv, point_estimates, read_csv, summary_csv, summary_row, PointEstimate, SummaryRow,
    RICHARDSON_FILE,
};
use summary::{shape_name, write_summary};

/// Short text for a number in a member name: `0.05` → `0.05`, `10` → `10`.
fn num(v: f64) -> String {
    let s = format!("{v}");
    s.replace('+', "")
}

/// One member of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Member name (also its scene's `name` and file stem).
    pub name: String,
    pub scene: Scene,
}

/// The members of a scene's sweep (the scene itself, if it has no `[sweep]`), in the order
/// shape, alpha, mu_s, dx (dx varying fastest).
pub fn members(base: &Scene) -> Vec<Member> {
    let sw = base.sweep.clone().unwrap_or_default();
    let or_base = |v: &Vec<f64>, b: f64| if v.is_empty() { vec![b] } else { v.clone() };
    let mus = or_base(&sw.mu_s, base.physics.mu_s);
    let alphas = or_base(&sw.alpha, base.physics.alpha);
    let shapes = if sw.shape.is_empty() {
        vec![base.deposit.shape]
    } else {
        sw.shape.clone()
    };
    // `None`: the base scene's grid, and no grid in the member name
    let grids: Vec<Option<f64>> = if sw.dx.is_empty() {
        vec![None]
    } else {
        sw.dx.iter().copied().map(Some).collect()
    };
    let geometry = base.domain.geometry;
    let base_volume = shape_volume(&base.deposit.mound(), geometry);
    let mut out = Vec::new();
    for &shape in &shapes {
        for &alpha in &alphas {
            for (&mu, &dx) in mus.iter().flat_map(|m| grids.iter().map(move |g| (m, g))) {
                let mut s = base.clone();
                if let Some(dx) = dx {
                    s.domain.dx = Some(dx);
                    s.domain.cells = None;
                }
                s.sweep = None;
                s.physics.mu_s = mu;
                s.physics.alpha = alpha;
                if shape != base.deposit.shape {
                    s.deposit.shape = shape;
                    if sw.equal_volume && s.deposit.profile.is_none() {
                        let unit = shape_volume(
                            &Mound {
                                height: 1.0,
                                ..s.deposit.mound()
                            },
                            geometry,
                        );
                        s.deposit.height = base_volume / unit;
                    }
                }
                let name = format!(
                    "{}-{}-alpha{}-mu{}{}",
                    base.name,
                    shape_name(shape),
                    num(alpha),
                    num(mu),
                    dx.map_or(String::new(), |d| format!("-dx{}", num(d)))
                );
                s.name = name.clone();
                s.output.file = None;
                out.push(Member { name, scene: s });
            }
        }
    }
    out
}

/// Whether a member's file is complete and was made from this member scene.
pub fn is_done(path: &Path, scene: &Scene) -> bool {
    match RunFile::open(path) {
        Ok(run) => {
            run.status == "complete"
                && Scene::from_stored(&run.scene_toml, &[]).is_ok_and(|s| s == *scene)
        }
        Err(_) => false,
    }
}

/// What `run_sweep` did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    pub rows: Vec<SummaryRow>,
    /// Members skipped because their file was already complete.
    pub skipped: usize,
    /// Members another process held, whose outcome this sweep waited for and took.
    pub waited: usize,
    /// Members that failed to run: `(member, message)`.
    pub failed: Vec<(String, String)>,
    /// Whether an interrupt (Ctrl-C, SIGTERM) stopped members or kept them from starting.
    pub interrupted: bool,
    pub summary: PathBuf,
}

/// How one member went in this sweep.
enum MemberOutcome {
    /// Complete from its scene before this sweep took it: not recomputed.
    AlreadyDone,
    /// Run or resumed here to completion.
    Ran,
    /// Another process held it; this sweep waited and took its outcome (`Err`: it failed).
    Waited(Result<(), String>),
    /// Not complete: it failed, was interrupted or not started (`interrupted` says whether
    /// an interrupt stopped it).
    Failed { why: String, interrupted: bool },
}

/// Run every member (in parallel on `threads` threads; 0 = one per core) into `dir`, skipping
/// finished members and resuming stopped ones, and write `dir/summary.csv`.
///
/// Each member is taken through its lock: a member another process holds (a second sweep on
/// the same directory) is left to it until this sweep has done every other member, then
/// waited for (see the module's documentation). Once `interrupt` is set (Ctrl-C, SIGTERM) the
/// members in flight stop cleanly (their files say `interrupted` and hold everything computed
/// so far), no further member starts, no held member is waited for, and the summary holds
/// the rows there are.
pub fn run_sweep(
    base: &Scene,
    dir: &Path,
    threads: usize,
    quiet: bool,
    interrupt: Option<Arc<AtomicBool>>,
) -> Result<SweepReport, String> {
    use rayon::prelude::*;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let members = members(base);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let interrupted = || {
        interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    };
    let path_of = |m: &Member| dir.join(format!("{}.h5", m.name));
    // Every member nobody else holds; the held ones come back as `None`.
    let first: Vec<Option<MemberOutcome>> = pool.install(|| {
        members
            .par_iter()
            .map(|m| match OwnerLock::try_claim(&path_of(m)) {
                Ok(Claim::Owned(lock)) => Some(take_member(m, lock, quiet, &interrupt)),
                Ok(Claim::Held(_)) => None,
                Err(e) => Some(MemberOutcome::Failed {
                    why: e.to_string(),
                    interrupted: false,
                }),
            })
            .collect()
    });
    // Then the held ones, waited for.
    let outcomes: Vec<MemberOutcome> = pool.install(|| {
        members
            .par_iter()
            .zip(first)
            .map(|(m, first)| match first {
                Some(done) => done,
                None => wait_for_member(m, &path_of(m), quiet, &interrupt, &interrupted),
            })
            .collect()
    });
    let mut report = SweepReport {
        rows: Vec::new(),
        skipped: 0,
        waited: 0,
        failed: Vec::new(),
        interrupted: false,
        summary: PathBuf::new(),
    };
    for (m, outcome) in members.iter().zip(outcomes) {
        let path = path_of(m);
        match outcome {
            MemberOutcome::AlreadyDone | MemberOutcome::Ran | MemberOutcome::Waited(Ok(())) => {
                report.skipped += usize::from(matches!(outcome, MemberOutcome::AlreadyDone));
                report.waited += usize::from(matches!(outcome, MemberOutcome::Waited(_)));
                report.rows.push(summary_row(&path)?);
            }
            MemberOutcome::Waited(Err(why)) => {
                report.waited += 1;
                if let Ok(row) = summary_row(&path) {
                    report.rows.push(row);
                }
                report.failed.push((m.name.clone(), why));
            }
            MemberOutcome::Failed { why, interrupted } => {
                report.interrupted |= interrupted;
                if let Ok(row) = summary_row(&path) {
                    report.rows.push(row);
                }
                report.failed.push((m.name.clone(), why));
            }
        }
    }
    report.summary = write_summary(dir, &report.rows)?;
    Ok(report)
}

/// Run (or resume) a member this sweep owns, unless it is already complete from its scene.
fn take_member(
    m: &Member,
    lock: OwnerLock,
    quiet: bool,
    interrupt: &Option<Arc<AtomicBool>>,
) -> MemberOutcome {
    let path = lock.target().to_path_buf();
    if is_done(&path, &m.scene) {
        return MemberOutcome::AlreadyDone;
    }
    if interrupt
        .as_ref()
        .is_some_and(|f| f.load(Ordering::Relaxed))
    {
        return MemberOutcome::Failed {
            why: "not started: the sweep was interrupted".to_string(),
            interrupted: true,
        };
    }
    let opts = RunOptions {
        output: Some(path),
        force: true,
        progress: false,
        interrupt: interrupt.clone(),
    };
    match continue_owned(&m.scene, &opts, lock) {
        Ok(Continued::AlreadyComplete(_)) => MemberOutcome::AlreadyDone,
        Ok(Continued::Ran(s)) if s.status.is_completed() => {
            if !quiet {
                eprintln!(
                    "{}: complete, trapped fraction {:.4} ({:.1} s)",
                    m.name, s.last.trapped_fraction, s.stats.wall_seconds
                );
            }
            MemberOutcome::Ran
        }
        Ok(Continued::Ran(s)) => MemberOutcome::Failed {
            why: s.status.to_string(),
            interrupted: matches!(s.status, levee_solvers::Status::Interrupted(_)),
        },
        Err(e) => MemberOutcome::Failed {
            why: e.to_string(),
            interrupted: false,
        },
    }
}

/// Wait for a member another process holds, then take its outcome: complete or failed from
/// its scene is that process's result and is not redone; a member it left without an outcome
/// (interrupted, killed, not started) is taken over and run here.
fn wait_for_member(
    m: &Member,
    path: &Path,
    quiet: bool,
    interrupt: &Option<Arc<AtomicBool>>,
    interrupted: &dyn Fn() -> bool,
) -> MemberOutcome {
    let mut said = false;
    let lock = loop {
        match OwnerLock::try_claim(path) {
            Ok(Claim::Owned(lock)) => break lock,
            Ok(Claim::Held(holder)) => {
                if !said && !quiet {
                    eprintln!("{}: waiting for {holder}, which is running it", m.name);
                    said = true;
                }
            }
            Err(e) => {
                return MemberOutcome::Failed {
                    why: e.to_string(),
                    interrupted: false,
                }
            }
        }
        if interrupted() {
            let holder = lock::holder(path).map_or("another process".into(), |h| h.to_string());
            return MemberOutcome::Failed {
                why: format!("not taken: the sweep was interrupted while {holder} held it"),
                interrupted: true,
            };
        }
        std::thread::sleep(WAIT_POLL);
    };
    let outcome = RunFile::open(path)
        .ok()
        .filter(|run| Scene::from_stored(&run.scene_toml, &[]).is_ok_and(|s| s == m.scene));
    match outcome {
        Some(run) if run.status == "complete" => {
            if !quiet {
                eprintln!("{}: complete (run by another process)", m.name);
            }
            MemberOutcome::Waited(Ok(()))
        }
        Some(run) if run.status.starts_with("failed") => {
            MemberOutcome::Waited(Err(format!("{} (run by another process)", run.status)))
        }
        _ => take_member(m, lock, quiet, interrupt),
    }
}

/// Plan file names inside a plan directory.
pub const COMMANDS_FILE: &str = "commands.txt";
pub const SLURM_FILE: &str = "sweep.slurm";

/// Write one scene file per member into `dir`, the `levee run` command of each member
/// (`commands.txt`, one per line, run from `dir`) and a Slurm job-array script running line
/// `SLURM_ARRAY_TASK_ID + 1` of it. Returns the member scene files.
pub fn plan(base: &Scene, dir: &Path, levee: &str) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let members = members(base);
    let mut files = Vec::new();
    let mut commands = String::new();
    for m in &members {
        let scene_file = dir.join(format!("{}.toml", m.name));
        let text = format!(
            "# member {} of sweep {} (written by `levee sweep --plan`)\n{}",
            m.name,
            base.name,
            m.scene.to_toml()
        );
        std::fs::write(&scene_file, text).map_err(|e| format!("{}: {e}", scene_file.display()))?;
        let _ = writeln!(
            commands,
            "{levee} run {name}.toml -o {name}.h5 --continue --force -q",
            name = m.name
        );
        files.push(scene_file);
    }
    let cmd_path = dir.join(COMMANDS_FILE);
    std::fs::write(&cmd_path, &commands).map_err(|e| format!("{}: {e}", cmd_path.display()))?;
    let script = format!(
        "#!/bin/bash\n\
         # Slurm job array for sweep {name}: one task per member ({n} members).\n\
         # Submit from this directory with `sbatch {SLURM_FILE}`; afterwards run\n\
         # `levee sweep --collect <this directory>` to build summary.csv.\n\
         #SBATCH --job-name={name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output=slurm-%A_%a.out\n\
         set -euo pipefail\n\
         cd \"${{SLURM_SUBMIT_DIR:-.}}\"\n\
         line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {COMMANDS_FILE})\n\
         echo \"$line\"\n\
         eval \"$line\"\n",
        name = base.name,
        n = members.len(),
        last = members.len().saturating_sub(1),
    );
    let slurm = dir.join(SLURM_FILE);
    std::fs::write(&slurm, script).map_err(|e| format!("{}: {e}", slurm.display()))?;
    Ok(files)
}

/// Build `dir/summary.csv` from the HDF5 files of the members listed in `dir/commands.txt`
/// (or, without it, every `*.h5` in `dir`). Members without a readable file are reported as
/// missing.
pub fn collect(dir: &Path) -> Result<(PathBuf, Vec<SummaryRow>, Vec<String>), String> {
    let cmd_path = dir.join(COMMANDS_FILE);
    let files: Vec<PathBuf> = match std::fs::read_to_string(&cmd_path) {
        Ok(text) => text
            .lines()
            .filter_map(|l| {
                let mut it = l.split_whitespace();
                it.position(|w| w == "-o")?;
                it.next().map(|f| dir.join(f))
            })
            .collect(),
        Err(_) => {
            let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| format!("{}: {e}", dir.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "h5"))
                .collect();
            v.sort();
            v
        }
    };
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for f in files {
        match summary_row(&f) {
            Ok(r) => rows.push(r),
            Err(e) => missing.push(e),
        }
    }
    let summary = write_summary(dir, &rows)?;
    Ok((summary, rows, missing))
}

/// Arguments of `levee sweep`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SweepArgs {
    // (the help as an attribute: rustdoc would read `[sweep]` as a link)
    #[arg(help = "Scene file with a [sweep] section (not needed with --collect).")]
    pub scene: Option<PathBuf>,
    /// Override a scene key (repeatable).
    #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
    /// Output directory of the members' files and summary.csv (default: the scene's name).
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// Threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write one scene file per member, commands.txt and a Slurm job-array script into
    /// DIR instead of running.
    #[arg(long, value_name = "DIR")]
    pub plan: Option<PathBuf>,
    /// Build DIR/summary.csv from the members' HDF5 files in DIR.
    #[arg(long, value_name = "DIR", conflicts_with = "plan")]
    pub collect: Option<PathBuf>,
    /// Command the plan's scripts use to call levee (default: this executable).
    #[arg(long)]
    pub levee: Option<String>,
}

fn print_rows(rows: &[SummaryRow]) {
    print_member_rows(rows);
    let points = point_estimates(rows);
    if points.is_empty() {
        return;
    }
    println!(
        "\n{:<10} {:>6} {:>6} {:>6} {:>9} {:>7} {:>10} {:>9}",
        "shape", "alpha", "mu_s", "grids", "finest", "order", "estimate", "error"
    );
    for p in &points {
        let e = &p.estimate;
        println!(
            "{:<10} {:>6} {:>6} {:>6} {:>9.4} {:>7} {:>10.4} {:>9.4}",
            p.shape,
            p.alpha,
            p.mu_s,
            p.grids.len(),
            e.finest,
            e.order.map_or("1 (ass.)".into(), |o| format!("{o:.2}")),
            e.value,
            e.error
        );
    }
}

fn print_member_rows(rows: &[SummaryRow]) {
    println!(
        "{:<44} {:>6} {:>6} {:>9} {:>9} {:>9}  status",
        "member", "mu_s", "alpha", "trapped", "inside", "outside"
    );
    let col = |r: &SummaryRow, name: &str| {
        DIAGNOSTICS
            .iter()
            .position(|(n, _, _)| *n == name)
            .map_or(f64::NAN, |i| r.last[i])
    };
    for r in rows {
        println!(
            "{:<44} {:>6} {:>6} {:>9.4} {:>9.4} {:>9.4}  {}",
            r.member,
            r.mu_s,
            r.alpha,
            col(r, "trapped_fraction"),
            col(r, "inside_crests"),
            col(r, "outside_crests"),
            r.status
        );
    }
}

/// `levee sweep`: run, plan or collect. Exit code 2 for bad input, 1 if a member failed, 130 /
/// 143 if SIGINT / SIGTERM stopped members (resumable: run the sweep again).
pub fn cli(a: SweepArgs) -> std::process::ExitCode {
    use std::process::ExitCode;
    if let Some(dir) = &a.collect {
        return match collect(dir) {
            Ok((summary, rows, missing)) => {
                print_rows(&rows);
                for m in &missing {
                    eprintln!("missing: {m}");
                }
                eprintln!("wrote {} ({} members)", summary.display(), rows.len());
                if missing.is_empty() {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(1)
                }
            }
            Err(e) => {
                eprintln!("levee sweep --collect: {e}");
                ExitCode::from(2)
            }
        };
    }
    let Some(path) = &a.scene else {
        eprintln!("levee sweep: give a scene file with a [sweep] section (or --collect DIR)");
        return ExitCode::from(2);
    };
    let scene = match Scene::from_file(path, &a.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("levee sweep: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(dir) = &a.plan {
        let levee = a.levee.clone().unwrap_or_else(|| {
            std::env::current_exe()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|_| "levee".into())
        });
        return match plan(&scene, dir, &levee) {
            Ok(files) => {
                eprintln!(
                    "wrote {} member scenes, {} and {} into {}",
                    files.len(),
                    COMMANDS_FILE,
                    SLURM_FILE,
                    dir.display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("levee sweep --plan: {e}");
                ExitCode::from(1)
            }
        };
    }
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from(&scene.name));
    // Ctrl-C / SIGTERM: the members in flight finish their step and write everything
    let stop = super::exit::Stop::on_signals();
    match run_sweep(&scene, &dir, a.threads, false, Some(stop.flag.clone())) {
        Ok(rep) => {
            print_rows(&rep.rows);
            eprintln!(
                "wrote {} ({} members, {} already done, {} run by another process, {} failed)",
                rep.summary.display(),
                rep.rows.len(),
                rep.skipped,
                rep.waited,
                rep.failed.len()
            );
            for (m, e) in &rep.failed {
                eprintln!("failed: {m}: {e}");
            }
            if rep.failed.is_empty() {
                ExitCode::SUCCESS
            } else if rep.interrupted {
                stop.exit_code()
            } else {
                super::exit::failed()
            }
        }
        Err(e) => {
            eprintln!("levee sweep: {e}");
            super::exit::failed()
        }
    }
}
