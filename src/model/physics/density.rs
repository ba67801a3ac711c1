//! One side's fluxes when the liquid and the bed have different excess densities, the ratio
//! `r = Δρ_u / Δρ_l` (docs/theory/density-ratio.md, §§3 and 5.3), and the per-face test of
//! well-posedness (§6.6).
//!
//! With `X = r H_x` and `Y = (1 − r) h_l,x`, at depth `s` below the interface the bed carries
//! `P = r h_u + s` and `N = h_u X + s (X + Y)`, so its friction `μ = N/P` varies with depth and
//! the bed can yield over part of its thickness only. The fluxes are
//!
//! ```text
//! u_i = −3 ∫₀^{h_l} √P F(μ) ds,   Q_l = −3 ∫₀^{h_l} s √P F(μ) ds,   Q_u = h_u u_i − α h_u³ X.
//! ```
//!
//! `F_δ` (the smooth yield function of [`YieldFunction`]) has no elementary integral, so each of
//! its two terms `σ R(σμ − μ_s)` is integrated by 3-point Gauss–Legendre in `q = √P` on two
//! pieces split at a *soft* estimate of its yield point. Without δ the integrand is a
//! polynomial of degree ≤ 4 in `q` on each piece, so the rule is exact there; the split has no
//! branch or clip, so the result is C^∞ in the state and both gradients — what BDF's Newton
//! and the dual-number Jacobian need. Against an adaptive reference the error is at most
//! 1.2e-6 of the flux, below the size of the regularisation itself (§5.4).
//!
//! At `r = 1` this is (2.11)–(2.12) to round-off; the face flux keeps the paper's closed form
//! there ([`super::flux`]), so the default runs are unchanged to the bit.

use super::real::{Dual, Real};
use super::rheology::YieldFunction;

/// What one side's fluxes need: the yield law, α and `r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideParams {
    pub yield_fn: YieldFunction,
    pub alpha: f64,
    pub density_ratio: f64,
}

/// `R(a) = ½[a + √(a² + δ)]` and `R'(a)`, sharing one square root and free of cancellation for
/// `a < 0` (where `R ≈ δ/(4|a|)` is the bed's creep).
#[inline(always)]
fn smooth_max0_and_slope<R: Real>(a: R, delta: f64) -> (R, R) {
    let rt = (a * a + R::cst(delta)).sqrt();
    if a.re() >= 0.0 {
        (
            (a + rt).scale(0.5),
            (R::cst(1.0) + a * rt.recip()).scale(0.5),
        )
    } else {
        let inv = (rt - a).recip();
        (
            inv.scale(0.5 * delta),
            (inv * rt.recip()).scale(0.5 * delta),
        )
    }
}

/// Gauss–Legendre nodes and weights, 3 points on [−1, 1].
const GL_X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
const GL_W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];

/// One side's terms at state `(u, l) = (h_u, h_l)` and driving gradients `(x, y) = (X, Y)`:
/// `[G_u, G_l, ∂G_u/∂h_u, ∂G_l/∂h_l, ∂G_u/∂h_l, ∂G_l/∂h_u]`, the last four at fixed `(X, Y)`
/// for the Kurganov–Tadmor local speeds.
///
/// The four derivatives differentiate the integrand at fixed quadrature nodes (plus Leibniz's
/// term at the base, `∂/∂h_l ∫₀^{h_l} f ds = f(h_l)`), not the moving soft split, so they are
/// the flux's derivatives only to about 1e-3 of the largest (§5.3): ample for a numerical
/// viscosity, and the Jacobian is unaffected because the duals differentiate whatever this
/// computes.
#[inline]
pub fn side_terms<R: Real>(p: &SideParams, u: R, l: R, x: R, y: R) -> [R; 6] {
    let (u, l) = (u.pos(), l.pos());
    let (r, alpha) = (p.density_ratio, p.alpha);
    let (mu_s, delta) = (p.yield_fn.mu_s, p.yield_fn.delta);
    let g = x + y; // dN/ds, the bed's pressure gradient
    let zero = R::cst(0.0);
    if l.re() <= 0.0 {
        let gu = -(u * u * u * x).scale(alpha);
        return [gu, zero, -(u * u * x).scale(3.0 * alpha), zero, zero, zero];
    }
    let c = u.scale(r); // the liquid's weight on the bed, P(0)
    let (mut iu, mut il, mut du, mut dl) = (zero, zero, zero, zero);
    if c.re() <= 0.0 {
        // no liquid: μ = G through the column, and the integrals are elementary
        let f = p.yield_fn.eval(g);
        let l12 = l.pow12();
        iu = (l * l12 * f).scale(2.0 / 3.0); // ∫ √s F ds
        il = (l * l * l12 * f).scale(0.4); // ∫ s^{3/2} F ds
    } else {
        let p1 = c + l;
        let q0 = c.sqrt();
        let q1 = p1.sqrt();
        let mu0 = x.scale(1.0 / r); // μ at the interface: H_x
        let mu1 = (u * x + l * g) * p1.recip(); // μ at the base
        let n0 = u * x; // N(0)
                        // σ = ±1, one term each; with μ_s = 0, F = μ is one polynomial term (σ = 0), unsplit
        let terms: &[f64] = if mu_s == 0.0 { &[0.0] } else { &[1.0, -1.0] };
        for &sig in terms {
            let pieces: [(R, R, R, R); 2];
            let n_pieces;
            if sig == 0.0 {
                pieces = [(q0, q1, zero, l), (q1, q1, l, l)];
                n_pieces = 1;
            } else {
                // the soft split: the root of σN − μ_s P where it lies clear inside the
                // column, a smooth interpolation elsewhere
                let e0 = mu0.scale(sig) - R::cst(mu_s);
                let e1 = mu1.scale(sig) - R::cst(mu_s);
                let rho0 = (e0 * e0 + R::cst(delta)).sqrt();
                let rho1 = (e1 * e1 + R::cst(delta)).sqrt();
                let split = c * rho0 * (c * rho0 + p1 * rho1).recip() * l;
                let qs = (c + split).sqrt();
                pieces = [(q0, qs, zero, split), (qs, q1, split, l)];
                n_pieces = 2;
            }
            for &(qa, qb, sa, sb) in pieces.iter().take(n_pieces) {
                // q_b − q_a without cancellation
                let dq = (sb - sa) * (qa + qb).recip();
                for k in 0..3 {
                    let t = dq.scale(0.5 * (1.0 + GL_X[k]));
                    let q = qa + t;
                    let s = sa + t * (q + qa);
                    let q2 = q * q;
                    let mu = (n0 + g * s) * q2.recip();
                    let (fv, fp) = if sig == 0.0 {
                        (mu, R::cst(1.0))
                    } else {
                        let (rv, rp) = smooth_max0_and_slope(mu.scale(sig) - R::cst(mu_s), delta);
                        (rv.scale(sig), rp)
                    };
                    // ∫ √P F ds = ∫ 2 q² F dq
                    let w = dq.scale(GL_W[k]); // ½ Δq w_k, twice
                    let e = q2 * fv * w;
                    iu = iu + e;
                    il = il + s * e;
                    // ∂/∂h_u [√P F(N/P)] ds = [r F/2 + F'(X − r μ)] 2 dq
                    let h = (fv.scale(0.5 * r) + fp * (x - mu.scale(r))) * w;
                    du = du + h;
                    dl = dl + s * h;
                }
            }
        }
    }
    let ui = iu.scale(-3.0);
    let ql = il.scale(-3.0);
    let gu = u * ui - (u * u * u * x).scale(alpha);
    let fb = if c.re() <= 0.0 {
        p.yield_fn.eval(g)
    } else {
        p.yield_fn.eval((u * x + l * g) * (c + l).recip())
    };
    let sqb = (c + l).sqrt();
    let dui_dl = (sqb * fb).scale(-3.0);
    let dql_dl = (l * sqb * fb).scale(-3.0);
    let dgu_du = ui + u * du.scale(-3.0) - (u * u * x).scale(3.0 * alpha);
    [gu, ql, dgu_du, dql_dl, u * dui_dl, dl.scale(-3.0)]
}

/// The linearised system at one face (§6.6): whether it is backward-parabolic there, and the
/// smaller eigenvalue of the diffusion matrix `D` (`Q = −D ∂_x(h_u, h_l)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceTest {
    /// `r > 1` and the bed yields somewhere in the column: `det D < 0` exactly (without the
    /// regularisation), so one mode grows like `exp(|λ_min| k² t)`. The caller decides whether
    /// the column carries liquid (the flag is for liquid-covered columns).
    pub ill_posed: bool,
    /// `det D / λ_max` from the flux's own sensitivities (regularisation included): its size.
    pub lambda_min: f64,
}

/// The test of §6.6 at state `(h_u, h_l)` with the face's gradients `H_x`, `h_l,x`.
///
/// The flag is exact and cheap: since `μ(s)` is monotone in depth, the bed yields somewhere iff
/// it yields at one end, `max(|H_x|, |μ_base|) > μ_s`; `det D ∝ (1 − r)` wherever it yields.
/// A bare threshold on `λ_min` would not do: the δ-creep makes `λ_min` slightly negative on
/// columns rigid by a margin (down to −2.2e-7), so the flag decides and `λ_min` measures.
pub fn face_test(p: &SideParams, h_u: f64, h_l: f64, h_x: f64, h_lx: f64) -> FaceTest {
    let r = p.density_ratio;
    let (u, l) = (h_u.max(0.0), h_l.max(0.0));
    let ill_posed = ill_posed_flag(p, u, l, h_x, h_lx);
    // D from the side flux on duals seeded with (H_x, h_l,x)
    let hx = Dual::<2>::var(h_x, 0);
    let hl = Dual::<2>::var(h_lx, 1);
    let [gu, gl, ..] = side_terms(
        p,
        Dual::cst(u),
        Dual::cst(l),
        hx.scale(r),
        hl.scale(1.0 - r),
    );
    let d_uu = -gu.d[0];
    let d_ul = -(gu.d[0] + gu.d[1]);
    let d_lu = -gl.d[0];
    let d_ll = -(gl.d[0] + gl.d[1]);
    let det = d_uu * d_ll - d_ul * d_lu;
    let tr = d_uu + d_ll;
    let disc = (d_uu - d_ll) * (d_uu - d_ll) + 4.0 * d_ul * d_lu;
    let lambda_max = 0.5 * (tr + disc.max(0.0).sqrt());
    let lambda_min = if lambda_max > 0.0 {
        det / lambda_max
    } else {
        0.0
    };
    FaceTest {
        ill_posed,
        lambda_min,
    }
}

/// [`FaceTest::ill_posed`] alone, without `λ_min` (cheap enough for every face at every output):
/// `r > 1`, both layers present, and `max(|H_x|, |μ_base|) > μ_s` with
/// `μ_base = (r h_u H_x + h_l (r H_x + (1 − r) h_l,x)) / (r h_u + h_l)`.
pub fn ill_posed_flag(p: &SideParams, h_u: f64, h_l: f64, h_x: f64, h_lx: f64) -> bool {
    let r = p.density_ratio;
    if !(r > 1.0 && h_u > 0.0 && h_l > 0.0) {
        return false;
    }
    let mu_base = (r * h_u * h_x + h_l * (r * h_x + (1.0 - r) * h_lx)) / (r * h_u + h_l);
    h_x.abs().max(mu_base.abs()) > p.yield_fn.mu_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::physics::rheology::Powers;

    fn params(r: f64, mu_s: f64) -> SideParams {
        SideParams {
            yield_fn: YieldFunction { mu_s, delta: 1e-9 },
            alpha: 1.0,
            density_ratio: r,
        }
    }

    /// The 50 states of validation/density/flux_reference.csv (adaptive quadrature of the
    /// velocity profile, independent of this rule).
    pub(crate) fn reference_rows() -> Vec<std::collections::HashMap<String, f64>> {
        let text = include_str!("../../../validation/density/flux_reference.csv");
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        lines
            .map(|l| {
                head.iter()
                    .zip(l.split(','))
                    .filter_map(|(k, v)| Some((k.to_string(), v.parse::<f64>().ok()?)))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn matches_the_reference_quadrature() {
        let (mut worst_y, mut worst_r) = (0f64, 0f64);
        for row in reference_rows() {
            let v = |k: &str| row[k];
            let p = SideParams {
                yield_fn: YieldFunction {
                    mu_s: v("mu_s"),
                    delta: v("delta"),
                },
                alpha: v("alpha"),
                density_ratio: v("r"),
            };
            let (x, y) = (
                p.density_ratio * v("H_x"),
                (1.0 - p.density_ratio) * v("h_l_x"),
            );
            let [gu, gl, ..] = side_terms(&p, v("h_u"), v("h_l"), x, y);
            let ui = (gu + p.alpha * v("h_u").powi(3) * x) / v("h_u");
            let e = (ui - v("u_i")).abs().max((gl - v("Q_l")).abs());
            if v("yielded_fraction") > 0.0 {
                worst_y = worst_y.max(e / v("u_i").abs().max(v("Q_l").abs()));
            } else {
                worst_r = worst_r.max(e);
            }
            assert!((gu - v("Q_u")).abs() <= 2e-6 * v("Q_u").abs().max(1e-12));
        }
        assert!(worst_y < 2e-6 && worst_r < 1e-11, "{worst_y:e} {worst_r:e}");
    }

    #[test]
    fn r_one_is_the_paper_flux() {
        for &(u, l, hx, hlx, mu_s) in &[
            (0.5, 1.0, -0.5, 0.3, 0.25),
            (1e-5, 1.2, 0.3, -1.0, 0.25),
            (1.3, 0.2, 0.1, 0.4, 0.25),
            (0.7, 0.7, 0.6, 0.0, 0.0),
            (2.0, 1e-3, -0.9, 0.2, 0.35),
        ] {
            let p = params(1.0, mu_s);
            let [gu, gl, au, al, ..] = side_terms(&p, u, l, hx, 0.0 * hlx);
            let m = Powers::new(u, l);
            let f = p.yield_fn.eval(hx);
            let qu = -m.dragged() * f - m.viscous() * hx;
            let ql = -m.granular() * f;
            // (2.11) itself cancels on a thin bed under thick liquid (3e-10 at h_u = 2,
            // h_l = 1e-3), hence 1e-9 on Q_l
            assert!((gl - ql).abs() <= 1e-9 * ql.abs(), "{gl} {ql}");
            assert!((gu - qu).abs() <= 1e-13 * qu.abs(), "{gu} {qu}");
            // the local speeds are today's mobility derivatives
            let ju = -(m.dragged_du() * f + 3.0 * u * u * hx);
            let jl = -m.granular_dl() * f;
            assert!((au - ju).abs() <= 1e-9 * ju.abs().max(1e-12), "{au} {ju}");
            assert!((al - jl).abs() <= 1e-9 * jl.abs().max(1e-12), "{al} {jl}");
        }
    }

    #[test]
    fn derivatives_on_duals_match_finite_differences() {
        for &(u, l, hx, hlx) in &[
            (0.5, 1.0, 0.3, 0.1),
            (0.3, 0.8, -0.35, 0.9),
            (1e-5, 0.9, 0.4, 0.2),
            (0.8, 0.05, 0.6, -0.4),
            (0.2, 1.2, 0.1, -0.9),
        ] {
            for r in [0.5, 2.0] {
                for mu_s in [0.0, 0.25] {
                    let p = params(r, mu_s);
                    let w = [u, l, r * hx, (1.0 - r) * hlx];
                    let wd: [Dual<4>; 4] = std::array::from_fn(|i| Dual::var(w[i], i));
                    let out = side_terms(&p, wd[0], wd[1], wd[2], wd[3]);
                    for i in 0..4 {
                        let h = 1e-7 * w[i].abs().max(1e-2);
                        let (mut a, mut b) = (w, w);
                        a[i] += h;
                        b[i] -= h;
                        let fa = side_terms(&p, a[0], a[1], a[2], a[3]);
                        let fb = side_terms(&p, b[0], b[1], b[2], b[3]);
                        for j in 0..6 {
                            let fd = (fa[j] - fb[j]) / (2.0 * h);
                            let d = out[j].d[i];
                            assert!(
                                (d - fd).abs() < 1e-5 * (1.0 + d.abs()),
                                "{w:?} r={r} mu_s={mu_s} out {j} slot {i}: {d} vs {fd}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn no_nan_where_a_layer_vanishes() {
        let p = params(2.0, 0.25);
        for &(u, l) in &[
            (0.0, 1.0),
            (0.5, 0.0),
            (0.0, 0.0),
            (-1e-9, 1.0),
            (0.5, -1e-9),
        ] {
            let w = [u, l, 0.6, -0.2];
            let wd: [Dual<4>; 4] = std::array::from_fn(|i| Dual::var(w[i], i));
            for o in side_terms(&p, wd[0], wd[1], wd[2], wd[3]) {
                assert!(
                    o.v.is_finite() && o.d.iter().all(|d| d.is_finite()),
                    "{u} {l}"
                );
            }
        }
    }

    #[test]
    fn face_test_has_the_sign_of_one_minus_r() {
        // μ_s = 0, h_u = 0.5, h_l = 1, α = 1: λ_min of §6.4's table
        for (r, want) in [(0.5, 0.045117), (1.0, 0.0), (2.0, -0.095461)] {
            let t = face_test(&params(r, 0.0), 0.5, 1.0, 0.3, -0.1);
            assert!((t.lambda_min - want).abs() < 2e-6, "r = {r}: {t:?}");
            assert_eq!(t.ill_posed, r > 1.0);
        }
        // r = 2, μ_s = 0.25: a yielding base under a rigid top is flagged; a rigid column is
        // not, although the creep gives a tiny negative λ_min
        let p = params(2.0, 0.25);
        let partial = face_test(&p, 0.5, 1.0, 0.3, 0.1);
        assert!(
            partial.ill_posed && partial.lambda_min < -1e-3,
            "{partial:?}"
        );
        let rigid = face_test(&p, 0.5, 1.0, 0.1, 0.1);
        assert!(
            !rigid.ill_posed && rigid.lambda_min.abs() < 1e-6,
            "{rigid:?}"
        );
        // without liquid nothing is flagged, and r < 1 never is
        assert!(!face_test(&p, 0.0, 1.0, 0.5, 0.5).ill_posed);
        assert!(!face_test(&params(0.5, 0.25), 0.5, 1.0, 0.5, 0.5).ill_posed);
    }
}
