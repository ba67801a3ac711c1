//! Checkpoints and resume: nothing of a long run is lost when it is interrupted, killed or fails.
//!
//! While a run goes, its file keeps a checkpoint of the full solver state — the state, its
//! time, the next step size and the statistics so far — in the `/checkpoint` group, rewritten
//! in place at least every `output.checkpoint_steps` accepted steps or
//! `output.checkpoint_seconds` of wall time, and once more when the run ends however it ends
//! (completed, failed, interrupted). Every output row is flushed as it is written, so a run
//! killed even with SIGKILL leaves every row so far plus a checkpoint at most N steps or M
//! seconds old.
//!
//! [`super::solve::resume`] (`levee resume FILE.h5`) continues such a run to its end time
//! (with `--t-end T`, a complete run too, to the later end time T): it reads the scene
//! stored in the file, restarts the integrator from the latest checkpoint (BDF restarts at
//! order 1 with the checkpointed step size) and appends the remaining output times to the
//! same file. Rows written after the checkpoint by the run that was killed are kept; the
//! resumed run only adds output times after the last row. The statistics in `/solver` and in
//! later checkpoints are cumulative over every segment of the run (a run and its resumes).

use super::setup::{RunError, Setup};
use crate::model::UniformModel;
use crate::output::{CheckpointRecord, OutputError, RunFile, RunWriter};
use crate::scene::Scene;
use levee_solvers::Statistics;
use std::path::Path;
use std::time::Instant;

/// Where a resumed run starts.
#[derive(Debug, Clone)]
pub struct ResumePoint {
    /// Time of the checkpoint.
    pub t: f64,
    /// Whole-domain state, interleaved `(h_u, h_l)` per cell.
    pub y: Vec<f64>,
    /// The solver's own state where it is not the uniform grid's (the moving mesh).
    pub model_y: Option<Vec<f64>>,
    /// Step size to start with (the checkpoint's next step), if known.
    pub h: Option<f64>,
    /// Statistics of the segments before this one.
    pub baseline: Statistics,
    /// Time of the last complete output row of the file.
    pub last_row_t: Option<f64>,
    /// `(t, max_h_l)` of the rows already in the file, so that the stages are detected over
    /// the whole run, not only the resumed part.
    pub max_h_l: Vec<(f64, f64)>,
}

/// `a + b` for every counter and timer of [`Statistics`].
pub fn add_stats(a: &Statistics, b: &Statistics) -> Statistics {
    let mut s = *b;
    s.steps += a.steps;
    s.error_test_failures += a.error_test_failures;
    s.newton_iterations += a.newton_iterations;
    s.newton_failures += a.newton_failures;
    s.lu_factorisations += a.lu_factorisations;
    s.jacobian_evaluations += a.jacobian_evaluations;
    s.rhs_evaluations += a.rhs_evaluations;
    s.inner_newton_solves += a.inner_newton_solves;
    s.wall_seconds += a.wall_seconds;
    s.output_seconds += a.output_seconds;
    s.rhs_seconds += a.rhs_seconds;
    s.jacobian_seconds += a.jacobian_seconds;
    s.lu_seconds += a.lu_seconds;
    s.solve_seconds += a.solve_seconds;
    s
}

/// The statistics as checkpoint attributes (counts are exact in f64 below 2^53).
pub fn stats_attrs(s: &Statistics) -> Vec<(&'static str, f64)> {
    let mut v: Vec<(&'static str, f64)> = s
        .named_counts()
        .iter()
        .map(|&(n, c)| (n, c as f64))
        .collect();
    v.push(("wall_seconds", s.wall_seconds));
    v.push(("output_seconds", s.output_seconds));
    v
}

/// Statistics back from checkpoint attributes (missing ones are 0).
pub fn stats_from_attrs(cp: &CheckpointRecord) -> Statistics {
    let get = |n: &str| cp.attr(n).unwrap_or(0.0);
    let count = |n: &str| get(n).max(0.0) as u64;
    Statistics {
        steps: count("steps"),
        error_test_failures: count("error_test_failures"),
        newton_iterations: count("newton_iterations"),
        newton_failures: count("newton_failures"),
        lu_factorisations: count("lu_factorisations"),
        jacobian_evaluations: count("jacobian_evaluations"),
        rhs_evaluations: count("rhs_evaluations"),
        inner_newton_solves: count("inner_newton_solves"),
        wall_seconds: get("wall_seconds"),
        output_seconds: get("output_seconds"),
        ..Statistics::default()
    }
}

/// Decides when to checkpoint, and writes checkpoints (used by the run's file observer).
#[derive(Debug)]
pub struct Checkpointer {
    every_steps: u64,
    every_seconds: f64,
    last_steps: u64,
    last_time: Instant,
    /// Statistics of earlier segments (resume), added to this segment's.
    pub baseline: Statistics,
    /// Checkpoints written by this segment.
    pub written: u64,
}

impl Checkpointer {
    /// From the scene's `output.checkpoint_steps` / `output.checkpoint_seconds`.
    pub fn new(scene: &Scene, baseline: Statistics) -> Self {
        Checkpointer {
            every_steps: scene.output.checkpoint_steps as u64,
            every_seconds: scene.output.checkpoint_seconds,
            last_steps: 0,
            last_time: Instant::now(),
            baseline,
            written: 0,
        }
    }

    /// Whether a checkpoint is due after `steps` accepted steps of this segment.
    pub fn due(&self, steps: u64) -> bool {
        (self.every_steps > 0 && steps >= self.last_steps + self.every_steps)
            || self.last_time.elapsed().as_secs_f64() >= self.every_seconds
    }

    /// Write a checkpoint of the model state `y` (half-domain when mirrored) at `t`, with
    /// next step size `h` and this segment's statistics `stats`.
    pub fn write(
        &mut self,
        writer: &mut RunWriter,
        setup: &Setup,
        t: f64,
        h: f64,
        y: &[f64],
        stats: &Statistics,
    ) -> Result<(), OutputError> {
        let total = add_stats(&self.baseline, stats);
        let (h_u, h_l) = UniformModel::unpack(&setup.expand(y));
        let mut attrs = stats_attrs(&total);
        attrs.push(("rows", writer.rows() as f64));
        self.last_steps = stats.steps;
        self.last_time = Instant::now();
        writer.write_checkpoint(t, h, &h_u, &h_l, setup.own_state(y), &attrs)?;
        self.written += 1;
        Ok(())
    }
}

/// The state a resumed run restarts from: the checkpoint's own solver state (moving mesh), or
/// the model's part (half-domain when mirrored) of the whole-domain state.
pub fn restart_state(setup: &Setup, point: &ResumePoint) -> Result<Vec<f64>, RunError> {
    let y = match &point.model_y {
        Some(y) => y.clone(),
        None => setup.uniform_part(&point.y),
    };
    let n = setup.system().len();
    if y.len() != n {
        return Err(RunError::Input(format!(
            "the checkpoint's solver state has {} values, the scene's system {n}",
            y.len()
        )));
    }
    Ok(y)
}

/// Read what a resume needs from a run file: its scene (with `t_end` replaced by `t_end`
/// if given) and where to restart.
///
/// Refuses a file whose run is complete unless a later `t_end` is given, one without a
/// checkpoint or final state, one whose state does not match its scene's grid, and a
/// `t_end` not after the time the run reached.
pub fn load(path: &Path, t_end: Option<f64>) -> Result<(Scene, ResumePoint), RunError> {
    let input = |e: OutputError| RunError::Input(e.to_string());
    let run = RunFile::open(path).map_err(input)?;
    if run.status == "complete" && t_end.is_none() {
        return Err(RunError::Input(format!(
            "{}: the run is already complete (t_end reached); nothing to resume (extend it \
             to a later end time with `levee resume {} --t-end T`)",
            path.display(),
            path.display()
        )));
    }
    if let Some(t) = t_end.filter(|t| !t.is_finite()) {
        return Err(RunError::Input(format!(
            "--t-end = {t}: must be a finite number > the time the run reached"
        )));
    }
    let parse = |overrides: &[String]| {
        Scene::from_stored(&run.scene_toml, overrides).map_err(|e| {
            RunError::Input(format!(
                "{}: the scene stored in the file{} is not valid: {e}",
                path.display(),
                if overrides.is_empty() {
                    ""
                } else {
                    " with the new --t-end"
                }
            ))
        })
    };
    let scene = parse(&[])?;
    let cp = CheckpointRecord::read(path).map_err(input)?;
    let moving = scene.mesh() == crate::scene::MeshKind::Moving;
    if moving && cp.as_ref().is_none_or(|c| c.model_state.is_none()) {
        // The output grid's state is a remap: the mesh and its cell contents are not in it.
        return Err(RunError::Input(format!(
            "{}: a run with domain.mesh = \"moving\" resumes from the mesh state of its \
             checkpoint, and this file has none (no checkpoint was written, or an older levee \
             wrote it); rerun the scene",
            path.display()
        )));
    }
    let last_row_t = run.times.last().copied();
    let max_h_l: Vec<(f64, f64)> = run
        .diagnostics
        .iter()
        .find(|(n, _)| n == "max_h_l")
        .map(|(_, v)| run.times.iter().copied().zip(v.iter().copied()).collect())
        .unwrap_or_default();
    let point = match cp {
        Some(cp) => ResumePoint {
            t: cp.t,
            y: UniformModel::pack(&cp.h_u, &cp.h_l),
            model_y: cp.model_state.clone(),
            h: (cp.h.is_finite() && cp.h > 0.0).then_some(cp.h),
            baseline: stats_from_attrs(&cp),
            last_row_t,
            max_h_l,
        },
        None => match (run.final_t, run.final_h_u, run.final_h_l) {
            // A file without a checkpoint (written before the first one was due): restart
            // from its latest output.
            (Some(t), Some(h_u), Some(h_l)) => ResumePoint {
                t,
                y: UniformModel::pack(&h_u, &h_l),
                model_y: None,
                h: None,
                baseline: Statistics::default(),
                last_row_t,
                max_h_l,
            },
            _ => {
                return Err(RunError::Input(format!(
                    "{}: the file holds neither a checkpoint nor a final state to resume from",
                    path.display()
                )))
            }
        },
    };
    if point.y.len() != 2 * scene.cells() {
        return Err(RunError::Input(format!(
            "{}: the checkpoint has {} cells but the scene's grid has {}",
            path.display(),
            point.y.len() / 2,
            scene.cells()
        )));
    }
    let own = point.model_y.as_deref().unwrap_or(&point.y);
    if point.y.iter().chain(own).any(|v| !v.is_finite()) {
        return Err(RunError::Input(format!(
            "{}: the checkpointed state (t = {}) is not finite; the run cannot be resumed",
            path.display(),
            point.t
        )));
    }
    let reached = point.last_row_t.unwrap_or(point.t).max(point.t);
    let scene = match t_end {
        None => scene,
        Some(t) if !(t > reached) => {
            return Err(RunError::Input(format!(
                "--t-end = {t}: must be a finite number > the time the run reached, t = {reached}"
            )))
        }
        // `{:?}` writes every finite f64 as a TOML float (1e20, not a 21-digit integer).
        Some(t) => parse(&[format!("t_end={t:?}")])?,
    };
    if !(point.t < scene.t_end) {
        return Err(RunError::Input(format!(
            "{}: the checkpoint is at t = {} >= t_end = {}; nothing to resume",
            path.display(),
            point.t,
            scene.t_end
        )));
    }
    Ok((scene, point))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_survive_attributes_and_add() {
        let s = Statistics {
            steps: 12,
            error_test_failures: 3,
            newton_iterations: 40,
            newton_failures: 1,
            lu_factorisations: 13,
            jacobian_evaluations: 14,
            rhs_evaluations: 99,
            wall_seconds: 1.5,
            output_seconds: 0.25,
            ..Statistics::default()
        };
        let cp = CheckpointRecord {
            t: 1.0,
            h: 0.1,
            h_u: vec![],
            h_l: vec![],
            model_state: None,
            attrs: stats_attrs(&s)
                .into_iter()
                .map(|(n, v)| (n.to_string(), v))
                .collect(),
        };
        assert_eq!(stats_from_attrs(&cp), s);
        let twice = add_stats(&s, &s);
        assert_eq!(twice.steps, 24);
        assert_eq!(twice.rhs_evaluations, 198);
        assert_eq!(twice.wall_seconds, 3.0);
    }

    #[test]
    fn checkpoints_are_due_by_steps_or_seconds() {
        let mut scene = Scene::default();
        scene.output.checkpoint_steps = 10;
        scene.output.checkpoint_seconds = 1e9;
        let c = Checkpointer::new(&scene, Statistics::default());
        assert!(!c.due(9));
        assert!(c.due(10));
        scene.output.checkpoint_steps = 0;
        let c = Checkpointer::new(&scene, Statistics::default());
        assert!(!c.due(1_000_000));
        scene.output.checkpoint_seconds = 1e-9;
        let c = Checkpointer::new(&scene, Statistics::default());
        std::thread::sleep(std::time::Duration::from_millis(1));
        assert!(c.due(1));
    }
}
