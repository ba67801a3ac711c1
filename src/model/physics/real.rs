//! One flux formula, two number types: `f64` for the right-hand side and [`Dual`] for its
//! Jacobian.
//!
//! The face flux is written once, generically over [`Real`]. Evaluated on `f64` it is the
//! right-hand side; evaluated on `Dual<K>` (forward-mode differentiation, seeded with the `K`
//! local unknowns of the face stencil) it returns the same value together with its exact partial
//! derivatives. The Jacobian is therefore the analytic Jacobian of exactly the discrete
//! right-hand side — branch by branch, including the limiter and the yield regularisation — with
//! no truncation error, which the finite-difference tests confirm.

use std::ops::{Add, Mul, Neg, Sub};

/// The arithmetic the flux formulas need.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// A constant (zero derivative).
    fn cst(v: f64) -> Self;
    /// The value, without derivatives (used for branch decisions).
    fn re(&self) -> f64;
    /// `self * c` for a constant `c`.
    fn scale(self, c: f64) -> Self;
    /// `√self` for `self > 0`.
    fn sqrt(self) -> Self;
    /// `1 / self` for `self ≠ 0`.
    fn recip(self) -> Self;
    /// `max(self, 0)^{1/2}` (zero, with zero slope, at and below 0).
    fn pow12(self) -> Self;
    /// `max(self, 0)^{3/2}`, with derivative `1.5 √max(self,0)` (finite at 0).
    fn pow32(self) -> Self;
    /// `max(self, 0)^{5/2}`, with derivative `2.5 max(self,0)^{3/2}`.
    fn pow52(self) -> Self;
    /// `max(self, 0)`: negative values (only ever reached inside a Newton iteration) count
    /// as empty layers.
    fn pos(self) -> Self {
        if self.re() > 0.0 {
            self
        } else {
            Self::cst(0.0)
        }
    }
    /// `|self|`.
    fn abs(self) -> Self {
        if self.re() < 0.0 {
            -self
        } else {
            self
        }
    }
    /// `kernel` at `x`. Plain numbers evaluate it directly; a `Dual<K>` wider than `M`
    /// evaluates it on `Dual<M>` seeded with `x`'s values and chains the `M` partials to its
    /// own `K` (the same exact derivatives, at the cost of `M`-wide instead of `K`-wide dual
    /// arithmetic inside the kernel).
    #[inline(always)]
    fn apply<const M: usize, const P: usize>(
        kernel: &impl Kernel<M, P>,
        x: [Self; M],
    ) -> [Self; P] {
        kernel.eval(x)
    }
}

/// A function of `M` numbers with `P` results, written once for any [`Real`]: the unit that
/// [`Real::apply`] differentiates on its own narrow duals.
pub trait Kernel<const M: usize, const P: usize> {
    fn eval<R: Real>(&self, x: [R; M]) -> [R; P];
}

impl Real for f64 {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn scale(self, c: f64) -> Self {
        self * c
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        1.0 / self
    }
    #[inline(always)]
    fn pow12(self) -> Self {
        self.max(0.0).sqrt()
    }
    #[inline(always)]
    fn pow32(self) -> Self {
        let h = self.max(0.0);
        h * h.sqrt()
    }
    #[inline(always)]
    fn pow52(self) -> Self {
        let h = self.max(0.0);
        h * h * h.sqrt()
    }
}

/// A value with its gradient with respect to `K` seeded unknowns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const K: usize> {
    pub v: f64,
    pub d: [f64; K],
}

impl<const K: usize> Dual<K> {
    /// The `i`-th unknown, with value `v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut d = [0.0; K];
        d[i] = 1.0;
        Dual { v, d }
    }
    #[inline(always)]
    fn chain(self, v: f64, dv: f64) -> Self {
        let mut d = self.d;
        d.iter_mut().for_each(|x| *x *= dv);
        Dual { v, d }
    }
}

impl<const K: usize> Add for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        d.iter_mut().zip(o.d).for_each(|(a, b)| *a += b);
        Dual { v: self.v + o.v, d }
    }
}

impl<const K: usize> Sub for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let mut d = self.d;
        d.iter_mut().zip(o.d).for_each(|(a, b)| *a -= b);
        Dual { v: self.v - o.v, d }
    }
}

impl<const K: usize> Mul for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; K];
        for ((x, a), b) in d.iter_mut().zip(self.d).zip(o.d) {
            *x = a * o.v + self.v * b;
        }
        Dual { v: self.v * o.v, d }
    }
}

impl<const K: usize> Neg for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.chain(-self.v, -1.0)
    }
}

impl<const K: usize> Real for Dual<K> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        Dual { v, d: [0.0; K] }
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn scale(self, c: f64) -> Self {
        self.chain(self.v * c, c)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r)
    }
    #[inline(always)]
    fn pow12(self) -> Self {
        if self.v <= 0.0 {
            return Self::cst(0.0);
        }
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline(always)]
    fn pow32(self) -> Self {
        if self.v <= 0.0 {
            return Self::cst(0.0);
        }
        let r = self.v.sqrt();
        self.chain(self.v * r, 1.5 * r)
    }
    #[inline(always)]
    fn pow52(self) -> Self {
        if self.v <= 0.0 {
            return Self::cst(0.0);
        }
        let r = self.v.sqrt();
        self.chain(self.v * self.v * r, 2.5 * self.v * r)
    }
    #[inline(always)]
    fn apply<const M: usize, const P: usize>(
        kernel: &impl Kernel<M, P>,
        x: [Self; M],
    ) -> [Self; P] {
        if K <= M {
            return kernel.eval(x);
        }
        // plain loops: `array::from_fn` closures were left out of line in the hot path
        let mut seeds = [Dual::<M>::cst(0.0); M];
        for (m, (s, xm)) in seeds.iter_mut().zip(&x).enumerate() {
            s.v = xm.v;
            s.d[m] = 1.0;
        }
        let inner = kernel.eval(seeds);
        let mut out = [Self::cst(0.0); P];
        for (o, ip) in out.iter_mut().zip(&inner) {
            o.v = ip.v;
            for (xm, &g) in x.iter().zip(&ip.d) {
                if g != 0.0 {
                    o.d.iter_mut().zip(xm.d).for_each(|(a, b)| *a += g * b);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-6 * x.abs().max(1e-3);
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn dual_derivatives_match_finite_differences() {
        for &x in &[0.3, 1.0, 2.7] {
            let d = Dual::<1>::var(x, 0);
            let g = |v: Dual<1>| {
                (v * v - v.scale(3.0)).pow32() + v.pow52() + (v * v).sqrt() + v.recip() + v.pow12()
            };
            let gf = |v: f64| {
                (v * v - 3.0 * v).pow32() + v.pow52() + (v * v).sqrt() + 1.0 / v + v.sqrt()
            };
            assert!((g(d).v - gf(x)).abs() < 1e-14);
            assert!((g(d).d[0] - fd(gf, x)).abs() < 1e-6 * (1.0 + fd(gf, x).abs()));
        }
    }

    /// `(x y^{3/2} + 1/x, x − y)` of two inputs.
    struct Two;
    impl Kernel<2, 2> for Two {
        fn eval<R: Real>(&self, [x, y]: [R; 2]) -> [R; 2] {
            [x * y.pow32() + x.recip(), x - y]
        }
    }

    #[test]
    fn apply_chains_narrow_duals_to_the_same_derivatives() {
        // inputs that are functions of three unknowns: chained through Dual<2> and directly on
        // Dual<3>, the values and all six partials agree to round-off
        let u: [Dual<3>; 3] = std::array::from_fn(|i| Dual::var([0.7, 1.3, 0.4][i], i));
        let x = u[0] * u[1] + u[2].scale(2.0);
        let y = u[1].pow12() - u[2] * u[2];
        let chained = Dual::<3>::apply(&Two, [x, y]);
        let direct = Two.eval([x, y]);
        for p in 0..2 {
            assert!((chained[p].v - direct[p].v).abs() < 1e-15);
            for k in 0..3 {
                assert!((chained[p].d[k] - direct[p].d[k]).abs() < 1e-14, "{p} {k}");
            }
        }
        assert_eq!(f64::apply(&Two, [x.v, y.v])[0], direct[0].v);
    }

    #[test]
    fn fractional_powers_are_zero_with_zero_slope_below_zero() {
        let d = Dual::<1>::var(-0.5, 0);
        assert_eq!(d.pow32(), Dual::cst(0.0));
        assert_eq!(d.pow52(), Dual::cst(0.0));
        assert_eq!((-0.5f64).pow32(), 0.0);
        let z = Dual::<1>::var(0.0, 0);
        assert!(z.pow32().d[0].is_finite());
    }
}
