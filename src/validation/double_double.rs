//! Double-double arithmetic (about 32 significant digits): the independent oracle of the
//! Jacobian check.
//!
//! The analytic Jacobian is the flux formula evaluated on dual numbers, so checking it
//! against finite differences of the same formula in `f64` is limited by `f64`: where a face
//! slope sits inside the yield transition (width √δ), no step is both small enough for the
//! truncation error and large enough for round-off. Evaluated in double-double, a central
//! difference with a step of 1e-12 has a round-off of ~1e-20 and a truncation error of
//! ~1e-12 even for δ = 1e-9 on Δx = 0.1, so a disagreement with the analytic Jacobian above
//! that level would be a wrong derivative, not a numerical artefact.
//!
//! The algorithms are Dekker's and Knuth's error-free transformations (two-sum, and two-product
//! by fused multiply–add) with one Newton correction for `1/x` and `√x`.

use crate::model::physics::real::Real;
use std::ops::{Add, Mul, Neg, Sub};

/// `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoubleDouble {
    pub hi: f64,
    pub lo: f64,
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> DoubleDouble {
    let s = a + b;
    DoubleDouble {
        hi: s,
        lo: b - (s - a),
    }
}

impl DoubleDouble {
    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

impl From<f64> for DoubleDouble {
    fn from(v: f64) -> Self {
        DoubleDouble { hi: v, lo: 0.0 }
    }
}

impl Add for DoubleDouble {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let r = quick_two_sum(s, e + t);
        quick_two_sum(r.hi, r.lo + f)
    }
}

impl Neg for DoubleDouble {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        DoubleDouble {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for DoubleDouble {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

impl Mul for DoubleDouble {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p);
        quick_two_sum(p, e + (self.hi * o.lo + self.lo * o.hi))
    }
}

impl Real for DoubleDouble {
    fn cst(v: f64) -> Self {
        v.into()
    }
    fn re(&self) -> f64 {
        self.hi
    }
    fn scale(self, c: f64) -> Self {
        self * Self::from(c)
    }
    fn sqrt(self) -> Self {
        if self.hi <= 0.0 {
            return Self::from(0.0);
        }
        // s + (x − s²) / (2s)
        let s = Self::from(self.hi.sqrt());
        s + (self - s * s).scale(0.5 / s.hi)
    }
    fn recip(self) -> Self {
        // q + q (1 − x q)
        let q = Self::from(1.0 / self.hi);
        q + q * (Self::from(1.0) - self * q)
    }
    fn pow12(self) -> Self {
        self.pos().sqrt()
    }
    fn pow32(self) -> Self {
        let h = self.pos();
        h * h.sqrt()
    }
    fn pow52(self) -> Self {
        let h = self.pos();
        h * h * h.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dd(v: f64) -> DoubleDouble {
        v.into()
    }

    #[test]
    fn arithmetic_carries_about_32_digits() {
        // (1 + 2^-60) − 1 is lost in f64 and kept here
        let tiny = 2f64.powi(-60);
        assert_eq!(((dd(1.0) + dd(tiny)) - dd(1.0)).to_f64(), tiny);
        // √2 · √2 − 2 and 3 · (1/3) − 1 vanish to ~1e-31
        let r2 = dd(2.0).sqrt();
        assert!((r2 * r2 - dd(2.0)).to_f64().abs() < 1e-30);
        let third = dd(3.0).recip();
        assert!((third * dd(3.0) - dd(1.0)).to_f64().abs() < 1e-31);
        assert!(((dd(1.0) * dd(7.0).recip()).to_f64() - 1.0 / 7.0).abs() < 1e-17);
        // fractional powers
        let x = dd(2.25);
        assert!((x.pow32() - dd(3.375)).to_f64().abs() < 1e-30);
        assert!((x.pow52() - dd(7.59375)).to_f64().abs() < 1e-29);
        assert_eq!(dd(-1.0).pow32().to_f64(), 0.0);
    }
}
