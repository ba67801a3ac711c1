//! The granular yield function and the layer mobilities of the dimensionless model
//! (Hinton & Slim 2023, eqs 2.7, 2.11, 2.12, A1).

use super::real::Real;

/// Regularised yield function `F(s)` of the free-surface slope `s = ∂H/∂x`.
///
/// The paper's (2.7) is `F(s) = sgn(s) max(0, |s| − μ_s)`, regularised in (A1) by replacing
/// `max(0, a)` with `R(a) = ½[a + √(a² + δ)]`. Taken literally, `sgn(s) R(|s| − μ_s)` jumps by
/// `≈ δ/(2μ_s)` at `s = 0` — exactly where the flat film and pond sit — so Newton would see a
/// discontinuous right-hand side there. levee uses the odd, C^∞ form
///
/// ```text
/// F_δ(s) = R(s − μ_s) − R(−s − μ_s),
/// ```
///
/// which differs from (A1) by at most `δ / (4 μ_s)` for every `s` (1e-9 at the defaults) and
/// reduces to (A1) away from `s = 0`. For `μ_s = 0` there is no yield: `F(s) = s` exactly.
///
/// `R(a)` is evaluated as `½δ / (√(a²+δ) − a)` for `a < 0` to avoid cancellation in the rigid
/// branch, where its value (≈ δ/(4|a|)) is what makes the bed creep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YieldFunction {
    pub mu_s: f64,
    pub delta: f64,
}

impl YieldFunction {
    /// `F_δ(s)`.
    #[inline]
    pub fn eval<R: Real>(&self, s: R) -> R {
        if self.mu_s == 0.0 {
            return s;
        }
        self.smooth_max0(s - R::cst(self.mu_s)) - self.smooth_max0(-s - R::cst(self.mu_s))
    }

    /// Width in slope `s` over which `F_δ` switches between rigid and yielded (`√δ`), or `None`
    /// when there is no yield stress (`μ_s = 0`: `F(s) = s`, nothing switches).
    pub fn transition_width(&self) -> Option<f64> {
        (self.mu_s > 0.0).then(|| self.delta.sqrt())
    }

    /// `R(a) = ½[a + √(a² + δ)]`, cancellation-free.
    #[inline]
    fn smooth_max0<R: Real>(&self, a: R) -> R {
        let r = (a * a + R::cst(self.delta)).sqrt();
        if a.re() >= 0.0 {
            (a + r).scale(0.5)
        } else {
            (r - a).recip().scale(0.5 * self.delta)
        }
    }
}

/// The powers of one state `(h_u, h_l)` (each clamped at zero) that the mobilities share,
/// computed once: a face side needs five mobilities, which otherwise took nine square roots.
#[derive(Debug, Clone, Copy)]
pub struct Powers<R> {
    u: R,
    l: R,
    h: R,
    h12: R,
    h32: R,
    u32: R,
    u52: R,
}

impl<R: Real> Powers<R> {
    #[inline(always)]
    pub fn new(u: R, l: R) -> Self {
        let (u, l) = (u.pos(), l.pos());
        let h = u + l;
        let (h12, u12) = (h.pow12(), u.pow12());
        Powers {
            u,
            l,
            h,
            h12,
            h32: h * h12,
            u32: u * u12,
            u52: u * u * u12,
        }
    }

    /// Granular mobility `M_l = (2/5)[H^{3/2}(3h_l − 2h_u) + 2h_u^{5/2}]`, so that
    /// `Q_l = −M_l F(∂H/∂x)` (2.11). `M_l ≥ 0` with `M_l = O(h_l²)` as `h_l → 0`; the two
    /// terms cancel there, so the rounded value is clamped at zero (a negative mobility would
    /// push grains up the slope).
    #[inline(always)]
    pub fn granular(&self) -> R {
        let Powers { u, l, h32, u52, .. } = *self;
        (h32 * (l.scale(3.0) - u.scale(2.0)) + u52.scale(2.0))
            .scale(0.4)
            .pos()
    }

    /// `∂M_l/∂h_l = (2/5)[(3/2)H^{1/2}(3h_l − 2h_u) + 3H^{3/2}]`.
    #[inline(always)]
    pub fn granular_dl(&self) -> R {
        let Powers { u, l, h12, h32, .. } = *self;
        (h12 * (l.scale(3.0) - u.scale(2.0)).scale(1.5) + h32.scale(3.0)).scale(0.4)
    }

    /// `∂M_l/∂h_u = (2/5)[(3/2)H^{1/2}(3h_l − 2h_u) − 2H^{3/2} + 5h_u^{3/2}]` (≥ 0: more
    /// liquid loads the grains more), the coupling of the granular flux to the liquid layer.
    #[inline(always)]
    pub fn granular_du(&self) -> R {
        let Powers {
            u,
            l,
            h12,
            h32,
            u32,
            ..
        } = *self;
        (h12 * (l.scale(3.0) - u.scale(2.0)).scale(1.5) - h32.scale(2.0) + u32.scale(5.0))
            .scale(0.4)
    }

    /// Mobility of the liquid dragged by the yielded grains, `M_g = 2[H^{3/2}h_u − h_u^{5/2}]`,
    /// so that `Q_u = −M_g F(∂H/∂x) − α h_u³ ∂H/∂x` (2.12). Evaluated as
    /// `2 h_u h_l (H² + H h_u + h_u²) / (H^{3/2} + h_u^{3/2})`, the same quantity without the
    /// cancellation of `H^{3/2} − h_u^{3/2}` on a thin bed: exactly zero at `h_l = 0`.
    #[inline(always)]
    pub fn dragged(&self) -> R {
        let Powers {
            u, l, h, h32, u32, ..
        } = *self;
        let den = h32 + u32;
        if den.re() <= 0.0 {
            return R::cst(0.0);
        }
        (u * l * (h * h + h * u + u * u) * den.recip()).scale(2.0)
    }

    /// `∂M_g/∂h_u = 2[(3/2)H^{1/2}h_u + H^{3/2} − (5/2)h_u^{3/2}]`.
    #[inline(always)]
    pub fn dragged_du(&self) -> R {
        let Powers {
            u, h12, h32, u32, ..
        } = *self;
        (h12 * u.scale(1.5) + h32 - u32.scale(2.5)).scale(2.0)
    }

    /// `∂M_g/∂h_l = 3H^{1/2}h_u` (≥ 0), the coupling of the dragged liquid flux to the bed.
    #[inline(always)]
    pub fn dragged_dl(&self) -> R {
        (self.h12 * self.u).scale(3.0)
    }

    /// Viscous mobility of the liquid, `h_u³` (times α in the flux).
    #[inline(always)]
    pub fn viscous(&self) -> R {
        self.u * self.u * self.u
    }

    /// `h_u` clamped at zero.
    #[inline(always)]
    pub fn u(&self) -> R {
        self.u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::physics::real::Dual;

    fn fd(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-7 * x.abs().max(1e-2);
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn yield_function_is_odd_and_close_to_a1() {
        let f = YieldFunction {
            mu_s: 0.25,
            delta: 1e-9,
        };
        for &s in &[
            -2.0, -0.3, -0.25, -0.1, 0.0, 1e-6, 0.1, 0.24, 0.25, 0.26, 1.0,
        ] {
            let a = f64::abs(s) - 0.25;
            let a1 = f64::signum(s) * 0.5 * (a + (a * a + 1e-9).sqrt());
            let a1 = if s == 0.0 { 0.0 } else { a1 };
            assert!(
                (f.eval(s) - a1).abs() <= 1e-9 / (4.0 * 0.25) * 1.0001,
                "s = {s}"
            );
            assert_eq!(f.eval(-s), -f.eval(s));
        }
        // rigid branch: tiny positive creep, no cancellation to zero or negative
        assert!(f.eval(0.1) > 0.0 && f.eval(0.1) < 1e-8);
    }

    #[test]
    fn no_yield_when_mu_s_is_zero() {
        let f = YieldFunction {
            mu_s: 0.0,
            delta: 1e-9,
        };
        assert_eq!(f.eval(0.3), 0.3);
        assert_eq!(f.eval(-1e-12), -1e-12);
    }

    #[test]
    fn mobility_derivatives_match_finite_differences() {
        for &(u, l) in &[(0.5, 1.0), (1e-5, 1.2), (1.3, 0.2), (0.7, 0.7)] {
            let dl = Powers::new(u, l).granular_dl();
            assert!((dl - fd(|l| Powers::new(u, l).granular(), l)).abs() < 1e-6 * (1.0 + dl.abs()));
            let du = Powers::new(u, l).dragged_du();
            assert!((du - fd(|u| Powers::new(u, l).dragged(), u)).abs() < 1e-6 * (1.0 + du.abs()));
            let lu = Powers::new(u, l).granular_du();
            assert!((lu - fd(|u| Powers::new(u, l).granular(), u)).abs() < 1e-6 * (1.0 + lu.abs()));
            let gl = Powers::new(u, l).dragged_dl();
            assert!((gl - fd(|l| Powers::new(u, l).dragged(), l)).abs() < 1e-6 * (1.0 + gl.abs()));
        }
        let f = YieldFunction {
            mu_s: 0.25,
            delta: 1e-9,
        };
        for &s in &[-0.5, -0.25001, 0.1, 0.2499, 0.25, 0.3] {
            let d = f.eval(Dual::<1>::var(s, 0)).d[0];
            let e = fd(|s| f.eval(s), s);
            assert!(
                (d - e).abs() < 1e-5 * (1.0 + d.abs()),
                "s = {s}: {d} vs {e}"
            );
        }
    }

    #[test]
    fn mobilities_are_non_negative() {
        for &u in &[0.0, 1e-5, 0.1, 1.0, 3.0] {
            for &l in &[0.0, 1e-3, 0.5, 1.0, 2.0] {
                assert!(Powers::new(u, l).granular() >= -1e-15, "u={u} l={l}");
                assert!(Powers::new(u, l).dragged() >= -1e-15, "u={u} l={l}");
                // the couplings too: the flux Jacobian's off-diagonal product is ≥ 0
                assert!(Powers::new(u, l).granular_du() >= -1e-15, "u={u} l={l}");
                assert!(Powers::new(u, l).dragged_dl() >= 0.0, "u={u} l={l}");
            }
        }
    }
}
