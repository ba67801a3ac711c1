//! Tests of [`super::MovingMeshModel`]: conservation, rest states, the assembled Jacobian
//! against the right-hand side on duals, the partial refresh.

use super::*;
use crate::model::physics::flux::Limiter;
use crate::model::physics::rheology::YieldFunction;

fn model(mirror: bool) -> MovingMeshModel {
    let layout = MeshLayout {
        a: if mirror { 0.0 } else { -4.0 },
        b: 4.0,
        cells: 40,
        fronts: if mirror { vec![1.0] } else { vec![-1.0, 1.0] },
        mirror_left: mirror,
        liquid_fraction: 0.6,
        match_ratio: 0.5,
        relax_time: 1e-2,
        guard: 0.2,
        relax_stretch: 0,
    };
    let flux = FluxParams {
        yield_fn: YieldFunction {
            mu_s: 0.25,
            delta: 1e-6,
        },
        alpha: 1.0,
        dx: 0.1,
        limiter: Limiter::Minmod { theta: 1.0 },
        local_speed: Default::default(),
        density_ratio: 1.0,
    };
    MovingMeshModel::new(&layout, flux).unwrap()
}

/// A state with a deposit, a bumpy bed and a perturbed mesh.
fn state(m: &MovingMeshModel) -> Vec<f64> {
    let x0 = m.initial_nodes().to_vec();
    let n = m.cells();
    let h_u: Vec<f64> = (0..n)
        .map(|c| {
            let xc = 0.5 * (x0[c] + x0[c + 1]);
            1e-3 + (1.0 - xc.abs()).max(0.0) * (1.0 + 0.1 * (7.0 * xc).sin())
        })
        .collect();
    let h_l: Vec<f64> = (0..n)
        .map(|c| 1.0 + 0.05 * (3.0 * (0.5 * (x0[c] + x0[c + 1]))).cos())
        .collect();
    let mut y = m.pack(&h_u, &h_l);
    for c in 0..n - 1 {
        let dmin = (x0[c + 2] - x0[c + 1]).min(x0[c + 1] - x0[c]);
        y[3 * c + 2] += 0.1 * dmin * ((c as f64) * 1.3).sin();
    }
    y
}

#[test]
fn both_layers_are_conserved_exactly() {
    for mirror in [true, false] {
        let m = model(mirror);
        let y = state(&m);
        let mut f = vec![0.0; y.len()];
        m.rhs_inplace(&y, &mut f);
        for comp in 0..2 {
            let total: f64 = (0..m.cells()).map(|c| f[3 * c + comp]).sum();
            assert!(total.abs() < 1e-13, "layer {comp}: {total}");
        }
    }
}

/// The assembled Jacobian (face states differentiated by hand, the rest on narrow duals)
/// is the exact derivative of the right-hand side: the generic right-hand side on duals
/// seeded with every unknown, for the limiters with a reconstruction, mirrored and whole,
/// with relaxing nodes slowed by their stretch and not (the perturbed mesh stretches some).
#[test]
fn jacobian_is_the_exact_derivative_of_the_rhs() {
    const K: usize = 120;
    for (mirror, stretch_power) in [(true, 0), (false, 0), (true, 4), (false, 4)] {
        for limiter in [Limiter::Minmod { theta: 1.5 }, Limiter::VanAlbada] {
            let mut m = model(mirror);
            m.flux.limiter = limiter;
            m.stretch_power = stretch_power;
            let y = state(&m);
            assert_eq!(y.len(), K);
            let yd: Vec<Dual<K>> = y
                .iter()
                .enumerate()
                .map(|(k, &v)| Dual::var(v, k))
                .collect();
            let mut f = vec![Dual::cst(0.0); K];
            m.rhs_generic(&yd, &mut f);
            let p = m.jacobian_pattern();
            let mut vals = vec![0.0; p.nnz()];
            m.jacobian_inplace(&y, &mut vals);
            for col in 0..K {
                let mut analytic = vec![0.0; K];
                for k in p.col_ptr[col]..p.col_ptr[col + 1] {
                    analytic[p.row_idx[k]] = vals[k];
                }
                let scale = f.iter().fold(1e-300f64, |a, r| a.max(r.d[col].abs()));
                for (row, (a, r)) in analytic.iter().zip(&f).enumerate() {
                    assert!(
                        (a - r.d[col]).abs() <= 1e-13 * scale,
                        "mirror {mirror}, stretch {stretch_power}, {limiter:?}, ({row}, {col}): {a:e} vs {:e}",
                        r.d[col]
                    );
                }
            }
        }
    }
}

#[test]
fn initial_mesh_is_at_rest_on_a_flat_state() {
    let m = model(true);
    let n = m.cells();
    let y = m.pack(&vec![1e-5; n], &vec![1.0; n]);
    let mut f = vec![0.0; y.len()];
    m.rhs_inplace(&y, &mut f);
    let worst = f.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(worst < 1e-9, "{worst}");
}

/// On a liquid zone of exactly equal cells (dyadic nodes) the relaxing nodes are at rest
/// to the last bit, V = 0, a switching point of the ALE upwinding: the analytic Jacobian
/// there must be the limit of the Jacobians of a mesh moving forward (V > 0, every term
/// smooth), not lose the ALE term's derivative through V, or Newton sees a wrong matrix.
#[test]
fn jacobian_is_right_where_nodes_are_exactly_at_rest() {
    let base = model(true);
    let layout = MeshLayout {
        a: 0.0,
        b: 4.0,
        cells: 40,
        fronts: vec![1.0],
        mirror_left: true,
        liquid_fraction: 0.8, // 32 cells of exactly 1/32 between 0 and the knot
        match_ratio: 0.5,
        relax_time: 1e-2,
        guard: 0.2,
        relax_stretch: 0,
    };
    let m = MovingMeshModel::new(&layout, base.flux).unwrap();
    let x0 = m.initial_nodes().to_vec();
    let n = m.cells();
    let h_u: Vec<f64> = (0..n)
        .map(|c| 1e-3 + (1.0 - (0.5 * (x0[c] + x0[c + 1])).powi(2)).max(0.0))
        .collect();
    // strictly convex layers: no minmod ties that the perturbation below could flip
    let h_l: Vec<f64> = (0..n)
        .map(|c| 1.0 + 0.05 * (0.5 * (x0[c] + x0[c + 1])).powi(2))
        .collect();
    let y = m.pack(&h_u, &h_l);
    let mut f = vec![0.0; y.len()];
    m.rhs_inplace(&y, &mut f);
    let at_rest = (1..32).filter(|&i| f[3 * (i - 1) + 2] == 0.0).count();
    assert!(at_rest >= 30, "only {at_rest} nodes exactly at rest");
    // the same state with the liquid zone's cells growing, Δ_c = 1/32 + 1e-12 (c − 15.5),
    // between the same ends: every relaxing node moves forward (V > 0)
    let mut y2 = y.clone();
    for i in 1..32 {
        let i = i as f64;
        y2[3 * (i as usize - 1) + 2] += 1e-12 * (0.5 * i * (i - 1.0) - 15.5 * i);
    }
    m.rhs_inplace(&y2, &mut f);
    assert!((1..32).all(|i| f[3 * (i - 1) + 2] > 0.0));
    let jac = |y: &[f64]| {
        let mut v = vec![0.0; m.jacobian_pattern().nnz()];
        m.jacobian_inplace(y, &mut v);
        v
    };
    let (j1, j2) = (jac(&y), jac(&y2));
    let scale = j2.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let e = j1
        .iter()
        .zip(&j2)
        .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()))
        / scale;
    assert!(
        e < 1e-6,
        "Jacobian at rest differs from its V > 0 limit by {e:e}"
    );
}

/// A partial refresh from the Jacobian at one state to another replaces the contribution of
/// every node whose window moved and keeps the rest: with a zero tolerance the result is the
/// Jacobian at the new state (to round-off), whether a few unknowns moved or all did, and
/// its columns still conserve each layer.
#[test]
fn partial_jacobian_refresh_is_the_jacobian_at_the_new_state() {
    for mirror in [true, false] {
        let m = model(mirror);
        let y_ref = state(&m);
        let nnz = m.jacobian_pattern().nnz();
        let jac = |y: &[f64]| {
            let mut v = vec![0.0; nnz];
            m.jacobian_inplace(y, &mut v);
            v
        };
        let base = jac(&y_ref);
        // each layer's rows sum to zero in every column (the matrix conserves)
        let p = m.jacobian_pattern();
        let conserves = |v: &[f64]| {
            for col in 0..p.n {
                for comp in 0..2 {
                    let (mut sum, mut mag) = (0.0f64, 0.0f64);
                    for k in p.col_ptr[col]..p.col_ptr[col + 1] {
                        if p.row_idx[k] % 3 == comp {
                            sum += v[k];
                            mag += v[k].abs();
                        }
                    }
                    assert!(
                        sum.abs() <= 1e-13 * mag.max(1e-300),
                        "column {col}: {sum:e}"
                    );
                }
            }
        };
        let few: Vec<usize> = vec![0, 7, 8, 40, 61, y_ref.len() - 2];
        for moved in [few, (0..y_ref.len()).collect()] {
            let mut y = y_ref.clone();
            for &k in &moved {
                y[k] *= 1.0 + 1e-3 * (k as f64 + 1.0).sin();
            }
            let mut v = base.clone();
            m.jacobian_update_inplace(&y, &y_ref, &vec![0.0; y.len()], &mut v);
            let exact = jac(&y);
            let scale = exact.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let e = v
                .iter()
                .zip(&exact)
                .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
            assert!(
                e <= 1e-13 * scale,
                "mirror {mirror}, {} moved: {e:e}",
                moved.len()
            );
            assert_ne!(v, base);
            conserves(&v);
        }
        // small moves everywhere (below the tolerance) and large ones at a few places: the
        // kept entries are the old state's, the replaced ones the new state's, and every
        // column still conserves each layer (a refresh that refilled the rows of a moved
        // node from both of their nodes, without the other rows of the neighbour, did not)
        let mut y: Vec<f64> = y_ref.iter().map(|v| v * (1.0 + 1e-6)).collect();
        for k in [10, 11, 12, 50] {
            y[k] *= 1.01;
        }
        let mut v = base.clone();
        m.jacobian_update_inplace(&y, &y_ref, &vec![1e-4; y.len()], &mut v);
        assert_ne!(v, base);
        conserves(&v);
        // unknowns moved by less than their tolerance leave the matrix as it was
        let y: Vec<f64> = y_ref.iter().map(|v| v * (1.0 + 1e-12)).collect();
        let mut v = base.clone();
        m.jacobian_update_inplace(&y, &y_ref, &vec![1e-9; y.len()], &mut v);
        assert_eq!(v, base);
    }
}
