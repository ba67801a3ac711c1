//! Richardson extrapolation of a scalar result (e.g. the trapped fraction) from runs on
//! several grids, with an error bar.
//!
//! The model is `f(Δx) = f* + C Δx^p`. With three or more grids the order `p` is the one that
//! fits the three finest exactly (any ratios, not only 2); the estimate is `f*` and the error
//! bar Roache's grid convergence index with safety factor 1.25, `1.25 |f* − f_finest|`. With
//! two grids, or where the three finest are not monotone (no `p` in `[0.05, 4]` fits), `p = 1`
//! is assumed from the two finest and the safety factor is 3 (Roache 1998, ch. 5).

/// A Richardson estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Extrapolated value `f*`.
    pub value: f64,
    /// Error bar: the safety factor times the correction `|f* − f_finest|`.
    pub error: f64,
    /// Observed order, or `None` where `p = 1` was assumed.
    pub order: Option<f64>,
    /// The value on the finest grid.
    pub finest: f64,
}

/// Safety factor with an observed order, and with an assumed one.
const SAFETY_OBSERVED: f64 = 1.25;
const SAFETY_ASSUMED: f64 = 3.0;

/// The estimate from `(Δx, value)` pairs (any order; repeated `Δx` are not allowed), or
/// `None` with fewer than two distinct grids or non-finite values.
pub fn estimate(points: &[(f64, f64)]) -> Option<Estimate> {
    let mut pts: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(h, f)| h.is_finite() && *h > 0.0 && f.is_finite())
        .collect();
    pts.sort_by(|a, b| b.0.total_cmp(&a.0));
    pts.dedup_by(|a, b| a.0 == b.0);
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len();
    let (h2, f2) = pts[n - 2];
    let (h3, f3) = pts[n - 1];
    if n >= 3 {
        let (h1, f1) = pts[n - 3];
        if let Some(p) = observed_order((h1, f1), (h2, f2), (h3, f3)) {
            let c = (f2 - f3) / (h2.powf(p) - h3.powf(p));
            let value = f3 - c * h3.powf(p);
            return Some(Estimate {
                value,
                error: SAFETY_OBSERVED * (value - f3).abs(),
                order: Some(p),
                finest: f3,
            });
        }
    }
    let value = f3 + (f3 - f2) * h3 / (h2 - h3);
    Some(Estimate {
        value,
        error: SAFETY_ASSUMED * (value - f3).abs(),
        order: None,
        finest: f3,
    })
}

/// Observed orders taken as the asymptotic range of one run's own three grids (ratio 2):
/// below 0.5 the correction would exceed 2.4 times the finest difference, the grids are too
/// coarse for the leading term to dominate; above 3 the order exceeds the scheme's formal
/// order 2 by a margin that only cancelling error terms give. Outside it no number is given.
pub const ASYMPTOTIC_ORDERS: (f64, f64) = (0.5, 3.0);

/// The estimate of [`estimate`] only where the three finest grids are in the asymptotic range:
/// monotone, with an observed order in [`ASYMPTOTIC_ORDERS`]; `None` otherwise (oscillating,
/// an order out of range, fewer than three grids), where a number would be a guess.
pub fn asymptotic_estimate(points: &[(f64, f64)]) -> Option<Estimate> {
    let e = estimate(points)?;
    let p = e.order?;
    (ASYMPTOTIC_ORDERS.0..=ASYMPTOTIC_ORDERS.1)
        .contains(&p)
        .then_some(e)
}

/// The `p` in `[0.05, 4]` with `f1 − f2 = C (h1^p − h2^p)`, `f2 − f3 = C (h2^p − h3^p)`
/// (`h1 > h2 > h3`), by bisection; `None` if the differences change sign or none fits.
fn observed_order((h1, f1): (f64, f64), (h2, f2): (f64, f64), (h3, f3): (f64, f64)) -> Option<f64> {
    let (d12, d23) = (f1 - f2, f2 - f3);
    if d12 * d23 <= 0.0 {
        return None;
    }
    // g(p) = d12 / d23 − (h1^p − h2^p) / (h2^p − h3^p)
    let g = |p: f64| d12 / d23 - (h1.powf(p) - h2.powf(p)) / (h2.powf(p) - h3.powf(p));
    let (mut lo, mut hi) = (0.05, 4.0);
    if g(lo) * g(hi) > 0.0 {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g(lo) * g(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_power_law() {
        // f = 0.57 − 0.3 Δx^0.8 on non-nested grids (dx = 0.02, 0.015, 0.01)
        let f = |h: f64| 0.57 - 0.3 * h.powf(0.8);
        let pts: Vec<(f64, f64)> = [0.02, 0.01, 0.004].iter().map(|&h| (h, f(h))).collect();
        let e = estimate(&pts).unwrap();
        assert!((e.value - 0.57).abs() < 1e-12, "{e:?}");
        assert!((e.order.unwrap() - 0.8).abs() < 1e-9);
        assert!((e.error - 1.25 * (0.57 - f(0.004))).abs() < 1e-12);
        assert_eq!(e.finest, f(0.004));
    }

    #[test]
    fn two_grids_assume_first_order() {
        let e = estimate(&[(0.01, 0.5), (0.02, 0.4)]).unwrap();
        assert!((e.value - 0.6).abs() < 1e-12 && e.order.is_none());
        assert!((e.error - 0.3).abs() < 1e-12);
    }

    #[test]
    fn oscillating_sequences_fall_back_and_too_few_points_give_none() {
        let e = estimate(&[(0.04, 0.5), (0.02, 0.6), (0.01, 0.55)]).unwrap();
        assert!(e.order.is_none());
        assert!((e.value - 0.5).abs() < 1e-12);
        assert_eq!(estimate(&[(0.01, 0.5)]), None);
        assert_eq!(estimate(&[(0.01, 0.5), (0.01, 0.6)]), None);
        assert_eq!(estimate(&[(0.02, f64::NAN), (0.01, 0.6)]), None);
    }

    #[test]
    fn asymptotic_estimates_need_three_monotone_grids_and_a_sane_order() {
        let pts = |p: f64| -> Vec<(f64, f64)> {
            [0.04, 0.02, 0.01]
                .iter()
                .map(|&h: &f64| (h, 0.57 - 0.3 * h.powf(p)))
                .collect()
        };
        let e = asymptotic_estimate(&pts(1.1)).unwrap();
        assert_eq!(Some(e), estimate(&pts(1.1)));
        assert!((e.order.unwrap() - 1.1).abs() < 1e-9);
        // orders out of the range, oscillation and two grids give no number
        assert_eq!(asymptotic_estimate(&pts(0.3)), None);
        assert_eq!(asymptotic_estimate(&pts(3.5)), None);
        assert_eq!(
            asymptotic_estimate(&[(0.04, 0.5), (0.02, 0.6), (0.01, 0.55)]),
            None
        );
        assert_eq!(asymptotic_estimate(&[(0.02, 0.5), (0.01, 0.6)]), None);
    }
}
