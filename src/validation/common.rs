//! What the validation cases share: the default scene with overrides, solving a setup with
//! wall-time accounting, and grid-comparison helpers (L1 distances, restriction, orders).

use super::cases::{Case, MeshChoice};
use crate::model::UniformModel;
use crate::run::{Expand, Setup};
use crate::scene::{MeshKind, Scene, DEFAULT_SCENE_TOML};
use levee_solvers::{Integrator, Observer, Outcome, Problem, Statistics};
use std::ops::ControlFlow;
use std::time::Instant;

/// The default scene with `set` overrides (`section.key=value`), on the paper's uniform grid
/// and the whole domain unless `set` asks otherwise: the cases measure the paper's
/// whole-domain discretisation (the symmetry case needs it), and their solves hold the
/// model's own states, which are those of the whole uniform grid only then. The same cases
/// on the default mesh take their scenes from [`scene_on`].
pub fn scene_with(set: &[String]) -> Result<Scene, String> {
    let mut all = vec![
        "domain.mirror=false".to_string(),
        "domain.mesh=\"uniform\"".to_string(),
    ];
    all.extend_from_slice(set);
    Scene::from_toml_str(DEFAULT_SCENE_TOML, &all).map_err(|e| e.to_string())
}

/// The default scene with `set` overrides on the mesh `mesh`: [`scene_with`] on the uniform
/// grid; on the default mesh the scene's own `domain.mesh` and `domain.mirror` (`"auto"`)
/// unless `set` asks otherwise, and an error if that is not the moving mesh (only the planar
/// BDF cases run on it: the axisymmetric model and RK4 run on the uniform grid).
pub fn scene_on(mesh: MeshChoice, set: &[String]) -> Result<Scene, String> {
    match mesh {
        MeshChoice::Uniform => scene_with(set),
        MeshChoice::Default => {
            let scene = Scene::from_toml_str(DEFAULT_SCENE_TOML, set).map_err(|e| e.to_string())?;
            if scene.mesh() != MeshKind::Moving {
                return Err(format!(
                    "`{}` does not run on the moving mesh (domain.mesh = \"auto\" gives the \
                     uniform grid here)",
                    set.join(" ")
                ));
            }
            Ok(scene)
        }
    }
}

/// A finished in-memory solve: the states at the requested times.
pub struct Solved {
    pub outcome: Outcome,
    pub times: Vec<f64>,
    pub states: Vec<Vec<f64>>,
    /// Wall seconds of the whole `integrate` call.
    pub wall: f64,
    /// Time at which the state left `|y| < 1e3` (or became non-finite): a blown-up solve.
    pub diverged_at: Option<f64>,
    /// The wall-time limit stopped the solve.
    pub timed_out: bool,
    /// How many timed runs this is the best of (1 for a single solve).
    pub repeats: usize,
}

impl Solved {
    pub fn stats(&self) -> &Statistics {
        &self.outcome.stats
    }
    /// The recorded state at time `t` (exact match within 1e-9 relative).
    pub fn at(&self, t: f64) -> Option<&[f64]> {
        self.times
            .iter()
            .position(|&s| (s - t).abs() <= 1e-9 * t.abs().max(1e-300))
            .map(|k| self.states[k].as_slice())
    }
}

/// Records outputs and stops a solve once `limit` wall seconds have passed.
struct TimedRecorder {
    times: Vec<f64>,
    states: Vec<Vec<f64>>,
    start: Instant,
    limit: f64,
    diverged_at: Option<f64>,
    timed_out: bool,
}

impl Observer for TimedRecorder {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        self.times.push(t);
        self.states.push(y.to_vec());
        Ok(())
    }
    fn step(&mut self, t: f64, _h: f64, y: &[f64], s: &Statistics) -> ControlFlow<()> {
        if y.iter().any(|v| !(v.abs() < 1e3)) {
            self.diverged_at = Some(t);
            return ControlFlow::Break(());
        }
        if s.steps.is_multiple_of(64) && self.start.elapsed().as_secs_f64() > self.limit {
            self.timed_out = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

/// Integrate `setup`'s model from `y0` to the last of `times` with `integ`, recording the states
/// at `times` (sorted, > 0) as whole-domain states on the uniform grid ([`Setup::expand`]: the
/// model's own on the unmirrored uniform grid, the moving mesh's conservative remap, the
/// mirrored half unfolded), so that every case measures what a run file holds. `wall_limit`
/// seconds interrupts the solve (`Status::Interrupted`).
pub fn solve_setup(
    setup: &Setup,
    y0: &[f64],
    integ: &dyn Integrator,
    times: &[f64],
    wall_limit: f64,
) -> Solved {
    let t_end = *times.last().expect("at least one output time");
    let mut rec = TimedRecorder {
        times: vec![],
        states: vec![],
        start: Instant::now(),
        limit: wall_limit,
        diverged_at: None,
        timed_out: false,
    };
    let clock = Instant::now();
    let outcome = integ.integrate(
        &Problem {
            system: setup.system(),
            y0,
            t0: 0.0,
            t_end,
            output_times: times,
        },
        &mut Expand {
            setup,
            inner: &mut rec,
        },
    );
    let diverged_at = rec.diverged_at.or(match &outcome.status {
        levee_solvers::Status::NonFiniteState(i) => Some(i.t),
        _ => None,
    });
    Solved {
        outcome,
        times: rec.times,
        states: rec.states,
        wall: clock.elapsed().as_secs_f64(),
        diverged_at,
        timed_out: rec.timed_out,
        repeats: 1,
    }
}

/// Build the setup of `scene` and solve it with `integ`.
pub fn solve(
    scene: &Scene,
    integ: &dyn Integrator,
    times: &[f64],
    wall_limit: f64,
) -> Result<(Setup, Solved), String> {
    let setup = Setup::new(scene).map_err(|e| e.to_string())?;
    let y0 = setup.y0();
    let solved = solve_setup(&setup, &y0, integ, times, wall_limit);
    Ok((setup, solved))
}

/// L1 distance of two states (both layers), `Σ (|Δh_u| + |Δh_l|) Δx`.
pub fn l1_distance(a: &[f64], b: &[f64], dx: f64) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() * dx
}

/// Restrict a state on a grid of `kN` cells to `N` cells by averaging runs of `k` (exact for
/// cell averages when the coarse faces are every `k`-th fine face).
pub fn restrict(fine: &[f64], k: usize) -> Vec<f64> {
    let (u, l) = UniformModel::unpack(fine);
    let avg = |v: &[f64]| -> Vec<f64> {
        v.chunks(k)
            .map(|c| c.iter().sum::<f64>() / k as f64)
            .collect()
    };
    UniformModel::pack(&avg(&u), &avg(&l))
}

/// Observed order from differences on three successive grids (ratio 2).
pub fn observed_order(coarse_diff: f64, fine_diff: f64) -> f64 {
    (coarse_diff / fine_diff).log2()
}

/// Log-spaced times `lo … hi`, `per_decade` per decade, `hi` included.
pub fn log_times(lo: f64, hi: f64, per_decade: usize) -> Vec<f64> {
    let n = ((hi / lo).log10() * per_decade as f64).round() as usize;
    let mut v: Vec<f64> = (0..n)
        .map(|k| lo * 10f64.powf(k as f64 / per_decade as f64))
        .filter(|&t| t < hi * (1.0 - 1e-9))
        .collect();
    v.push(hi);
    v
}

/// A case's scene: the default scene with the case's and `extra` overrides, on the case's mesh
/// ([`scene_on`]).
pub fn scene_for(case: &Case, extra: &[String]) -> Result<Scene, String> {
    let mut set = case.set.clone();
    set.extend_from_slice(extra);
    scene_on(case.mesh, &set)
}

/// `Ok` if the solve reached its end time.
pub fn completed(name: &str, s: &Solved) -> Result<(), String> {
    if s.outcome.status.is_completed() {
        Ok(())
    } else {
        Err(format!("{name}: {}", s.outcome.status))
    }
}
