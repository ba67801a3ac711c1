//! A run: scene → model → integrator → HDF5 file, and the summary the CLI prints.

use crate::diagnostics::{Diagnostics, DIAGNOSTICS};
use crate::grid::Grid;
use crate::initial::{initial_state, InitialState};
use crate::model::TwoLayerModel;
use crate::output::{DiagnosticSpec, OutputError, RunFileSpec, RunWriter};
use crate::physics::flux::FluxParams;
use crate::physics::rheology::YieldFunction;
use crate::scene::{Method, Scene};
use levee_solvers::{
    Bdf, BdfSettings, Integrator, Observer, Outcome, Problem, Rk4, Statistics, Status,
};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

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
            "  mass change: liquid {du:+.3e}, grains {dl:+.3e} (relative)\n  trapped fraction {:.4}; max h_l {:.5}; min h_u {:.3e}; min h_l {:.3e}\n",
            self.last.trapped_fraction, self.last.max_h_l, self.last.min_h_u, self.last.min_h_l
        );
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

/// A run that could not start or could not write its file.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is unusable (exit code 2).
    #[error("{0}")]
    Input(String),
    /// Writing the output failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The pieces of a run built from a scene, before integration.
pub struct Setup {
    pub model: TwoLayerModel,
    pub initial: InitialState,
}

impl Setup {
    /// Grid, model and initial state of a scene.
    pub fn new(scene: &Scene) -> Result<Setup, RunError> {
        scene
            .validate()
            .map_err(|e| RunError::Input(e.to_string()))?;
        let grid = Grid::new(scene.domain.half_width, scene.cells());
        let initial = initial_state(scene, &grid).map_err(RunError::Input)?;
        let flux = FluxParams {
            yield_fn: YieldFunction {
                mu_s: scene.physics.mu_s,
                delta: scene.regularisation.delta,
            },
            alpha: scene.physics.alpha,
            dx: grid.dx,
        };
        Ok(Setup {
            model: TwoLayerModel::new(grid, flux),
            initial,
        })
    }

    /// Initial state vector.
    pub fn y0(&self) -> Vec<f64> {
        TwoLayerModel::pack(&self.initial.h_u, &self.initial.h_l)
    }

    /// Diagnostics of a state vector.
    pub fn diagnostics(&self, scene: &Scene, y: &[f64]) -> Diagnostics {
        let (h_u, h_l) = TwoLayerModel::unpack(y);
        Diagnostics::compute(
            &self.model.grid,
            &h_u,
            &h_l,
            scene.deposit.centre,
            scene.regularisation.film,
            self.initial.deposit_volume,
        )
    }
}

/// The integrator a scene asks for.
pub fn integrator(scene: &Scene, dx: f64) -> Box<dyn Integrator> {
    let s = &scene.solver;
    match s.method {
        Method::Bdf => Box::new(Bdf::new(BdfSettings {
            rtol: s.rtol,
            atol: s.atol,
            max_steps: s.max_steps as u64,
            ..BdfSettings::default()
        })),
        Method::Rk4 => {
            let mut rk = Rk4::new(s.rk4_factor * dx * dx / scene.physics.alpha);
            rk.max_steps = s.max_steps as u64;
            Box::new(rk)
        }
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
}

impl FileObserver<'_> {
    fn write(&mut self, t: f64, y: &[f64]) -> Result<(), OutputError> {
        let (h_u, h_l) = TwoLayerModel::unpack(y);
        let d = self.setup.diagnostics(self.scene, y);
        self.writer.append(t, &h_u, &h_l, &d.values())?;
        self.writer.write_final_state(t, &h_u, &h_l)?;
        self.last = d;
        Ok(())
    }
}

impl Observer for FileObserver<'_> {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        self.write(t, y).map_err(|e| e.to_string())
    }

    fn step(&mut self, t: f64, h: f64, _y: &[f64], stats: &Statistics) -> ControlFlow<()> {
        if let Some(bar) = &self.bar {
            let (lo, hi) = self.log_span;
            let frac = ((t.max(1e-300).log10() - lo) / (hi - lo)).clamp(0.0, 1.0);
            bar.set_position((frac * 1000.0) as u64);
            if stats.steps % 20 == 0 {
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
    match status {
        Status::Completed => "complete".into(),
        Status::Interrupted(_) => format!("interrupted: {status}"),
        other => format!("failed: {other}"),
    }
}

/// Run a scene to its end time (or until it fails or is interrupted), writing its file.
pub fn run_scene(scene: &Scene, opts: &RunOptions) -> Result<RunSummary, RunError> {
    let setup = Setup::new(scene)?;
    let path = opts.output.clone().unwrap_or_else(|| scene.output_file());
    let names: Vec<DiagnosticSpec> = DIAGNOSTICS
        .iter()
        .map(|(n, u, l)| DiagnosticSpec {
            name: n.to_string(),
            units: u.to_string(),
            long_name: l.to_string(),
        })
        .collect();
    let scene_toml = scene.to_toml();
    let mut writer = RunWriter::create(&RunFileSpec {
        path: &path,
        force: opts.force,
        scene_toml: &scene_toml,
        x: &setup.model.grid.x,
        dx: setup.model.grid.dx,
        trajectory: scene.output.trajectory,
        diagnostics: &names,
    })?;
    let y0 = setup.y0();
    let initial = setup.diagnostics(scene, &y0);
    let times = scene.output_times();
    let integ = integrator(scene, setup.model.grid.dx);
    writer.set_solver_attr_str("method", integ.name())?;
    writer.set_solver_attr_f64("rtol", scene.solver.rtol)?;
    writer.set_solver_attr_f64("atol", scene.solver.atol)?;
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
    };
    obs.write(0.0, &y0)?;
    let clock = Instant::now();
    let outcome: Outcome = integ.integrate(
        &Problem {
            system: &setup.model,
            y0: &y0,
            t0: 0.0,
            t_end: scene.t_end,
            output_times: &times,
        },
        &mut obs,
    );
    if let Some(bar) = &obs.bar {
        bar.finish_and_clear();
    }
    let last = obs.last;
    let _ = clock;
    // the latest full state, whatever happened
    let (h_u, h_l) = TwoLayerModel::unpack(&outcome.y);
    writer.write_final_state(outcome.t, &h_u, &h_l)?;
    let stats = outcome.stats;
    for (name, v) in stats.named_counts() {
        writer.set_solver_attr_u64(name, v)?;
    }
    writer.set_solver_attr_f64("wall_seconds", stats.wall_seconds)?;
    writer.set_solver_attr_f64("output_seconds", stats.output_seconds)?;
    writer.set_solver_attr_str("status", outcome.status.tag())?;
    if let Some(info) = outcome.status.info() {
        writer.set_solver_attr_f64("stop_t", info.t)?;
        writer.set_solver_attr_f64("stop_h", info.h)?;
        writer.set_solver_attr_u64("stop_order", info.order as u64)?;
    }
    writer.set_status(&status_text(&outcome.status))?;
    Ok(RunSummary {
        path: path.clone(),
        status: outcome.status,
        stats,
        method: integ.name(),
        t_reached: outcome.t,
        initial,
        last,
        outputs_written: writer.rows(),
        deposit_volume: setup.initial.deposit_volume,
    })
}

/// Run a scene in memory (no file), returning the outcome and the states at the output times
/// (tests, convergence studies).
pub fn solve_in_memory(
    scene: &Scene,
) -> Result<(Setup, Outcome, levee_solvers::Recorder), RunError> {
    let setup = Setup::new(scene)?;
    let y0 = setup.y0();
    let times = scene.output_times();
    let integ = integrator(scene, setup.model.grid.dx);
    let mut rec = levee_solvers::Recorder::default();
    let outcome = integ.integrate(
        &Problem {
            system: &setup.model,
            y0: &y0,
            t0: 0.0,
            t_end: scene.t_end,
            output_times: &times,
        },
        &mut rec,
    );
    Ok((setup, outcome, rec))
}

/// Path helper for messages.
pub fn display(p: &Path) -> String {
    p.display().to_string()
}
