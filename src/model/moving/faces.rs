//! A moving-mesh node's face states with their partial derivatives written out by hand.
//!
//! The face states at node `i` ([`FaceStates::nonuniform`] of the cell averages `q Δ_ref / Δ`)
//! are functions of the 13 unknowns of the node's window, so on duals the whole node ran on
//! `Dual<13>` (112 bytes per intermediate). But each layer's states depend only on that
//! layer's four contents and the five nodes, and their chain rule is a few lines: here it is
//! written out on 9-wide gradients, with the values computed by exactly the operations of the
//! generic path (so every branch — the limiter's — is the one the right-hand side takes), and
//! the rest of the node runs on `Dual<8>` over the states (on `Dual<13>`
//! throughout the Jacobian cost a third more: BENCHMARKS.md, "Cost per step and its split"). The unit tests check the partials against the
//! generic formula on duals.
//!
//! [`FaceStates::nonuniform`]: crate::model::physics::flux::FaceStates::nonuniform

use crate::model::physics::flux::{limit, within, Limiter};
use crate::model::physics::real::Dual;

/// Local unknowns of one layer's states: its contents `q_0 … q_3` of cells `i−2 … i+1`, then
/// nodes `x_0 … x_4` (`i−2 … i+2`).
pub const LOCAL: usize = 9;
/// Partials over the [`LOCAL`] unknowns.
pub type Grad = [f64; LOCAL];

/// Slot of node `k` (0 … 4) in a [`Grad`].
pub const fn node(k: usize) -> usize {
    4 + k
}

/// The window's geometry: cell widths, `Δ_ref / Δ`, inverse centre spacings.
#[derive(Debug, Clone, Copy)]
pub struct WindowGeometry {
    width: [f64; 4],
    to_average: [f64; 4],
    inv: [f64; 3],
}

impl WindowGeometry {
    /// From the five node positions and the reference width `Δ_ref`.
    #[inline(always)]
    pub fn new(xs: &[f64; 5], dref: f64) -> Self {
        // plain loops throughout: `array::from_fn` closures were left out of line
        let (mut width, mut to_average, mut xc) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for k in 0..4 {
            width[k] = xs[k + 1] - xs[k];
            to_average[k] = (1.0 / width[k]) * dref;
            xc[k] = (xs[k] + xs[k + 1]) * 0.5;
        }
        let mut inv = [0.0; 3];
        for j in 0..3 {
            inv[j] = 1.0 / (xc[j + 1] - xc[j]);
        }
        WindowGeometry {
            width,
            to_average,
            inv,
        }
    }

    /// Inverse spacing of the centres of cells `i−1` and `i` (the free-surface slope's).
    pub fn inv_mid(&self) -> f64 {
        self.inv[1]
    }

    /// One layer's states at the node from its contents `q` of cells `i−2 … i+1`.
    #[inline(always)]
    pub fn layer(&self, limiter: Limiter, q: &[f64; 4]) -> LayerFace {
        let Self {
            width,
            to_average,
            inv,
        } = self;
        // averages; ∂w_k: Δ_ref/Δ_k on q_k, ±w_k/Δ_k on its nodes
        let (mut w, mut dw) = ([0.0; 4], [[0.0; LOCAL]; 4]);
        for k in 0..4 {
            w[k] = q[k] * to_average[k];
            let c = w[k] / width[k];
            dw[k][k] = to_average[k];
            dw[k][node(k)] = c;
            dw[k][node(k + 1)] = -c;
        }
        // divided differences (w_{k+1} − w_k) · inv_k and their partials; ∂inv_k from the
        // centre spacing (x_{k+2} − x_k)/2
        let (mut dd, mut ddd) = ([0.0; 3], [[0.0; LOCAL]; 3]);
        for k in 0..3 {
            let diff = w[k + 1] - w[k];
            dd[k] = diff * inv[k];
            for s in 0..LOCAL {
                ddd[k][s] = inv[k] * (dw[k + 1][s] - dw[k][s]);
            }
            let c = diff * 0.5 * inv[k] * inv[k];
            ddd[k][node(k)] += c;
            ddd[k][node(k + 2)] -= c;
        }
        // limited slopes of cells 1 and 2 from their backward and forward differences
        let (mut sigma, mut dsigma) = ([0.0; 2], [[0.0; LOCAL]; 2]);
        for c in 0..2 {
            let lim = limit(limiter, Dual::<2>::var(dd[c], 0), Dual::var(dd[c + 1], 1));
            sigma[c] = lim.v;
            for s in 0..LOCAL {
                dsigma[c][s] = lim.d[0] * ddd[c][s] + lim.d[1] * ddd[c + 1][s];
            }
        }
        let (h1, h2) = (width[1] * 0.5, width[2] * 0.5);
        let (mut dm, mut dp) = ([0.0; LOCAL], [0.0; LOCAL]);
        for s in 0..LOCAL {
            dm[s] = dw[1][s] + h1 * dsigma[0][s];
            dp[s] = dw[2][s] - h2 * dsigma[1][s];
        }
        dm[node(2)] += 0.5 * sigma[0];
        dm[node(1)] -= 0.5 * sigma[0];
        dp[node(3)] -= 0.5 * sigma[1];
        dp[node(2)] += 0.5 * sigma[1];
        let (mut m, mut p) = (w[1] + sigma[0] * h1, w[2] - sigma[1] * h2);
        // a state past the value across the node is cut back to it (`flux::within`)
        if within(m, w[1], w[2]) != m {
            (m, dm) = (w[2], dw[2]);
        }
        if within(p, w[2], w[1]) != p {
            (p, dp) = (w[1], dw[1]);
        }
        LayerFace {
            m,
            dm,
            p,
            dp,
            w1: w[1],
            w2: w[2],
            dslope: ddd[1],
        }
    }
}

/// One layer's limited states either side of the node, with their partials, and its part
/// of the free-surface slope.
#[derive(Debug, Clone, Copy)]
pub struct LayerFace {
    /// `w⁻` (from the cell behind the node) and its partials.
    pub m: f64,
    pub dm: Grad,
    /// `w⁺` and its partials.
    pub p: f64,
    pub dp: Grad,
    /// The averages of the cells either side of the node.
    pub w1: f64,
    pub w2: f64,
    /// Partials of this layer's part `(w2 − w1) · inv_mid` of the free-surface slope (the bed
    /// layer's alone is the bed slope's, needed when the density ratio is not 1).
    pub dslope: Grad,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::physics::flux::FaceStates;
    use crate::model::physics::real::Real;

    /// The generic path: averages from contents and nodes, then [`FaceStates::nonuniform`].
    fn generic<R: Real>(limiter: Limiter, q: &[[R; 4]; 2], xs: &[R; 5], dref: f64) -> [R; 6] {
        let mut w = [R::cst(0.0); 8];
        let mut xc = [R::cst(0.0); 4];
        let mut dx = [R::cst(0.0); 4];
        for k in 0..4 {
            let width = xs[k + 1] - xs[k];
            let inv = width.recip().scale(dref);
            w[2 * k] = q[0][k] * inv;
            w[2 * k + 1] = q[1][k] * inv;
            xc[k] = (xs[k] + xs[k + 1]).scale(0.5);
            dx[k] = width;
        }
        let st = FaceStates::nonuniform(limiter, &w, &xc, &dx);
        [st.um, st.lm, st.up, st.lp, st.s, st.sl]
    }

    #[test]
    fn hand_partials_are_the_generic_formula_s() {
        let xs = [-0.31, -0.2, -0.12, 0.01, 0.09];
        let dref = 0.1;
        // layers with both limiter branches, a sign change (minmod zero) and a film
        let cases = [
            [[0.3, 0.5, 0.62, 0.5], [1.0, 0.99, 0.97, 0.96]],
            [[0.3, 0.2, 0.62, 0.61], [0.7, 0.99, 1.2, 1.6]],
            [[1e-5, 1e-5, 1.2e-5, 0.4], [0.5, 0.49, 0.51, 0.5]],
        ];
        for limiter in [
            Limiter::Minmod { theta: 1.0 },
            Limiter::Minmod { theta: 1.5 },
            Limiter::Minmod { theta: 2.0 },
            Limiter::VanAlbada,
            Limiter::None,
        ] {
            for q in cases {
                // duals seeded with layer u's contents 0–3, layer l's 4–7, the nodes 8–12
                let qd: [[Dual<13>; 4]; 2] =
                    std::array::from_fn(|c| std::array::from_fn(|k| Dual::var(q[c][k], 4 * c + k)));
                let xd: [Dual<13>; 5] = std::array::from_fn(|k| Dual::var(xs[k], 8 + k));
                let exact = generic(limiter, &qd, &xd, dref);
                let geo = WindowGeometry::new(&xs, dref);
                let (u, l) = (geo.layer(limiter, &q[0]), geo.layer(limiter, &q[1]));
                let s = ((u.w2 + l.w2) - (u.w1 + l.w1)) * geo.inv_mid();
                // the bed slope (density ratio r ≠ 1): layer l's part of s alone
                let sl = (l.w2 - l.w1) * geo.inv_mid();
                // values to the bit: the same operations
                assert_eq!([u.m, l.m, u.p, l.p, s, sl], exact.map(|d| d.v));
                // partials of layer `c`'s quantity over the 13 seeds
                let spread = |g: &Grad, c: usize| {
                    let mut d = [0.0; 13];
                    for k in 0..4 {
                        d[4 * c + k] = g[k];
                    }
                    for k in 0..5 {
                        d[8 + k] = g[node(k)];
                    }
                    d
                };
                let ds: Vec<f64> = spread(&u.dslope, 0)
                    .iter()
                    .zip(spread(&l.dslope, 1))
                    .map(|(a, b)| a + b)
                    .collect();
                let hand = [
                    spread(&u.dm, 0).to_vec(),
                    spread(&l.dm, 1).to_vec(),
                    spread(&u.dp, 0).to_vec(),
                    spread(&l.dp, 1).to_vec(),
                    ds,
                    spread(&l.dslope, 1).to_vec(),
                ];
                for (name, (h, e)) in ["um", "lm", "up", "lp", "s", "sl"]
                    .iter()
                    .zip(hand.iter().zip(exact))
                {
                    let scale = e.d.iter().fold(1e-300f64, |a, b| a.max(b.abs()));
                    for k in 0..13 {
                        assert!(
                            (h[k] - e.d[k]).abs() <= 1e-14 * scale,
                            "{limiter:?} {q:?} {name} slot {k}: {} vs {}",
                            h[k],
                            e.d[k]
                        );
                    }
                }
            }
        }
    }
}
