//! The similarity solutions of Huppert (1982) for a viscous current on a rigid bed,
//! planar and axisymmetric.
//!
//! Where the bed never yields (|∂H/∂x| < μ_s everywhere) the granular layer stays flat and
//! the liquid obeys `h_t = α (h³ h_x)_x` (flux `−α h_u³ ∂H/∂x`, eq. 2.12 with F = 0). With
//! `∫ h dx = V` (both sides) the solution from a point release is
//!
//! ```text
//! h(x, t) = (V² / (α t))^{1/5} (3/10)^{1/3} (η_f² − η²)_+^{1/3},   η = x / (α V³ t)^{1/5},
//! ```
//!
//! found by substituting `h = t^{-1/5} F(η)`: `(F³F')' = −(ηF)'/5`, so `F²F' = −η/5` and
//! `F³ = (3/10)(η_f² − η²)`. Volume fixes `η_f = [(3/10)^{1/3} B]^{−3/5} ≈ 0.9313`, with
//! `B = ∫_{−1}^{1} (1 − u²)^{1/3} du = B(1/2, 4/3) ≈ 1.6826`; the front is
//! `x_f = η_f (α V³ t)^{1/5}`.
//!
//! On a radius, `h_t = (α/r)(r h³ h_r)_r` with `2π ∫ h r dr = V`: `h = (V/(α t))^{1/4} F(η)`,
//! `η = r / (α V³ t)^{1/8}`, gives `(ηF³F')' = −(η²F)'/8`, so `F²F' = −η/8` and
//! `F³ = (3/16)(η_N² − η²)`; volume fixes `2π (3/16)^{1/3} (3/8) η_N^{8/3} = 1`,
//! `η_N = [(4/(3π)) (16/3)^{1/3}]^{3/8} ≈ 0.8942` — Huppert's (1982, eq. 3.11) constant
//! 0.894 of `r_N = 0.894 (g q³ t / 3ν)^{1/8}` (his `g/3ν` is our `α`, his `q` our `V`): the
//! front `r_N = η_N (α V³ t)^{1/8}` and the profile `h ∝ (1 − (r/r_N)²)^{1/3}`.

use crate::model::grid::Geometry;

/// `B = ∫_{−1}^{1} (1 − u²)^{1/3} du`, by Simpson's rule on `u = sin θ` (smooth integrand).
pub fn beta_integral() -> f64 {
    let n = 4000;
    let h = std::f64::consts::PI / n as f64;
    let f = |k: usize| {
        let th = -std::f64::consts::FRAC_PI_2 + k as f64 * h;
        th.cos().max(0.0).powf(5.0 / 3.0)
    };
    let mut s = f(0) + f(n);
    for k in 1..n {
        s += f(k) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The similarity solution of volume `volume` for viscosity ratio `alpha`, on a line or a
/// radius.
#[derive(Debug, Clone, Copy)]
pub struct Huppert {
    pub volume: f64,
    pub alpha: f64,
    pub geometry: Geometry,
    /// `η_f` (planar) or `η_N` (axisymmetric).
    pub eta_f: f64,
}

impl Huppert {
    /// The planar solution.
    pub fn new(volume: f64, alpha: f64) -> Self {
        Self::in_geometry(volume, alpha, Geometry::Planar)
    }

    /// The solution in `geometry`.
    pub fn in_geometry(volume: f64, alpha: f64, geometry: Geometry) -> Self {
        let eta_f = match geometry {
            Geometry::Planar => (0.3f64.cbrt() * beta_integral()).powf(-0.6),
            Geometry::Axisymmetric => {
                (4.0 / (3.0 * std::f64::consts::PI) * (16.0f64 / 3.0).cbrt()).powf(0.375)
            }
        };
        Huppert {
            volume,
            alpha,
            geometry,
            eta_f,
        }
    }
    /// `c³` of `F³ = c³ (η_f² − η²)`.
    fn c3(&self) -> f64 {
        match self.geometry {
            Geometry::Planar => 0.3,
            Geometry::Axisymmetric => 3.0 / 16.0,
        }
    }
    fn length(&self, t: f64) -> f64 {
        let e = match self.geometry {
            Geometry::Planar => 0.2,
            Geometry::Axisymmetric => 0.125,
        };
        (self.alpha * self.volume.powi(3) * t).powf(e)
    }
    /// Thickness scale `h / F`.
    fn scale(&self, t: f64) -> f64 {
        match self.geometry {
            Geometry::Planar => (self.volume * self.volume / (self.alpha * t)).powf(0.2),
            Geometry::Axisymmetric => (self.volume / (self.alpha * t)).powf(0.25),
        }
    }
    /// Front position at time `t`.
    pub fn front(&self, t: f64) -> f64 {
        self.eta_f * self.length(t)
    }
    /// Thickness at `x`, `t`.
    pub fn h(&self, x: f64, t: f64) -> f64 {
        let eta = x / self.length(t);
        let f3 = self.c3() * (self.eta_f * self.eta_f - eta * eta).max(0.0);
        self.scale(t) * f3.cbrt()
    }
    /// Where the thickness equals `theta` (> 0, below the centre height), `x > 0`.
    pub fn position_of(&self, theta: f64, t: f64) -> f64 {
        let f3 = (theta / self.scale(t)).powi(3) / self.c3();
        (self.eta_f * self.eta_f - f3).max(0.0).sqrt() * self.length(t)
    }
    /// Cell averages on cells centred at `x` of width `dx` (16-point midpoint rule; on a
    /// radius weighted by `r`, the average over the annulus).
    pub fn cell_averages(&self, x: &[f64], dx: f64, t: f64) -> Vec<f64> {
        let m = 16;
        x.iter()
            .map(|&xc| {
                let pts = (0..m).map(|k| xc - 0.5 * dx + (k as f64 + 0.5) * dx / m as f64);
                let w = |p: f64| self.geometry.face_area(p);
                let num: f64 = pts.clone().map(|p| w(p) * self.h(p, t)).sum();
                num / pts.map(w).sum::<f64>()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_solution_has_its_volume_and_front() {
        let e = Huppert::new(1.7, 2.0);
        assert!((beta_integral() - 1.682_6).abs() < 1e-3);
        let t = 3.0;
        let xf = e.front(t);
        let n = 20000;
        let dx = 2.0 * xf / n as f64;
        let v: f64 = (0..n)
            .map(|k| e.h(-xf + (k as f64 + 0.5) * dx, t) * dx)
            .sum();
        assert!((v - 1.7).abs() < 1e-4, "volume {v}");
        assert_eq!(e.h(1.0001 * xf, t), 0.0);
        let x = e.position_of(0.05, t);
        assert!((e.h(x, t) - 0.05).abs() < 1e-12);
        // residual of h_t = α (h³ h_x)_x at an interior point
        let (x, dt, d) = (0.3 * xf, 1e-4, 1e-3);
        let ht = (e.h(x, t + dt) - e.h(x, t - dt)) / (2.0 * dt);
        let q = |x: f64| e.h(x, t).powi(3) * (e.h(x + d, t) - e.h(x - d, t)) / (2.0 * d);
        let rhs = 2.0 * (q(x + d) - q(x - d)) / (2.0 * d);
        assert!(
            (ht - rhs).abs() < 1e-4 * ht.abs().max(1e-3),
            "{ht} vs {rhs}"
        );
    }

    #[test]
    fn axisymmetric_solution_has_its_volume_front_and_equation() {
        let e = Huppert::in_geometry(1.3, 0.7, Geometry::Axisymmetric);
        // Huppert (1982): r_N = 0.894 (g q³ t / 3ν)^{1/8}
        assert!((e.eta_f - 0.894).abs() < 5e-4, "{}", e.eta_f);
        let t = 2.0;
        let rn = e.front(t);
        let n = 20000;
        let dr = rn / n as f64;
        let v: f64 = (0..n)
            .map(|k| {
                let r = (k as f64 + 0.5) * dr;
                2.0 * std::f64::consts::PI * r * e.h(r, t) * dr
            })
            .sum();
        assert!((v - 1.3).abs() < 1e-4, "volume {v}");
        assert_eq!(e.h(1.0001 * rn, t), 0.0);
        // profile (1 − (r/r_N)²)^{1/3}
        let ratio = e.h(0.6 * rn, t) / e.h(0.0, t);
        assert!((ratio - (1.0f64 - 0.36).cbrt()).abs() < 1e-12);
        let r = e.position_of(0.05, t);
        assert!((e.h(r, t) - 0.05).abs() < 1e-12);
        // residual of h_t = (α/r) (r h³ h_r)_r
        let (r, dt, d) = (0.4 * rn, 1e-4, 1e-3);
        let ht = (e.h(r, t + dt) - e.h(r, t - dt)) / (2.0 * dt);
        let q = |r: f64| r * e.h(r, t).powi(3) * (e.h(r + d, t) - e.h(r - d, t)) / (2.0 * d);
        let rhs = 0.7 * (q(r + d) - q(r - d)) / (2.0 * d) / r;
        assert!(
            (ht - rhs).abs() < 1e-4 * ht.abs().max(1e-3),
            "{ht} vs {rhs}"
        );
    }
}
