//! The analytic Jacobian against central finite differences of the same right-hand side, in
//! `f64` (Richardson ladder) and in double-double arithmetic (one tiny step, no truncation or
//! round-off to speak of).
#![allow(clippy::needless_range_loop)]

use levee::model::grid::Grid;
use levee::model::physics::flux::{FluxParams, Limiter, LocalSpeed};
use levee::model::physics::rheology::YieldFunction;
use levee::model::UniformModel;
use levee::validation::jacobian::{jacobian_dd_error, jacobian_fd_error};
use levee_solvers::OdeSystem;
use rand::{Rng, SeedableRng};

/// Both local speeds of the KT flux: every check runs on each.
const SPEEDS: [LocalSpeed; 2] = [LocalSpeed::PerLayer, LocalSpeed::Spectral];

/// The scenes' default limiter (`regularisation.limiter_theta = 1.5`).
const DEFAULT_LIMITER: Limiter = Limiter::Minmod { theta: 1.5 };

fn model(cells: usize, half_width: f64, mu_s: f64, alpha: f64, speed: LocalSpeed) -> UniformModel {
    model_delta(cells, half_width, mu_s, alpha, 1e-9, speed)
}

fn model_delta(
    cells: usize,
    half_width: f64,
    mu_s: f64,
    alpha: f64,
    delta: f64,
    local_speed: LocalSpeed,
) -> UniformModel {
    UniformModel::new(
        Grid::new(half_width, cells),
        FluxParams {
            yield_fn: YieldFunction { mu_s, delta },
            alpha,
            dx: 2.0 * half_width / cells as f64,
            limiter: DEFAULT_LIMITER,
            local_speed,
            density_ratio: 1.0,
        },
    )
}

fn fd_column(m: &UniformModel, y: &[f64], col: usize, h: f64) -> Vec<f64> {
    let n = m.len();
    let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
    yp[col] += h;
    ym[col] -= h;
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    m.rhs_inplace(&yp, &mut fp);
    m.rhs_inplace(&ym, &mut fm);
    fp.iter()
        .zip(&fm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

fn inf_norm(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |a, b| a.max(b.abs()))
}

/// Worst relative column error against finite differences, and the number of columns at a
/// switching point: the library's check (`levee::validation::jacobian::jacobian_fd_error`, also
/// reported by `levee validate`): per entry the best over a ladder of steps of
/// Richardson-extrapolated central differences, or one-sided ones at switching points.
/// Also asserts agreement to 1e-9 with double-double central differences.
fn check(m: &UniformModel, y: &[f64]) -> (f64, usize) {
    check_double_double(m, y);
    let (worst, kinked) = jacobian_fd_error(m, y);
    if worst > 1e-6 {
        eprintln!("worst relative error {worst:e} ({kinked} columns at switching points)");
    }
    (worst, kinked)
}

fn check_double_double(m: &UniformModel, y: &[f64]) {
    let e = jacobian_dd_error(m, y);
    assert!(e <= 1e-9, "double-double FD: worst relative error {e:e}");
}

/// Break exact ties (mirror symmetry makes neighbouring differences exactly zero, a minmod
/// switching point where the analytic Jacobian takes one branch of each tie): "away from
/// switching points".
fn untie(y: &mut [f64], seed: u64) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    for v in y.iter_mut() {
        *v *= 1.0 + 1e-7 * rng.random_range(-1.0..1.0);
    }
}

/// Pattern is a superset: entries outside it are exactly zero in finite differences.
fn check_pattern(m: &UniformModel, y: &[f64]) {
    let p = m.jacobian_pattern();
    for col in 0..m.len() {
        let f = fd_column(m, y, col, 1e-6);
        for (row, v) in f.iter().enumerate() {
            if *v != 0.0 {
                assert!(
                    p.position(row, col).is_some(),
                    "({row},{col}) = {v} outside pattern"
                );
            }
        }
    }
}

#[test]
fn random_states() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for (&(mu_s, alpha), speed) in [(0.25, 1.0), (0.0, 1.0), (0.4, 10.0), (0.1, 0.04)]
        .iter()
        .flat_map(|c| SPEEDS.map(|s| (c, s)))
    {
        let m = model(24, 1.0, mu_s, alpha, speed);
        for _ in 0..3 {
            let y: Vec<f64> = (0..m.len())
                .map(|i| {
                    if i % 2 == 0 {
                        rng.random_range(1e-5..1.0)
                    } else {
                        rng.random_range(0.5..1.5)
                    }
                })
                .collect();
            let (err, skipped) = check(&m, &y);
            assert!(
                err <= 1e-6,
                "mu_s={mu_s} alpha={alpha} {speed:?}: rel error {err:e}"
            );
            assert!(skipped <= m.len() / 10, "{skipped} kinked columns");
            check_pattern(&m, &y);
        }
    }
}

/// Liquid pond with levees whose slopes sit at μ_s ± ε, thin film outside: the regularised
/// yield transition, the limiter active at the crests and front, inactive in smooth parts.
#[test]
fn physical_levee_state() {
    for speed in SPEEDS {
        physical_levee_state_with(speed);
    }
}

/// `[h_u, h_l]` at `x` of a pond inside levees whose slopes are at μ_s ± 1e-5 (symmetric
/// about 0), with a film of a gentle ripple so that its cell differences are not minmod ties.
fn pond_in_levees(x: f64, mu_s: f64) -> [f64; 2] {
    let r = x.abs();
    let surface = if r < 2.0 { 1.0 + mu_s * (2.0 - r) } else { 1.0 };
    let bed = if r < 1.5 {
        0.8 + 0.1 * r
    } else if r < 2.3 {
        1.0 + (mu_s + 1e-5) * (2.3 - r)
    } else {
        1.0
    };
    let h_u = (surface - bed).max(0.0) + 1e-5 * (1.0 + 0.2 * (3.0 * x).sin());
    [h_u, bed]
}

fn physical_levee_state_with(speed: LocalSpeed) {
    let mu_s = 0.25;
    let m = model(80, 4.0, mu_s, 1.0, speed);
    let x = &m.grid.x;
    let mut y = Vec::new();
    for &xi in x {
        y.extend(pond_in_levees(xi, mu_s));
    }
    untie(&mut y, 11);
    // a sharp yield transition (δ = 1e-12, slope width 1e-6) that f64 differences cannot
    // resolve at slopes μ_s ± 1e-5: double-double ones can
    check_double_double(&model_delta(80, 4.0, mu_s, 1.0, 1e-12, speed), &y);
    // at θ = 1.5 the f64 ladder misses one film column by 8.8e-12 (its entries are 3.5e-6,
    // the matrix's O(1e2)): below f64 differences' reach, so double-double ones judge θ = 1.5
    // here and the f64 ladder every column at θ = 1
    check_double_double(&m, &y);
    let mut m = m;
    m.flux.limiter = Limiter::Minmod { theta: 1.0 };
    let (err, skipped) = check(&m, &y);
    assert!(
        err <= 1e-6,
        "{speed:?}: rel error {err:e} ({skipped} at switching points)"
    );
    assert!(skipped <= m.len() / 5, "{skipped} kinked columns");
    check_pattern(&m, &y);
}

/// Film-only state with a smooth bed bump: everything rigid, tiny fluxes.
#[test]
fn film_region() {
    for speed in SPEEDS {
        film_region_with(speed);
    }
}

fn film_region_with(speed: LocalSpeed) {
    let m = model(40, 2.0, 0.25, 1.0, speed);
    let y: Vec<f64> = m
        .grid
        .x
        .iter()
        .flat_map(|&x| [1e-5 * (1.0 + 0.1 * x.sin()), 1.0 + 0.05 * (-x * x).exp()])
        .collect();
    let mut y = y;
    untie(&mut y, 12);
    let (err, skipped) = check(&m, &y);
    assert!(err <= 1e-6, "{speed:?}: rel error {err:e}");
    assert!(skipped <= m.len() / 10);
}

/// Smooth state where minmod picks consistently (limiter inactive) — few kinks expected.
#[test]
fn smooth_state_has_no_kinks() {
    for speed in SPEEDS {
        smooth_state_with(speed);
    }
}

fn smooth_state_with(speed: LocalSpeed) {
    let m = model(30, 1.0, 0.25, 1.0, speed);
    let y: Vec<f64> = m
        .grid
        .x
        .iter()
        .flat_map(|&x| {
            [
                0.3 + 0.2 * (1.3 * x + 0.4).sin(),
                1.0 + 0.3 * (0.9 * x).cos(),
            ]
        })
        .collect();
    let mut y = y;
    untie(&mut y, 13);
    let (err, _) = check(&m, &y);
    assert!(err <= 1e-6, "{speed:?}: rel error {err:e}");
}

/// Mass of each layer is conserved by the discrete operator: Σ f = 0 to round-off.
#[test]
fn rhs_conserves_each_layer() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let m = model(50, 1.0, 0.25, 1.0, LocalSpeed::Spectral);
    let y: Vec<f64> = (0..m.len()).map(|_| rng.random_range(0.0..1.0)).collect();
    let mut f = vec![0.0; m.len()];
    m.rhs_inplace(&y, &mut f);
    let su: f64 = f.iter().step_by(2).sum();
    let sl: f64 = f.iter().skip(1).step_by(2).sum();
    let scale = inf_norm(f.iter().copied());
    assert!(su.abs() < 1e-12 * scale * 50.0 && sl.abs() < 1e-12 * scale * 50.0);
}

/// The axisymmetric model on `[0, R]`: annuli, area-weighted fluxes, the axis a zero-flux face.
fn radial_model(cells: usize, radius: f64, mu_s: f64, alpha: f64, delta: f64) -> UniformModel {
    UniformModel::new(
        Grid::radial(radius, cells),
        FluxParams {
            yield_fn: YieldFunction { mu_s, delta },
            alpha,
            dx: radius / cells as f64,
            limiter: DEFAULT_LIMITER,
            local_speed: LocalSpeed::PerLayer,
            density_ratio: 1.0,
        },
    )
}

#[test]
fn radial_random_states() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(17);
    for &(mu_s, alpha) in &[(0.25, 1.0), (0.0, 1.0), (0.4, 10.0)] {
        let m = radial_model(24, 1.0, mu_s, alpha, 1e-9);
        for _ in 0..3 {
            let y: Vec<f64> = (0..m.len())
                .map(|i| {
                    if i % 2 == 0 {
                        rng.random_range(1e-5..1.0)
                    } else {
                        rng.random_range(0.5..1.5)
                    }
                })
                .collect();
            let (err, skipped) = check(&m, &y);
            assert!(err <= 1e-6, "mu_s={mu_s} alpha={alpha}: rel error {err:e}");
            assert!(skipped <= m.len() / 10, "{skipped} kinked columns");
            check_pattern(&m, &y);
        }
    }
}

/// A pond inside a levee ring with slopes at μ_s ± ε, on annuli; the sharp δ = 1e-12
/// transition checked in double-double.
#[test]
fn radial_levee_state() {
    let mu_s = 0.25;
    let m = radial_model(40, 4.0, mu_s, 1.0, 1e-9);
    let mut y = Vec::new();
    for &r in &m.grid.x {
        y.extend(pond_in_levees(r, mu_s));
    }
    untie(&mut y, 21);
    check_double_double(&radial_model(40, 4.0, mu_s, 1.0, 1e-12), &y);
    let (err, skipped) = check(&m, &y);
    assert!(
        err <= 1e-6,
        "rel error {err:e} ({skipped} at switching points)"
    );
    assert!(skipped <= m.len() / 5, "{skipped} kinked columns");
    check_pattern(&m, &y);
}

/// The volume of revolution `Σ V_j h_j` of each layer is conserved: `Σ V_j f_j = 0` to
/// round-off (an unweighted sum is not: the annuli differ in size).
#[test]
fn radial_rhs_conserves_each_layer() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let m = radial_model(50, 1.0, 0.25, 1.0, 1e-9);
    let y: Vec<f64> = (0..m.len()).map(|_| rng.random_range(0.0..1.0)).collect();
    let mut f = vec![0.0; m.len()];
    m.rhs_inplace(&y, &mut f);
    let (fu, fl) = UniformModel::unpack(&f);
    let vol = |v: &[f64]| m.grid.integrate(v);
    let scale = m
        .grid
        .integrate(&fu.iter().map(|v| v.abs()).collect::<Vec<_>>());
    assert!(vol(&fu).abs() < 1e-13 * scale, "{} vs {scale}", vol(&fu));
    assert!(vol(&fl).abs() < 1e-13 * scale, "{}", vol(&fl));
    let plain: f64 = fu.iter().sum();
    assert!(plain.abs() > 1e-6 * scale, "unweighted sum {plain}");
}

/// The model at density ratio `r` (planar or on annuli): the face flux of
/// docs/theory/density-ratio.md, which also depends on the bed slope.
fn density_model(
    cells: usize,
    half: f64,
    mu_s: f64,
    r: f64,
    speed: LocalSpeed,
    radial: bool,
) -> UniformModel {
    let grid = if radial {
        Grid::radial(half, cells)
    } else {
        Grid::new(half, cells)
    };
    let dx = grid.dx;
    UniformModel::new(
        grid,
        FluxParams {
            yield_fn: YieldFunction { mu_s, delta: 1e-9 },
            alpha: 1.0,
            dx,
            limiter: DEFAULT_LIMITER,
            local_speed: speed,
            density_ratio: r,
        },
    )
}

/// r ≠ 1 at random states (partial yield and sign changes of N inside the layer among them)
/// and at the levee state, planar and on annuli, both local speeds: the same bounds as at
/// r = 1 (double-double 1e-9, f64 ladder 1e-6 at the random states). At the levee state the
/// bed yields over part of its depth within √δ of its slopes' yield points, a switch f64
/// differences cannot resolve (their ladder reached 1.8e-4 there at r = 0.5), so it is
/// checked in double-double only, as the sharp-yield state of `physical_levee_state` is.
#[test]
fn density_ratio_states() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(27);
    for r in [0.5, 2.0] {
        for radial in [false, true] {
            for speed in SPEEDS {
                for mu_s in [0.25, 0.0] {
                    let m = density_model(24, 1.0, mu_s, r, speed, radial);
                    let y: Vec<f64> = (0..m.len())
                        .map(|i| {
                            if i % 2 == 0 {
                                rng.random_range(1e-5..1.0)
                            } else {
                                rng.random_range(0.5..1.5)
                            }
                        })
                        .collect();
                    let dd = jacobian_dd_error(&m, &y);
                    let (err, skipped) = check(&m, &y);
                    eprintln!(
                        "random r = {r} radial = {radial} {speed:?} mu_s = {mu_s}: double-double {dd:.2e}, f64 {err:.2e}"
                    );
                    assert!(
                        err <= 1e-6,
                        "r={r} radial={radial} {speed:?} mu_s={mu_s}: rel error {err:e}"
                    );
                    assert!(skipped <= m.len() / 10, "{skipped} kinked columns");
                    check_pattern(&m, &y);
                }
                let m = density_model(80, 4.0, 0.25, r, speed, radial);
                let mut y = Vec::new();
                for &xi in &m.grid.x {
                    y.extend(pond_in_levees(xi, 0.25));
                }
                untie(&mut y, 31);
                let dd = jacobian_dd_error(&m, &y);
                eprintln!(
                    "levee state r = {r} radial = {radial} {speed:?}: double-double {dd:.2e}"
                );
                check_double_double(&m, &y);
                check_pattern(&m, &y);
            }
        }
    }
}

/// The density-ratio flux conserves each layer's discrete volume exactly, as any flux does in
/// this finite-volume form.
#[test]
fn density_ratio_rhs_conserves_each_layer() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    for radial in [false, true] {
        let m = density_model(50, 1.0, 0.25, 2.0, LocalSpeed::PerLayer, radial);
        let y: Vec<f64> = (0..m.len()).map(|_| rng.random_range(0.0..1.0)).collect();
        let mut f = vec![0.0; m.len()];
        m.rhs_inplace(&y, &mut f);
        let (fu, fl) = UniformModel::unpack(&f);
        let scale = m
            .grid
            .integrate(&fu.iter().map(|v| v.abs()).collect::<Vec<_>>());
        assert!(m.grid.integrate(&fu).abs() < 1e-13 * scale);
        assert!(m.grid.integrate(&fl).abs() < 1e-13 * scale);
    }
}
