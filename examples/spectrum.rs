//! The spectrum of the moving mesh's Jacobian at the end of a run: how many eigenvalues lie
//! near the imaginary axis, where BDF of orders 3–5 is not stable (its stability region
//! leaves out the sector of half-angle 86°, 73°, 52° about the negative real axis), and what
//! the largest of them move — the contents of both layers, the nodes, and whether the two
//! layers move together or against each other (a perturbation with `δh_u = −δh_l` leaves the
//! free surface, and so the liquid's diffusion, unchanged). docs/results.md, "Rigid bed: why the steps grow with N".
//!
//! `cargo run --release --example spectrum -- [SCENE.toml] [--set k=v]...` (a dense
//! eigendecomposition: keep the unknowns ≲ 3 000).
mod common;

use faer::Mat;
use levee::run::Setup;
use levee_solvers::{NullObserver, OdeSystem};

fn main() {
    let scene = common::scene_from_args();
    let setup = Setup::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let m = setup
        .discretisation
        .moving()
        .expect("the spectrum is of the moving mesh's Jacobian");
    let out = setup.integrate(&scene, &[], &mut NullObserver);
    assert!(out.status.is_completed(), "{}", out.status);
    let y = &out.y;
    let n = y.len();
    let p = m.jacobian_pattern();
    let mut vals = vec![0.0; p.nnz()];
    m.jacobian_inplace(y, &mut vals);
    let mut jac = Mat::<f64>::zeros(n, n);
    for col in 0..n {
        for k in p.col_ptr[col]..p.col_ptr[col + 1] {
            jac[(p.row_idx[k], col)] = vals[k];
        }
    }
    let evd = jac.eigen().expect("eigendecomposition");
    let (u, s) = (evd.U(), evd.S().column_vector());
    // angle from the negative real axis, in degrees
    let angle = |k: usize| s[k].im.abs().atan2(-s[k].re).to_degrees();
    let modulus = |k: usize| s[k].re.hypot(s[k].im);
    println!(
        "t = {:e}, {} unknowns, {} steps; the largest |λ| is {:.3e}",
        scene.t_end,
        n,
        out.stats.steps,
        (0..n).map(modulus).fold(0.0, f64::max)
    );
    for (order, alpha) in [(3, 86.03), (4, 73.35), (5, 51.84)] {
        let near: Vec<usize> = (0..n)
            .filter(|&k| modulus(k) > 1e-6 && angle(k) > alpha)
            .collect();
        let largest = near.iter().map(|&k| modulus(k)).fold(0.0, f64::max);
        println!(
            "outside BDF{order}'s sector ({alpha}°): {} eigenvalues, the largest |λ| {largest:.3e}",
            near.len()
        );
    }
    let mut near: Vec<usize> = (0..n)
        .filter(|&k| modulus(k) > 1e-6 && angle(k) > 60.0)
        .collect();
    near.sort_by(|&a, &b| modulus(b).total_cmp(&modulus(a)));
    println!("the largest with an angle above 60°:");
    for &k in near.iter().step_by(2).take(6) {
        // energy of each kind of unknown, and the correlation of the two layers' parts
        let (mut e, mut dot, mut nu, mut nl) = ([0.0; 3], 0.0, 0.0, 0.0);
        let mut peak = (0.0, 0);
        for c in 0..n / 3 {
            let z = |j: usize| u[(3 * c + j, k)];
            for (j, ej) in e.iter_mut().enumerate() {
                *ej += z(j).re * z(j).re + z(j).im * z(j).im;
            }
            // Re ⟨q_u, q_l⟩ and the norms
            dot += z(0).re * z(1).re + z(0).im * z(1).im;
            nu += z(0).re * z(0).re + z(0).im * z(0).im;
            nl += z(1).re * z(1).re + z(1).im * z(1).im;
            let a = z(1).re.hypot(z(1).im);
            if a > peak.0 {
                peak = (a, c);
            }
        }
        let total: f64 = e.iter().sum();
        println!(
            "  λ = {:.3e} ± {:.3e}i ({:.1}°): energy q_u {:.2} q_l {:.2} nodes {:.2}; \
             Re⟨q_u, q_l⟩/(|q_u||q_l|) = {:.3}; largest in cell {}",
            s[k].re,
            s[k].im.abs(),
            angle(k),
            e[0] / total,
            e[1] / total,
            e[2] / total,
            dot / (nu * nl).sqrt(),
            peak.1
        );
    }
}
