//! Scratch: where are the fast components at time T? Prints cells with the largest weighted y'' = J f.
use levee::run::{solve_in_memory, Setup};
use levee::scene::Scene;
use levee_solvers::OdeSystem;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &args).unwrap();
    let (setup, out, _) = solve_in_memory(&scene).unwrap();
    let y = out.y;
    let m = &setup.model;
    let n = m.len();
    let mut f = vec![0.0; n];
    m.rhs_inplace(&y, &mut f);
    let p = m.jacobian_pattern();
    let mut vals = vec![0.0; p.nnz()];
    m.jacobian_inplace(&y, &mut vals);
    let mut jf = vec![0.0; n];
    p.mul(&vals, &f, &mut jf);
    let w = |i: usize| 1.0 / (scene.solver.rtol * y[i].abs() + scene.solver.atol);
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| (jf[b].abs() * w(b)).total_cmp(&(jf[a].abs() * w(a))));
    let (qu, ql) = m.fluxes(&y);
    let dx = m.grid.dx;
    for &i in idx.iter().take(15) {
        let c = i / 2;
        let s_l = if c > 0 {
            (y[2 * c] + y[2 * c + 1] - y[2 * c - 2] - y[2 * c - 1]) / dx
        } else {
            0.0
        };
        println!(
            "cell {c} x {:.3} {} : h_u {:.3e} h_l {:.5} f {:.2e} y'' {:.2e} weighted {:.2e} slope_left {:.5} Qu {:.2e} Ql {:.2e}",
            m.grid.x[c], if i % 2 == 0 { "u" } else { "l" }, y[2 * c], y[2 * c + 1], f[i], jf[i], jf[i].abs() * w(i), s_l, qu[c], ql[c]
        );
    }
    let _ = Setup::new;
}
