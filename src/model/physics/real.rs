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
}

impl Real for f64 {
    #[inline]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline]
    fn re(&self) -> f64 {
        *self
    }
    #[inline]
    fn scale(self, c: f64) -> Self {
        self * c
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn recip(self) -> Self {
        1.0 / self
    }
    #[inline]
    fn pow12(self) -> Self {
        self.max(0.0).sqrt()
    }
    #[inline]
    fn pow32(self) -> Self {
        let h = self.max(0.0);
        h * h.sqrt()
    }
    #[inline]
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
    #[inline]
    fn chain(self, v: f64, dv: f64) -> Self {
        let mut d = self.d;
        d.iter_mut().for_each(|x| *x *= dv);
        Dual { v, d }
    }
}

impl<const K: usize> Add for Dual<K> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        d.iter_mut().zip(o.d).for_each(|(a, b)| *a += b);
        Dual { v: self.v + o.v, d }
    }
}

impl<const K: usize> Sub for Dual<K> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        let mut d = self.d;
        d.iter_mut().zip(o.d).for_each(|(a, b)| *a -= b);
        Dual { v: self.v - o.v, d }
    }
}

impl<const K: usize> Mul for Dual<K> {
    type Output = Self;
    #[inline]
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
    #[inline]
    fn neg(self) -> Self {
        self.chain(-self.v, -1.0)
    }
}

impl<const K: usize> Real for Dual<K> {
    #[inline]
    fn cst(v: f64) -> Self {
        Dual { v, d: [0.0; K] }
    }
    #[inline]
    fn re(&self) -> f64 {
        self.v
    }
    #[inline]
    fn scale(self, c: f64) -> Self {
        self.chain(self.v * c, c)
    }
    #[inline]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline]
    fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r)
    }
    #[inline]
    fn pow12(self) -> Self {
        if self.v <= 0.0 {
            return Self::cst(0.0);
        }
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline]
    fn pow32(self) -> Self {
        if self.v <= 0.0 {
            return Self::cst(0.0);
        }
        let r = self.v.sqrt();
        self.chain(self.v * r, 1.5 * r)
    }
    #[inline]
    fn pow52(self) -> Self {
        if self.v <= 0.0 {
            return Self::cst(0.0);
        }
        let r = self.v.sqrt();
        self.chain(self.v * self.v * r, 2.5 * self.v * r)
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
