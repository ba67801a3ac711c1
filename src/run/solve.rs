//! The run loop: a scene solved into its HDF5 file (or in memory), resumed from a
//! checkpoint, and the summary the CLI prints.

use super::checkpoint::{self, ResumePoint};
use super::setup::{integrator_with_h0, Expand, RunError, Setup};
use crate::analysis::diagnostics::{edge_warning, Diagnostics, DIAGNOSTICS};
use crate::model::UniformModel;
use crate::output::{
    CheckpointRecord, DiagnosticSpec, H5Context, LockRecord, OutputError, OwnerLock, RunFile,
    RunFileSpec, RunWriter, WriteFailure, WriteFailureKind,
};
use crate::scene::Scene;
use levee_solvers::{Observer, Outcome, Problem, Statistics, Status, StopInfo};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Everything a run needs besides its scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output file; `None` uses the scene's.
    pub output: Option<PathBuf>,
    /// Overwrite an existing output file.
    pub force: bool,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Set to `true` (e.g. by a signal handler) to stop the run cleanly.
    pub interrupt: Option<Arc<AtomicBool>>,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    pub path: PathBuf,
    pub status: Status,
    pub stats: Statistics,
    pub method: &'static str,
    pub t_reached: f64,
    pub initial: Diagnostics,
    pub last: Diagnostics,
    pub outputs_written: usize,
    pub deposit_volume: f64,
    /// Warnings (also stored as the root attribute `warnings`), e.g. domain too small.
    pub warnings: Vec<String>,
    /// Stage transitions detected from `max h_l` at the output times.
    pub stages: crate::analysis::stages::Stages,
    /// Derived physical quantities (dimensional mode).
    pub physical: Option<crate::scene::dimensional::Derived>,
    /// The run's own error bar (`output.error_estimate`), see [`super::error_estimate`].
    pub error_estimate: Option<super::error_estimate::ErrorEstimate>,
    /// The owner that died holding the file (a killed run), whose lock this run took over.
    pub previous_owner: Option<LockRecord>,
}

impl RunSummary {
    /// Relative change of the liquid and granular volumes.
    pub fn mass_change(&self) -> (f64, f64) {
        (
            (self.last.mass_u - self.initial.mass_u) / self.initial.mass_u,
            (self.last.mass_l - self.initial.mass_l) / self.initial.mass_l,
        )
    }

    /// Human-readable report.
    pub fn report(&self) -> String {
        let (du, dl) = self.mass_change();
        let s = &self.stats;
        let mut out = String::new();
        out += &format!("{}: {}\n", self.path.display(), self.status);
        out += &format!(
            "  t reached {:.6e}; {} outputs written\n",
            self.t_reached, self.outputs_written
        );
        out += &format!(
            "  mass change: liquid {du:+.3e}, grains {dl:+.3e} (relative)\n  trapped fraction {:.4}{}; max h_l {:.5}; min h_u {:.3e}; min h_l {:.3e}\n",
            self.last.trapped_fraction,
            self.error_estimate
                .as_ref()
                .map_or(String::new(), |e| format!(" ({})", e.describe_last("trapped_fraction"))),
            self.last.max_h_l,
            self.last.min_h_u,
            self.last.min_h_l
        );
        out += &format!(
            "  inside crests {:.4}, outside {:.4}; x_c {:.4}, x_f {:.4}, yielded length {:.4}, liquid extent {:.4}\n  {}\n",
            self.last.inside_crests,
            self.last.outside_crests,
            self.last.x_c,
            self.last.x_f,
            self.last.yielded_length,
            self.last.liquid_extent,
            self.stages.describe()
        );
        if let Some(p) = &self.physical {
            out += &p.describe(f64::NAN, self.t_reached);
        }
        if let Some(e) = &self.error_estimate {
            if e.result.is_ok() {
                out += &format!("  inside crests ({})\n", e.describe_last("inside_crests"));
            }
            out += &e.report_line();
        }
        for w in &self.warnings {
            out += &format!("  warning: {w}\n");
        }
        if let Some(p) = &self.previous_owner {
            out += &format!("  took the file over from its owner that had died: {p}\n");
        }
        out += &format!(
            "  {}: {} steps, {} rejected, {} Newton iterations ({} failures), {} LU, {} Jacobians, {} RHS; {:.2} s solver + {:.2} s output\n",
            self.method,
            s.steps,
            s.error_test_failures,
            s.newton_iterations,
            s.newton_failures,
            s.lu_factorisations,
            s.jacobian_evaluations,
            s.rhs_evaluations,
            s.wall_seconds,
            s.output_seconds
        );
        out
    }
}

/// Streams outputs into the file, shows progress, and honours interrupts.
struct FileObserver<'a> {
    scene: &'a Scene,
    setup: &'a Setup,
    writer: &'a mut RunWriter,
    interrupt: Option<Arc<AtomicBool>>,
    bar: Option<indicatif::ProgressBar>,
    last: Diagnostics,
    log_span: (f64, f64),
    /// First "domain too small" warning: (t, message).
    edge: Option<(f64, String)>,
    /// First time a moving-mesh knot reached its wall guard: (t, message).
    guard: Option<(f64, String)>,
    /// `(t, max h_l)` at the output times, for the stage detection.
    max_h_l: Vec<(f64, f64)>,
    /// When and where the outputs were ill posed (density ratio `r > 1`).
    illposed: crate::analysis::illposed::IllPosedLog,
    /// Checkpoints of the full state.
    checkpoint: checkpoint::Checkpointer,
    /// The first write that failed (disk full, lost ownership), and the time it was for: the
    /// run stops there.
    failure: Option<(f64, WriteFailure)>,
}

impl FileObserver<'_> {
    /// Append a row from a model state.
    fn write(&mut self, t: f64, y: &[f64]) -> Result<(), OutputError> {
        let nodes = self.setup.mesh_nodes(y);
        let full = self.setup.expand(y);
        let (h_u, h_l) = UniformModel::unpack(&full);
        let d = self.setup.diagnostics(self.scene, &full);
        self.writer
            .append_with_mesh(t, &h_u, &h_l, nodes.as_deref(), &d.values())?;
        self.writer.write_final_state(t, &h_u, &h_l)?;
        if self.guard.is_none() {
            self.guard = self.setup.guard_warning(y).map(|w| (t, w));
        }
        if self.edge.is_none() {
            let p = self.setup.diagnostic_params(self.scene);
            self.edge = edge_warning(&h_u, &h_l, &p, self.setup.grid.geometry).map(|w| (t, w));
        }
        if d.illposed_length > 0.0 {
            let p = self.setup.diagnostic_params(self.scene);
            let r = self.scene.physics.density_ratio;
            let g = &self.setup.grid;
            self.illposed.observe(t, g, &h_u, &h_l, &p, r);
        }
        self.max_h_l.push((t, d.max_h_l));
        self.last = d;
        Ok(())
    }
}

impl Observer for FileObserver<'_> {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        self.write(t, y).map_err(|e| {
            let text = e.to_string();
            if let OutputError::Write(f) = e {
                self.failure.get_or_insert((t, f));
            }
            text
        })
    }

    fn step(&mut self, t: f64, h: f64, y: &[f64], stats: &Statistics) -> ControlFlow<()> {
        if self.checkpoint.due(stats.steps) {
            // A checkpoint that cannot be written stops the run: HDF5 keeps what it could not
            // flush, so every later write would fail too, and the last checkpoint and rows on
            // disk are what a resume needs.
            if let Err(e) = self
                .checkpoint
                .write(self.writer, self.setup, t, h, y, stats)
            {
                let f = match e {
                    OutputError::Write(f) => f,
                    other => WriteFailure {
                        path: self.writer.path().to_path_buf(),
                        kind: WriteFailureKind::Io(other.to_string()),
                    },
                };
                self.failure.get_or_insert((t, f));
                return ControlFlow::Break(());
            }
        }
        if let Some(bar) = &self.bar {
            let (lo, hi) = self.log_span;
            let frac = ((t.max(1e-300).log10() - lo) / (hi - lo)).clamp(0.0, 1.0);
            bar.set_position((frac * 1000.0) as u64);
            if stats.steps.is_multiple_of(20) {
                bar.set_message(format!(
                    "t = {t:.3e}  dt = {h:.2e}  steps {}  LU {}",
                    stats.steps, stats.lu_factorisations
                ));
            }
        }
        match &self.interrupt {
            Some(flag) if flag.load(Ordering::Relaxed) => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        }
    }
}

/// Status text stored in the file.
pub fn status_text(status: &Status) -> String {
    // `Display` already reads `complete`, `interrupted: <why>; reached t = …` or
    // `failed: <why>; reached t = …, last step size …, order …`.
    status.to_string()
}

/// Run a scene to its end time (or until it fails or is interrupted), writing its file.
///
/// The run owns its file from before it is created ([`RunWriter::create`]): while another
/// process owns it, the run is refused and the file left as it is, `force` or not.
pub fn run_scene(scene: &Scene, opts: &RunOptions) -> Result<RunSummary, RunError> {
    let path = opts.output.clone().unwrap_or_else(|| scene.output_file());
    run_in_file(scene, opts, &path, Start::New(None))
}

/// How a run starts on its file.
enum Start<'a> {
    /// A new file, owned through the lock if already taken ([`RunWriter::create_owned`]).
    New(Option<OwnerLock>),
    /// The continuation of the file's run from its checkpoint, appending to it.
    Resume(OwnerLock, &'a ResumePoint),
}

/// What [`continue_scene`] found or did.
#[derive(Debug)]
pub enum Continued {
    /// The file already holds this scene's complete run: nothing was done.
    AlreadyComplete(PathBuf),
    /// The scene was run, or its stopped run resumed.
    Ran(Box<RunSummary>),
}

/// `levee run --continue`, and every sweep member: bring the output file to a complete run of
/// `scene`, owning it throughout.
///
/// A file that holds this scene's complete run is left alone; one that holds a stopped run of
/// this scene (interrupted, failed, or killed with its lock free) is resumed from its
/// checkpoint, or rerun if it has none to resume from; where there is no file, the scene is
/// run. A file of another scene (or not a run file) is replaced only with `opts.force`. So a
/// requeued or re-submitted cluster task neither redoes finished work nor overwrites it.
pub fn continue_scene(scene: &Scene, opts: &RunOptions) -> Result<Continued, RunError> {
    let path = opts.output.clone().unwrap_or_else(|| scene.output_file());
    // The checks that need no lock first, so that a refusal creates nothing.
    Setup::new(scene)?;
    if path.is_dir() {
        return Err(RunError::Output(OutputError::invalid(
            &path,
            "output path is a directory, not a file",
        )));
    }
    let lock = OwnerLock::claim(&path)?;
    continue_owned(scene, opts, lock)
}

/// [`continue_scene`] with the ownership already taken (`lock` on the output file).
pub fn continue_owned(
    scene: &Scene,
    opts: &RunOptions,
    lock: OwnerLock,
) -> Result<Continued, RunError> {
    let path = lock.target().to_path_buf();
    let same_scene = |run: &RunFile| {
        Scene::from_stored(&run.scene_toml, &[]).is_ok_and(|stored| stored == *scene)
    };
    if let Ok(run) = RunFile::open(&path) {
        if same_scene(&run) {
            if run.status == "complete" {
                return Ok(Continued::AlreadyComplete(path));
            }
            let opts = RunOptions {
                output: Some(path.clone()),
                force: true,
                ..opts.clone()
            };
            let summary = match checkpoint::load(&path, None) {
                Ok((stored, point)) => {
                    run_in_file(&stored, &opts, &path, Start::Resume(lock, &point))?
                }
                // Nothing to resume from (killed before its first checkpoint, ...): this
                // scene's partial run is replaced by a whole one.
                Err(_) => run_in_file(scene, &opts, &path, Start::New(Some(lock)))?,
            };
            return Ok(Continued::Ran(Box::new(summary)));
        }
    }
    run_in_file(scene, opts, &path, Start::New(Some(lock))).map(|s| Continued::Ran(Box::new(s)))
}

/// A new run of `scene` into `path`, or the continuation of the file's run from `point`.
fn run_in_file(
    scene: &Scene,
    opts: &RunOptions,
    path: &Path,
    start: Start<'_>,
) -> Result<RunSummary, RunError> {
    let setup = Setup::new(scene)?;
    let path = path.to_path_buf();
    let names: Vec<DiagnosticSpec> = DIAGNOSTICS
        .iter()
        .map(|(n, u, l)| DiagnosticSpec {
            name: n.to_string(),
            units: u.to_string(),
            long_name: l.to_string(),
        })
        .collect();
    let scene_toml = scene.to_toml();
    let title = format!(
        "levee run of scene {}: viscous liquid over a deformable granular bed",
        scene.name
    );
    let spec = RunFileSpec {
        path: &path,
        force: opts.force,
        scene_toml: &scene_toml,
        title: &title,
        x: &setup.grid.x,
        geometry: setup.grid.geometry,
        dx: setup.grid.dx,
        trajectory: scene.output.trajectory,
        mesh_nodes: setup.discretisation.node_count(),
        diagnostics: &names,
    };
    let (opened, resume) = match start {
        Start::New(None) => (RunWriter::create(&spec), None),
        Start::New(Some(lock)) => (RunWriter::create_owned(&spec, lock), None),
        Start::Resume(lock, point) => (RunWriter::open_append_owned(&path, lock), Some(point)),
    };
    let mut writer = match opened {
        Ok(w) => w,
        // The file was created and removed again, or opened and not yet changed.
        Err(OutputError::Write(f)) => {
            let again = if resume.is_some() {
                format!("run `levee resume {}`", path.display())
            } else {
                "run the command again".to_string()
            };
            return Err(RunError::WriteFailed {
                message: format!(
                    "{} while starting to write {}; nothing was computed: {} and {again}",
                    f.what(),
                    path.display(),
                    f.remedy()
                ),
                failure: f,
            });
        }
        Err(e) => return Err(e.into()),
    };
    let previous_owner = writer.previous_owner().cloned();
    let y0 = setup.y0();
    let initial = setup.diagnostics(scene, &setup.expand(&y0));
    let mut times = scene.output_times();
    let t0 = resume.map_or(0.0, |r| r.t);
    let integ = integrator_with_h0(scene, setup.min_dx(), resume.and_then(|r| r.h));
    // The writes before the first step; a failure among them stops the run at t0.
    let started = (|| -> Result<Vec<f64>, OutputError> {
        let start = match resume {
            None => y0.clone(),
            Some(r) => {
                let after = r.last_row_t.unwrap_or(r.t).max(r.t);
                times.retain(|&t| t > after);
                let note = format!(
                    "resumed from the checkpoint at t = {:e} ({} steps so far) on {}",
                    r.t,
                    r.baseline.steps,
                    chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true)
                );
                writer.set_status("running")?;
                writer.set_root_attr_str("resumed", &note)?;
                // The scene as resumed (a new t_end with `resume --t-end`).
                writer.set_root_attr_str("scene", &scene_toml)?;
                checkpoint::restart_state(&setup, r)
                    .map_err(|e| OutputError::invalid(&path, e.to_string()))?
            }
        };
        writer.set_solver_attr_str("method", integ.name())?;
        writer.set_solver_attr_f64("rtol", scene.solver.rtol)?;
        writer.set_solver_attr_f64("atol", scene.solver.atol)?;
        Ok(start)
    })();
    let start = match started {
        Ok(start) => start,
        Err(OutputError::Write(f)) => return Err(fail_on_write(writer, f, t0, None)),
        Err(e) => return Err(e.into()),
    };
    let baseline = resume.map(|r| r.baseline).unwrap_or_default();
    let bar = opts.progress.then(|| {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] log t  {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar
    });
    let t_lo = times
        .first()
        .copied()
        .unwrap_or(scene.t_end)
        .min(scene.t_end);
    let mut obs = FileObserver {
        scene,
        setup: &setup,
        writer: &mut writer,
        interrupt: opts.interrupt.clone(),
        bar,
        last: initial,
        log_span: (t_lo.log10(), scene.t_end.log10().max(t_lo.log10() + 1e-12)),
        edge: None,
        guard: None,
        max_h_l: resume.map(|r| r.max_h_l.clone()).unwrap_or_default(),
        illposed: Default::default(),
        checkpoint: checkpoint::Checkpointer::new(scene, baseline),
        failure: None,
    };
    if resume.is_none() {
        match obs.write(0.0, &y0) {
            Ok(()) => {}
            Err(OutputError::Write(f)) => {
                drop(obs);
                return Err(fail_on_write(writer, f, 0.0, None));
            }
            Err(e) => return Err(e.into()),
        }
    }
    let outcome: Outcome = integ.integrate(
        &Problem {
            system: setup.system(),
            y0: &start,
            t0,
            t_end: scene.t_end,
            output_times: &times,
        },
        &mut obs,
    );
    if let Some(bar) = &obs.bar {
        bar.finish_and_clear();
    }
    if let Some((t, f)) = obs.failure.take() {
        drop(obs);
        return Err(fail_on_write(writer, f, t, outcome.status.info()));
    }
    let last = obs.last;
    let mut warnings: Vec<String> = [obs.edge.take(), obs.guard.take()]
        .into_iter()
        .flatten()
        .map(|(t, w)| format!("from t = {t:.4e}: {w}"))
        .collect();
    warnings.extend(obs.illposed.warning(scene.physics.density_ratio));
    let (ts, ms): (Vec<f64>, Vec<f64>) = obs.max_h_l.iter().copied().unzip();
    let stages = crate::analysis::stages::detect(&ts, &ms);
    let stats = checkpoint::add_stats(&baseline, &outcome.stats);
    let finished = (|| -> Result<(), OutputError> {
        // the latest full state, whatever happened
        let (h_u, h_l) = UniformModel::unpack(&setup.expand(&outcome.y));
        writer.write_final_state(outcome.t, &h_u, &h_l)?;
        // ... and a last checkpoint of it, with the step size and statistics reached
        let stop_h = outcome.status.info().map_or(f64::NAN, |i| i.h);
        let mut cp_attrs = checkpoint::stats_attrs(&stats);
        cp_attrs.push(("rows", writer.rows() as f64));
        writer.write_checkpoint(
            outcome.t,
            stop_h,
            &h_u,
            &h_l,
            setup.own_state(&outcome.y),
            &cp_attrs,
        )?;
        for (name, v) in stats.named_counts() {
            writer.set_solver_attr_u64(name, v)?;
        }
        writer.set_solver_attr_f64("wall_seconds", stats.wall_seconds)?;
        writer.set_solver_attr_f64("output_seconds", stats.output_seconds)?;
        writer.set_solver_attr_f64("rhs_seconds", stats.rhs_seconds)?;
        writer.set_solver_attr_f64("jacobian_seconds", stats.jacobian_seconds)?;
        writer.set_solver_attr_f64("lu_seconds", stats.lu_seconds)?;
        writer.set_solver_attr_f64("solve_seconds", stats.solve_seconds)?;
        writer.set_solver_attr_str("status", outcome.status.tag())?;
        if let Some(info) = outcome.status.info() {
            writer.set_solver_attr_f64("stop_t", info.t)?;
            writer.set_solver_attr_f64("stop_h", info.h)?;
            writer.set_solver_attr_u64("stop_order", info.order as u64)?;
        }
        writer.set_status(&status_text(&outcome.status))?;
        writer.set_root_attr_str("warnings", &warnings.join("\n"))?;
        for (name, t) in stages.named() {
            writer.set_solver_attr_f64(&format!("stage_{name}"), t)?;
        }
        Ok(())
    })();
    match finished {
        Ok(()) => {}
        Err(OutputError::Write(f)) => {
            return Err(fail_on_write(writer, f, outcome.t, outcome.status.info()))
        }
        Err(e) => return Err(e.into()),
    }
    let rows = writer.rows();
    // Closed, and still owned until `/physical` is written too.
    let _lock = writer.close();
    let physical = scene.physical.as_ref().map(|p| {
        let mut d = p.derive();
        d.deposit_height
            .get_or_insert(scene.deposit.height * d.length);
        d
    });
    if let Some(d) = &physical {
        d.write(&path)
            .ctx(&path, "cannot write /physical")
            .map_err(OutputError::into_write_failure)?;
    }
    let error_estimate = scene
        .output
        .error_estimate
        .then(|| {
            super::error_estimate::estimate_run(
                scene,
                &path,
                &outcome.status,
                opts.interrupt.clone(),
            )
        })
        .transpose()?;
    Ok(RunSummary {
        path: path.clone(),
        status: outcome.status,
        stats,
        method: integ.name(),
        t_reached: outcome.t,
        initial,
        last,
        outputs_written: rows,
        deposit_volume: setup.initial.deposit_volume,
        warnings,
        stages,
        physical,
        error_estimate,
        previous_owner,
    })
}

/// End a run whose write failed at time `t`: record `failed: …` in the file where it can still
/// take it (the lock file's reserve freed for that), close it, and say in one line what is
/// intact, read back from the file as it now is on disk, and how to go on.
fn fail_on_write(
    mut writer: RunWriter,
    failure: WriteFailure,
    t: f64,
    stop: Option<StopInfo>,
) -> RunError {
    let path = writer.path().to_path_buf();
    let resume = format!("levee resume {}", path.display());
    writer.release_reserve();
    let status = Status::OutputFailed {
        info: stop.unwrap_or(StopInfo {
            t,
            ..StopInfo::default()
        }),
        // `Status`'s text adds where the run stopped.
        reason: format!(
            "{}; {} and run `{resume}`",
            failure.what(),
            failure.remedy()
        ),
    };
    // Best effort: a disk that is still full may refuse these too.
    let _ = writer.set_solver_attr_str("status", status.tag());
    let _ = writer.set_status(&status_text(&status));
    let lock = writer.close();
    let intact = RunFile::open(&path).map(|run| {
        let outputs = match run.times.len() {
            1 => "1 output".to_string(),
            n => format!("{n} outputs"),
        };
        match CheckpointRecord::read(&path).ok().flatten() {
            Some(cp) => format!(
                "{outputs} and the checkpoint at t = {} are intact",
                short_time(cp.t)
            ),
            None => format!("{outputs} are intact; no checkpoint yet"),
        }
    });
    drop(lock);
    let (intact, next) = match intact {
        Ok(intact) => (intact, format!("run `{resume}`")),
        // HDF5 could not finish the file (a flush cut short), and cannot open it now.
        Err(_) => (
            "the file could not be completed and can no longer be read".to_string(),
            "run the scene again".to_string(),
        ),
    };
    RunError::WriteFailed {
        message: format!(
            "{} while writing {} at t = {} ({intact}); {} and {next}",
            failure.what(),
            path.display(),
            short_time(t),
            failure.remedy()
        ),
        failure,
    }
}

/// A time for a one-line message: three significant digits (`2.52`, `631`, `0.0123`).
fn short_time(t: f64) -> String {
    if t == 0.0 || !t.is_finite() {
        return format!("{t}");
    }
    let magnitude = t.abs().log10().floor();
    if !(-3.0..6.0).contains(&magnitude) {
        return format!("{t:.2e}");
    }
    let decimals = (2.0 - magnitude).max(0.0) as usize;
    format!("{t:.decimals$}")
}

/// Run a scene in memory (no file), returning the outcome and the states at the output times
/// (tests, convergence studies). States and `outcome.y` are whole-domain.
pub fn solve_in_memory(
    scene: &Scene,
) -> Result<(Setup, Outcome, levee_solvers::Recorder), RunError> {
    let setup = Setup::new(scene)?;
    let mut rec = levee_solvers::Recorder::default();
    let mut expand = Expand {
        setup: &setup,
        inner: &mut rec,
    };
    let mut outcome = setup.integrate(scene, &scene.output_times(), &mut expand);
    outcome.y = setup.expand(&outcome.y);
    Ok((setup, outcome, rec))
}

/// `levee resume FILE [--t-end T]`: continue an interrupted, killed or failed run to its end
/// time, or any run (a complete one too) to the later end time `t_end`, appending to the same
/// file; the file's `scene` attribute then records the new end time.
///
/// Takes the file's ownership before it reads anything, so a second resume (or a run) is
/// refused while one goes on, and a killed owner's lock is taken over.
pub fn resume(path: &Path, opts: &RunOptions, t_end: Option<f64>) -> Result<RunSummary, RunError> {
    if !path.is_file() {
        return Err(OutputError::NotFound {
            path: path.to_path_buf(),
        }
        .into());
    }
    let lock = OwnerLock::claim(path)?;
    let (scene, point) = checkpoint::load(path, t_end)?;
    let opts = RunOptions {
        output: Some(path.to_path_buf()),
        force: false,
        ..opts.clone()
    };
    run_in_file(&scene, &opts, path, Start::Resume(lock, &point))
}

/// One readable paragraph for a run that stopped before its end time: why, where, what it
/// cost, what is saved and how to go on.
pub fn stop_paragraph(summary: &RunSummary) -> String {
    let s = &summary.stats;
    let file = summary.path.display();
    let why = match &summary.status {
        levee_solvers::Status::Interrupted(_) => {
            "The run was interrupted (Ctrl-C, SIGTERM or a limit)".to_string()
        }
        other => format!("The run failed ({})", other.tag().replace('_', " ")),
    };
    format!(
        "{why}: {}. It had taken {} steps ({} rejected by the error test, {} Newton failures, \
         {} Newton iterations). The file {file} is closed and consistent: it holds all {} \
         outputs written so far and the latest full state at t = {:.6e} (/final and \
         /checkpoint); its `status` attribute says why it stopped and /solver holds the \
         statistics. Continue it to t_end with `levee resume {file}`.",
        {
            let text = summary.status.to_string();
            text.split_once(": ")
                .map_or(text.clone(), |(_, rest)| rest.to_string())
        },
        s.steps,
        s.error_test_failures,
        s.newton_failures,
        s.newton_iterations,
        summary.outputs_written,
        summary.t_reached,
    )
}
