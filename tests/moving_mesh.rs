//! The moving mesh against Huppert's (1982) similarity solution on a rigid bed, next to the
//! uniform grid of the same number of cells (half-domain, mirror at x = 0).

use levee::model::grid::Grid;
use levee::model::moving::{MeshLayout, MovingMeshModel};
use levee::model::physics::flux::{FluxParams, Limiter};
use levee::model::physics::rheology::YieldFunction;
use levee::model::UniformModel;
use levee::validation::huppert::Huppert;
use levee_solvers::{Bdf, BdfSettings, Integrator, OdeSystem, Problem, Recorder};
use rand::{Rng, SeedableRng};

const FILM: f64 = 1e-5;
const X: f64 = 4.0;
const T0: f64 = 1.0;
const T1: f64 = 10.0;

fn flux(dx: f64) -> FluxParams {
    FluxParams {
        // a yield slope far above any slope of the run: a rigid bed
        yield_fn: YieldFunction {
            mu_s: 100.0,
            delta: 1e-9,
        },
        alpha: 1.0,
        dx,
        limiter: Limiter::Minmod { theta: 1.0 },
        local_speed: Default::default(),
        density_ratio: 1.0,
    }
}

/// Exact cell averages of `h` on cells `[x_c, x_{c+1}]` (16-point midpoint rule).
fn averages(ex: &Huppert, nodes: &[f64], t: f64) -> Vec<f64> {
    nodes
        .windows(2)
        .map(|w| {
            (0..16)
                .map(|k| ex.h(w[0] + (k as f64 + 0.5) * (w[1] - w[0]) / 16.0, t))
                .sum::<f64>()
                / 16.0
        })
        .collect()
}

fn solve(system: &dyn OdeSystem, y0: &[f64]) -> (Vec<f64>, u64) {
    let bdf = Bdf::new(BdfSettings {
        rtol: 1e-8,
        atol: 1e-10,
        ..BdfSettings::default()
    });
    let mut rec = Recorder::default();
    let out = bdf.integrate(
        &Problem {
            system,
            y0,
            t0: T0,
            t_end: T1,
            output_times: &[],
        },
        &mut rec,
    );
    assert!(out.status.is_completed(), "{}", out.status);
    (out.y, out.stats.steps)
}

/// L1 error of `h_u − film` over the half volume, on cells with nodes `nodes`.
fn l1_error(ex: &Huppert, nodes: &[f64], h_u: &[f64]) -> f64 {
    let exact = averages(ex, nodes, T1);
    h_u.iter()
        .zip(&exact)
        .zip(nodes.windows(2))
        .map(|((h, e), w)| (h - FILM - e).abs() * (w[1] - w[0]))
        .sum::<f64>()
        / (0.5 * ex.volume)
}

/// `(uniform error, uniform steps, moving error, moving steps)` on `n` half-domain cells.
fn errors(n: usize) -> (f64, u64, f64, u64) {
    let ex = Huppert::new(1.0, 1.0);
    // uniform grid on [0, X]
    let grid = Grid::new(X, 2 * n).right_half();
    let nodes: Vec<f64> = (0..=n).map(|k| k as f64 * grid.dx).collect();
    let uni = UniformModel::new(grid.clone(), flux(grid.dx));
    let h0: Vec<f64> = averages(&ex, &nodes, T0).iter().map(|h| h + FILM).collect();
    let y0 = UniformModel::pack(&h0, &vec![1.0; n]);
    let (y, uni_steps) = solve(&uni, &y0);
    let (h_u, _) = UniformModel::unpack(&y);
    let uni_err = l1_error(&ex, &nodes, &h_u);
    // moving mesh on [0, X] with the scene defaults, the knot at the exact front at t0
    let d = levee::scene::Domain::default();
    let layout = MeshLayout {
        a: 0.0,
        b: X,
        cells: n,
        fronts: vec![ex.front(T0)],
        mirror_left: true,
        liquid_fraction: d.mesh_liquid_fraction,
        match_ratio: d.mesh_match,
        relax_time: d.mesh_relax,
        guard: 0.05 * X,
        relax_stretch: d.mesh_relax_stretch as u32,
    };
    let mm = MovingMeshModel::new(&layout, flux(grid.dx)).unwrap();
    let x0 = mm.initial_nodes().to_vec();
    let h0: Vec<f64> = averages(&ex, &x0, T0).iter().map(|h| h + FILM).collect();
    let y0 = mm.pack(&h0, &vec![1.0; n]);
    let (y, mov_steps) = solve(&mm, &y0);
    let (x, h_u, h_l) = mm.unpack(&y);
    // both layers conserved to round-off
    let mass = |x: &[f64], h: &[f64]| -> f64 {
        h.iter()
            .zip(x.windows(2))
            .map(|(h, w)| h * (w[1] - w[0]))
            .sum()
    };
    let (mu0, ml0) = (mass(&x0, &h0), 1.0 * X);
    assert!((mass(&x, &h_u) - mu0).abs() < 1e-13 * mu0);
    assert!((mass(&x, &h_l) - ml0).abs() < 1e-13 * ml0);
    assert!(h_u.iter().all(|&h| h > 0.0));
    (uni_err, uni_steps, l1_error(&ex, &x, &h_u), mov_steps)
}

#[test]
fn moving_mesh_is_no_less_accurate_than_the_uniform_grid_on_huppert() {
    for n in [50, 100] {
        let (ue, us, me, ms) = errors(n);
        eprintln!("N = {n}: uniform L1 {ue:.3e} ({us} steps), moving L1 {me:.3e} ({ms} steps)");
        assert!(me <= ue, "N = {n}: moving {me:e} > uniform {ue:e}");
    }
}

/// The moving mesh's analytic Jacobian against double-double central differences at states of
/// a real figure-2 run (mirrored and whole domain), where the yield switch, the limiter and the
/// knot are all active.
#[test]
fn moving_mesh_jacobian_at_states_of_a_run() {
    use levee::run::Setup;
    use levee::validation::jacobian::jacobian_dd_error;
    for mirror in [true, false] {
        let set: Vec<String> = [
            "domain.cells=200",
            "domain.mesh=moving",
            "t_end=2",
            "output.times=[0.5,2.0]",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain(std::iter::once(format!("domain.mirror={mirror}")))
        .collect();
        let scene = levee::scene::Scene::from_toml_str("", &set).unwrap();
        let setup = Setup::new(&scene).unwrap();
        let y0 = setup.y0();
        let mut rec = Recorder::default();
        let out = setup.integrate(&scene, &scene.output_times(), &mut rec);
        assert!(out.status.is_completed(), "{}", out.status);
        let m = setup.discretisation.moving().unwrap();
        let every = (rec.states.len() / 4).max(1);
        let states = rec.states.iter().step_by(every).chain(std::iter::once(&y0));
        for (k, y) in states.enumerate() {
            // break exact ties (flat film, mirror symmetry: minmod switching points)
            let mut rng = rand::rngs::StdRng::seed_from_u64(k as u64);
            let y: Vec<f64> = y
                .iter()
                .map(|v| v * (1.0 + 1e-9 * rng.random_range(-1.0..1.0)))
                .collect();
            let e = jacobian_dd_error(m, &y);
            let bound = jacobian_bound(m, &y);
            assert!(
                e <= bound,
                "mirror {mirror}, state {k}: double-double error {e:e} > {bound:e}"
            );
        }
    }
}

/// The same at density ratios 0.5 and 2 (the bed slope is a sixth face quantity, chained
/// through the layer's hand-written partials): states of short figure-2 runs.
#[test]
fn moving_mesh_jacobian_at_density_ratios() {
    use levee::run::Setup;
    use levee::validation::jacobian::jacobian_dd_error;
    for r in [0.5, 2.0] {
        let set: Vec<String> = [
            "domain.cells=200",
            "domain.mesh=moving",
            "t_end=0.5",
            "output.times=[0.1,0.5]",
            "domain.mirror=true",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain(std::iter::once(format!("physics.density_ratio={r}")))
        .collect();
        let scene = levee::scene::Scene::from_toml_str("", &set).unwrap();
        let setup = Setup::new(&scene).unwrap();
        let y0 = setup.y0();
        let mut rec = Recorder::default();
        let out = setup.integrate(&scene, &scene.output_times(), &mut rec);
        assert!(out.status.is_completed(), "r = {r}: {}", out.status);
        let m = setup.discretisation.moving().unwrap();
        let states = rec.states.iter().chain(std::iter::once(&y0));
        for (k, y) in states.enumerate() {
            let mut rng = rand::rngs::StdRng::seed_from_u64(k as u64);
            let y: Vec<f64> = y
                .iter()
                .map(|v| v * (1.0 + 1e-9 * rng.random_range(-1.0..1.0)))
                .collect();
            let e = jacobian_dd_error(m, &y);
            let bound = jacobian_bound(m, &y);
            eprintln!("r = {r}, state {k}: double-double error {e:.2e} (bound {bound:.1e})");
            assert!(
                e <= bound,
                "r = {r}, state {k}: double-double error {e:e} > {bound:e}"
            );
        }
    }
}

/// The bound of the double-double Jacobian check at `y`. The analytic entries are exact up to
/// the f64 evaluation of the node velocities: near its equidistributed position a node's
/// velocity is the small difference of two weighted widths, and the ALE entries are that
/// velocity times dw/dq. So the bound is the f64 round-off of the velocities (against
/// double-double), measured here, or 1e-9, whichever is larger.
fn jacobian_bound(m: &MovingMeshModel, y: &[f64]) -> f64 {
    use levee::model::GenericRhs;
    use levee::validation::double_double::DoubleDouble as Dd;
    let n = y.len();
    let mut f = vec![0.0; n];
    m.rhs_inplace(y, &mut f);
    let yd: Vec<Dd> = y.iter().map(|&v| Dd::from(v)).collect();
    let mut fd = yd.clone();
    m.rhs_generic(&yd, &mut fd);
    let round_off = (0..n / 3)
        .map(|c| 3 * c + 2)
        .map(|r| (f[r] - fd[r].to_f64()).abs() / f[r].abs().max(1e-300))
        .fold(0.0f64, f64::max);
    1e-9f64.max(2.0 * round_off)
}

/// A very runny liquid (α = 1e3) to t = 1e5: late steps of size ~1e3 make the Newton matrix's
/// entries ~1e12, whose factorisation's round-off moved the volumes by +9.6e-12 / −2.5e-12
/// before the linear solves kept the invariants exactly (measured with that switched off).
#[test]
fn volumes_are_kept_to_round_off_through_huge_steps() {
    let dir = std::env::temp_dir().join(format!("levee-alpha-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = run_to_file(
        &[
            "physics.alpha=1e3",
            "domain.cells=400",
            "domain.mesh=moving",
        ],
        &dir.join("alpha.h5"),
    );
    let (du, dl) = s.mass_change();
    assert!(du.abs() < 1e-13 && dl.abs() < 1e-13, "{du:e} {dl:e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A moving-mesh run file: the uniform-grid outputs as always, the node positions beside them
/// (`/trajectory/mesh_x(t, node)`), increasing in every row, with both ends on the walls, and
/// the liquid volume conserved through the remap.
#[test]
fn moving_mesh_run_file_holds_the_mesh() {
    let dir = std::env::temp_dir().join(format!("levee-moving-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("moving.h5");
    let s = run_to_file(
        &[
            "domain.cells=200",
            "domain.mesh=moving",
            "domain.mirror=true",
            "t_end=1",
        ],
        &path,
    );
    let (du, dl) = s.mass_change();
    assert!(du.abs() < 1e-12 && dl.abs() < 1e-12, "{du:e} {dl:e}");
    let f = hdf5::File::open(&path).unwrap();
    let mesh = f.dataset("trajectory/mesh_x").unwrap();
    let shape = mesh.shape();
    let h_u = f.dataset("trajectory/h_u").unwrap();
    assert_eq!(shape[0], h_u.shape()[0]);
    assert_eq!(shape[1], 101);
    let rows = mesh.read_2d::<f64>().unwrap();
    for row in rows.rows() {
        assert_eq!(row[0], 0.0);
        assert_eq!(row[shape[1] - 1], 10.0);
        assert!(row.windows(2).into_iter().all(|w| w[1] > w[0]));
    }
    // the front stays far from the walls: no guard warning
    assert!(
        !s.warnings.iter().any(|w| w.contains("wall guard")),
        "{:?}",
        s.warnings
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A front that reaches the moving mesh's wall guard (a rigid bed on a narrow domain) is
/// reported in the run's warnings, with the remedy.
#[test]
fn a_front_at_the_wall_guard_is_reported() {
    let path = std::env::temp_dir().join(format!("levee-guard-{}.h5", std::process::id()));
    let s = run_to_file(
        &[
            "domain.mesh=\"moving\"",
            "domain.mirror=true",
            "domain.half_width=1.5",
            "domain.dx=0.01",
            "physics.mu_s=5",
            "t_end=20",
            "output.times=[1.0]",
        ],
        &path,
    );
    let w = s.warnings.iter().find(|w| w.contains("wall guard"));
    assert!(
        w.is_some_and(|w| w.contains("domain.half_width")),
        "{:?}",
        s.warnings
    );
    let _ = std::fs::remove_file(&path);
}

/// The guard shrinks where the default (2 % of the domain) would put a front inside it: a wide
/// mirrored domain and a deposit near a wall both get a moving mesh.
#[test]
fn wide_domains_and_deposits_near_a_wall_get_a_moving_mesh() {
    for set in [
        vec!["domain.half_width=200", "domain.cells=4000"],
        vec!["deposit.centre=8.9", "domain.dx=0.02"],
    ] {
        let mut set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        set.push("domain.mesh=\"moving\"".into());
        let scene = levee::scene::Scene::from_toml_str("", &set).unwrap();
        let setup = levee::run::Setup::new(&scene).unwrap_or_else(|e| panic!("{set:?}: {e}"));
        assert!(setup.discretisation.moving().is_some(), "{set:?}");
    }
}

/// A front faster than the film zone's relaxation (a heavy deposit, few film cells) must not
/// overrun the node ahead of it: the knot slows while the cell ahead is squeezed, so every
/// cell keeps a width. Without that, this knot passed its neighbour at t = 0.0295 and the run
/// stopped (step size too small). The Jacobian is checked where the slowing acts.
#[test]
fn a_fast_front_does_not_tangle_the_mesh() {
    use levee::run::Setup;
    use levee::validation::jacobian::jacobian_dd_error;
    use levee_solvers::{Observer, Statistics};
    use std::ops::ControlFlow;

    /// The smallest width, over the accepted steps, of the cell ahead of the knot relative to
    /// its initial width, and the states where it is below half.
    struct Squeeze<'a> {
        model: &'a MovingMeshModel,
        knot: usize,
        least: f64,
        squeezed: Vec<Vec<f64>>,
    }
    impl Observer for Squeeze<'_> {
        fn output(&mut self, _t: f64, _y: &[f64]) -> Result<(), String> {
            Ok(())
        }
        fn step(&mut self, _t: f64, _h: f64, y: &[f64], _s: &Statistics) -> ControlFlow<()> {
            let (x, x0, k) = (self.model.nodes(y), self.model.initial_nodes(), self.knot);
            let ratio = (x[k + 1] - x[k]) / (x0[k + 1] - x0[k]);
            self.least = self.least.min(ratio);
            if ratio < 0.5 && self.squeezed.len() < 3 {
                self.squeezed.push(y.to_vec());
            }
            ControlFlow::Continue(())
        }
    }

    let set: Vec<String> = [
        "deposit.height=4",
        "deposit.half_width=2",
        "domain.dx=0.02",
        "domain.mesh=\"moving\"",
        "domain.mirror=true",
        "domain.mesh_liquid_fraction=0.7",
        "t_end=0.05",
        "output.times=[0.05]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let scene = levee::scene::Scene::from_toml_str("", &set).unwrap();
    let setup = Setup::new(&scene).unwrap();
    let m = setup.discretisation.moving().unwrap();
    let mut obs = Squeeze {
        model: m,
        knot: m.knots()[0],
        least: f64::INFINITY,
        squeezed: Vec::new(),
    };
    let out = setup.integrate(&scene, &scene.output_times(), &mut obs);
    assert!(out.status.is_completed(), "{}", out.status);
    // squeezed below half (the slowing acted), never below a fifth (it held)
    assert!(obs.least < 0.5 && obs.least > 0.2, "{}", obs.least);
    for (k, y) in obs.squeezed.iter().enumerate() {
        // break exact ties (flat film: minmod switching points), as above
        let mut rng = rand::rngs::StdRng::seed_from_u64(k as u64);
        let y: Vec<f64> = y
            .iter()
            .map(|v| v * (1.0 + 1e-9 * rng.random_range(-1.0..1.0)))
            .collect();
        let (e, bound) = (jacobian_dd_error(m, &y), jacobian_bound(m, &y));
        assert!(
            e <= bound,
            "state {k}: double-double error {e:e} > {bound:e}"
        );
    }
}

/// Runs the default scene with overrides `set` into `path`; asserts that it completed.
fn run_to_file(set: &[&str], path: &std::path::Path) -> levee::run::RunSummary {
    use levee::run::{run_scene, RunOptions};
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let scene = levee::scene::Scene::from_toml_str("", &set).unwrap();
    let s = run_scene(
        &scene,
        &RunOptions {
            output: Some(path.to_path_buf()),
            force: true,
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert!(s.status.is_completed(), "{}", s.status);
    s
}
