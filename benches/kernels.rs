//! Per-call costs of the pieces of a BDF step on the figure-2 model at a mid-run state:
//! right-hand side, Jacobian fill, banded LU factorisation of I − γJ, and its solve — of the
//! system the default scene integrates (on the moving mesh: 3 unknowns per cell).
//! `cargo bench --bench kernels`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use levee::run::Setup;
use levee::scene::{Scene, DEFAULT_SCENE_TOML};
use levee_solvers::bdf::BandedLu;
use levee_solvers::Recorder;
use std::hint::black_box;

/// The model on N cells and its own state (not the output grid's) at t = 1 (levees formed,
/// liquid spreading).
fn state(cells: usize) -> (Setup, Vec<f64>) {
    let o: Vec<String> = vec![
        format!("domain.cells={cells}"),
        "t_end=1".into(),
        "output.times=[]".into(),
        "output.per_decade=0".into(),
        "solver.rtol=1e-4".into(),
    ];
    let scene = Scene::from_toml_str(DEFAULT_SCENE_TOML, &o).expect("scene");
    let setup = Setup::new(&scene).expect("setup");
    let out = setup.integrate(&scene, &[], &mut Recorder::default());
    assert!(out.status.is_completed(), "{}", out.status);
    (setup, out.y)
}

fn kernels(c: &mut Criterion) {
    let mut g = c.benchmark_group("kernels");
    g.sample_size(20);
    for cells in [1000usize, 2500, 10000] {
        let (setup, y) = state(cells);
        let m = setup.system();
        let n = m.len();
        let p = m.jacobian_pattern();
        let mut f = vec![0.0; n];
        let mut vals = vec![0.0; p.nnz()];
        g.bench_with_input(BenchmarkId::new("rhs", cells), &cells, |b, _| {
            b.iter(|| m.rhs_inplace(black_box(&y), &mut f))
        });
        g.bench_with_input(BenchmarkId::new("jacobian", cells), &cells, |b, _| {
            b.iter(|| m.jacobian_inplace(black_box(&y), &mut vals))
        });
        // Newton matrix I − γJ with a large step, as late in a run
        m.jacobian_inplace(&y, &mut vals);
        let gamma = 10.0;
        let newton: Vec<f64> = (0..p.n)
            .flat_map(|j| (p.col_ptr[j]..p.col_ptr[j + 1]).map(move |k| (j, k)))
            .map(|(j, k)| f64::from(p.row_idx[k] == j) - gamma * vals[k])
            .collect();
        let mut lu = BandedLu::for_pattern(&p);
        g.bench_with_input(BenchmarkId::new("lu_factor", cells), &cells, |b, _| {
            b.iter(|| lu.factor_values(&p, black_box(&newton)).expect("factor"))
        });
        lu.factor_values(&p, &newton).expect("factor");
        let mut rhs = f.clone();
        g.bench_with_input(BenchmarkId::new("lu_solve", cells), &cells, |b, _| {
            b.iter(|| {
                rhs.copy_from_slice(&f);
                lu.solve(black_box(&mut rhs))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, kernels);
criterion_main!(benches);
