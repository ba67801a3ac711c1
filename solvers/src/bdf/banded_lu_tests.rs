//! Tests of [`super::BandedLu`]: solves against dense products, pivoting, refactorisation
//! from the first changed column, threshold pivoting, the fixed-length solves.

use super::*;

/// `max |a − b|`.
fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// A random banded matrix through the factorisation, against a dense product.
#[test]
fn banded_lu_solves_and_pivots() {
    let (n, kl, ku) = (23usize, 3usize, 2usize);
    let mut lu = BandedLu {
        n,
        kl,
        ku,
        ..Default::default()
    };
    lu.ab = vec![0.0; lu.ldab() * n];
    lu.ipiv = vec![0; n];
    lu.reach = vec![0; n];
    let mut dense = vec![vec![0.0; n]; n];
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5
    };
    for j in 0..n {
        for i in j.saturating_sub(ku)..=(j + kl).min(n - 1) {
            // small diagonal: forces pivoting
            let v = if i == j { 0.01 * rnd() } else { rnd() };
            dense[i][j] = v;
            let at = lu.idx(i, j);
            lu.ab[at] = v;
        }
    }
    lu.factor_from(0).unwrap();
    let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    for transpose in [false, true] {
        let mut b: Vec<f64> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if transpose { dense[j][i] } else { dense[i][j] } * x[j])
                    .sum()
            })
            .collect();
        lu.solve_slice(&mut b, transpose);
        let e = max_difference(&b, &x);
        assert!(e < 1e-9, "transpose {transpose}: error {e}");
    }
    assert!(
        lu.ipiv.iter().enumerate().any(|(j, &p)| p != j),
        "no pivoting exercised"
    );
}

/// A full band of width (`kl`, `ku`) on `n` unknowns, and random values with a small
/// diagonal (so that rows are interchanged).
fn random_band(n: usize, kl: usize, ku: usize, seed: u64) -> (crate::JacobianPattern, Vec<f64>) {
    let (mut col_ptr, mut row_idx, mut vals) = (vec![0], Vec::new(), Vec::new());
    let mut seed = seed;
    for j in 0..n {
        for i in j.saturating_sub(ku)..=(j + kl).min(n - 1) {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let r = ((seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5;
            row_idx.push(i);
            vals.push(if i == j { 0.01 * r } else { r });
        }
        col_ptr.push(row_idx.len());
    }
    (
        crate::JacobianPattern {
            n,
            col_ptr,
            row_idx,
        },
        vals,
    )
}

/// A matrix that differs from the last one only from column `p` on is refactorised from
/// there, to exactly the factors (bit for bit) that a factorisation from scratch gives.
#[test]
fn refactorisation_restarts_at_the_first_changed_column() {
    let (n, kl, ku) = (60usize, 8usize, 8usize);
    let (pat, old) = random_band(n, kl, ku, 7);
    let (_, other) = random_band(n, kl, ku, 99);
    for p in [0usize, 1, 17, 40, n - 1] {
        // the values of columns ≥ p replaced, rows above p included
        let mut new = old.clone();
        let from = pat.col_ptr[p];
        new[from..].copy_from_slice(&other[from..]);
        let mut lu = BandedLu::for_pattern(&pat);
        lu.factor_values(&pat, &old).unwrap();
        let before = lu.columns_factored;
        let refactor = |lu: &mut BandedLu, v: &[f64]| {
            assert!(lu.refactor_values(&pat.col_ptr, &pat.row_idx, v));
            lu.factored = v.to_vec();
        };
        refactor(&mut lu, &new);
        assert!(lu.is_ok());
        assert_eq!(lu.columns_factored - before, (n - p) as u64, "p = {p}");
        let mut fresh = BandedLu::for_pattern(&pat);
        fresh.factor_values(&pat, &new).unwrap();
        assert_eq!(lu.ipiv, fresh.ipiv, "p = {p}");
        assert!(lu.ipiv.iter().enumerate().any(|(j, &q)| q != j));
        let same = lu
            .ab
            .iter()
            .zip(&fresh.ab)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "p = {p}: factors differ");
        // the same values again: nothing to do
        refactor(&mut lu, &new);
        assert_eq!(lu.columns_factored - before, (n - p) as u64);
    }
}

/// Threshold pivoting keeps a diagonal pivot that is at least the threshold's fraction of
/// its column's largest entry below it, so that every multiplier of `L` is at most `1/τ`
/// (at most 1 with partial pivoting), interchanges rows where it is not, and solves as
/// accurately as partial pivoting on a matrix whose diagonal is small but not tiny.
#[test]
fn threshold_pivoting_keeps_large_enough_diagonals() {
    let (n, kl, ku) = (60usize, 8usize, 8usize);
    let (pat, mut vals) = random_band(n, kl, ku, 11);
    // a first column with a diagonal far below the threshold: it must still be interchanged
    let tiny = pat.position(0, 0).unwrap();
    vals[tiny] = 1e-9;
    let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
    let mut b = vec![0.0; n];
    pat.mul(&vals, &x, &mut b);
    let mut swaps = Vec::new();
    for tau in [1.0, 1e-3] {
        let mut lu = BandedLu::for_pattern(&pat).with_pivot_threshold(tau);
        lu.factor_values(&pat, &vals).unwrap();
        let mut y = b.clone();
        lu.solve(&mut y);
        let e = max_difference(&y, &x);
        assert!(e < 1e-9, "threshold {tau}: error {e:e}");
        assert_ne!(lu.ipiv[0], 0, "threshold {tau}: tiny pivot kept");
        for j in 0..n {
            let col = j * lu.ldab() + kl + ku;
            for i in 1..=kl.min(n - 1 - j) {
                let l = lu.ab[col + i].abs();
                assert!(
                    l <= 1.0 / tau * (1.0 + 1e-12),
                    "τ {tau}: L({}, {j}) = {l}",
                    j + i
                );
            }
        }
        swaps.push(lu.ipiv.iter().enumerate().filter(|(j, &p)| p != *j).count());
    }
    // the random diagonals are 1 % of the other entries: partial pivoting interchanges
    // nearly every column, the threshold only the tiny one and those it disturbs
    assert!(swaps[0] > n / 2, "{swaps:?}");
    assert!(swaps[1] < swaps[0] / 4, "{swaps:?}");
}

/// The solves with fixed-length loops give, bit for bit, what the general loops give.
#[test]
fn specialised_solves_are_the_general_ones() {
    for (kl, ku) in [(5usize, 5usize), (8, 8)] {
        let n = 60;
        let (pat, vals) = random_band(n, kl, ku, 3);
        let mut lu = BandedLu::for_pattern(&pat).with_pivot_threshold(1e-3);
        lu.factor_values(&pat, &vals).unwrap();
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.71).cos()).collect();
        let (mut fast, mut general) = (b.clone(), b.clone());
        lu.solve_slice(&mut fast, false);
        lu.solve_with::<0, 0>(&mut general);
        assert!(
            fast.iter()
                .zip(&general)
                .all(|(a, g)| a.to_bits() == g.to_bits()),
            "({kl}, {ku})"
        );
        let mut x = vec![0.0; n];
        pat.mul(&vals, &fast, &mut x);
        assert!(max_difference(&x, &b) < 1e-9, "({kl}, {ku}): residual");
    }
}

#[test]
fn singular_matrix_is_an_error() {
    let mut lu = BandedLu {
        n: 3,
        kl: 1,
        ku: 1,
        ..Default::default()
    };
    lu.ab = vec![0.0; lu.ldab() * 3];
    lu.ipiv = vec![0; 3];
    lu.reach = vec![0; 3];
    assert!(lu.factor_from(0).is_err());
}
