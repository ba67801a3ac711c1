//! Known problems with exact solutions, run through every integrator by the tests.

use crate::{JacobianPattern, OdeSystem};

/// `dy_i/dt = -λ_i y_i`: exact `y_i(t) = y_i(0) exp(-λ_i t)`. Stiff when the `λ_i` spread.
pub struct Decay {
    pub lambda: Vec<f64>,
}

impl OdeSystem for Decay {
    fn len(&self) -> usize {
        self.lambda.len()
    }
    fn rhs_inplace(&self, y: &[f64], dydt: &mut [f64]) {
        for ((d, yi), l) in dydt.iter_mut().zip(y).zip(&self.lambda) {
            *d = -l * yi;
        }
    }
    fn jacobian_pattern(&self) -> JacobianPattern {
        let n = self.len();
        JacobianPattern {
            n,
            col_ptr: (0..=n).collect(),
            row_idx: (0..n).collect(),
        }
    }
    fn jacobian_inplace(&self, _y: &[f64], values: &mut [f64]) {
        for (v, l) in values.iter_mut().zip(&self.lambda) {
            *v = -l;
        }
    }
}

impl Decay {
    pub fn exact(&self, y0: &[f64], t: f64) -> Vec<f64> {
        y0.iter()
            .zip(&self.lambda)
            .map(|(y, l)| y * (-l * t).exp())
            .collect()
    }
}

/// Heat equation `u_t = D u_xx` on `[0, 1]`, `n` cells, zero-flux ends, conservative
/// finite volumes. The cosine modes `cos(kπx_i)` are exact eigenvectors of the discrete
/// operator, so the semi-discrete solution is known exactly.
pub struct Heat {
    pub n: usize,
    pub diffusivity: f64,
}

impl Heat {
    fn dx(&self) -> f64 {
        1.0 / self.n as f64
    }
    /// Cell centres.
    pub fn x(&self) -> Vec<f64> {
        (0..self.n).map(|i| (i as f64 + 0.5) * self.dx()).collect()
    }
    /// `1 + cos(kπx)` at t = 0.
    pub fn initial(&self, k: usize) -> Vec<f64> {
        self.x()
            .iter()
            .map(|x| 1.0 + (k as f64 * std::f64::consts::PI * x).cos())
            .collect()
    }
    /// Exact semi-discrete solution from [`Self::initial`].
    pub fn exact(&self, k: usize, t: f64) -> Vec<f64> {
        let dx = self.dx();
        let theta = k as f64 * std::f64::consts::PI * dx / 2.0;
        let lambda = 4.0 * self.diffusivity / (dx * dx) * theta.sin().powi(2);
        self.x()
            .iter()
            .map(|x| 1.0 + (k as f64 * std::f64::consts::PI * x).cos() * (-lambda * t).exp())
            .collect()
    }
}

impl OdeSystem for Heat {
    fn len(&self) -> usize {
        self.n
    }
    fn rhs_inplace(&self, y: &[f64], dydt: &mut [f64]) {
        let c = self.diffusivity / (self.dx() * self.dx());
        let n = self.n;
        for i in 0..n {
            let left = if i > 0 { y[i - 1] - y[i] } else { 0.0 };
            let right = if i + 1 < n { y[i + 1] - y[i] } else { 0.0 };
            dydt[i] = c * (left + right);
        }
    }
    fn jacobian_pattern(&self) -> JacobianPattern {
        let n = self.n;
        let mut col_ptr = vec![0];
        let mut row_idx = vec![];
        for j in 0..n {
            for i in j.saturating_sub(1)..=(j + 1).min(n - 1) {
                row_idx.push(i);
            }
            col_ptr.push(row_idx.len());
        }
        JacobianPattern {
            n,
            col_ptr,
            row_idx,
        }
    }
    fn jacobian_inplace(&self, _y: &[f64], values: &mut [f64]) {
        let c = self.diffusivity / (self.dx() * self.dx());
        let p = self.jacobian_pattern();
        for j in 0..self.n {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                values[k] = if i == j {
                    let neighbours = usize::from(j > 0) + usize::from(j + 1 < self.n);
                    -c * neighbours as f64
                } else {
                    c
                };
            }
        }
    }
}

/// `dy_i/dt = s_i − K F(y_i − 1)`, `F(a) = (a + √(a² + δ))/2` (a smoothed `max(0, a)`): each
/// `y_i` rises at rate `s_i` until it reaches 1, where a relaxation of rate `K` switches on
/// within a width `√δ` and holds it at `1 + m − δ/(4m)`, `m = s_i/K` (exactly, as `t → ∞`).
/// A stiff mode that switches on inside a step, like a face of levee's granular bed starting
/// to yield: modified Newton with the matrix of the step's start diverges there.
pub struct SwitchingRelaxation {
    pub drive: Vec<f64>,
    pub rate: f64,
    pub delta: f64,
}

impl SwitchingRelaxation {
    fn smooth_max(&self, a: f64) -> (f64, f64) {
        let r = (a * a + self.delta).sqrt();
        (0.5 * (a + r), 0.5 * (1.0 + a / r))
    }
    /// The held state of each component.
    pub fn steady(&self) -> Vec<f64> {
        self.drive
            .iter()
            .map(|s| {
                let m = s / self.rate;
                1.0 + m - self.delta / (4.0 * m)
            })
            .collect()
    }
}

impl OdeSystem for SwitchingRelaxation {
    fn len(&self) -> usize {
        self.drive.len()
    }
    fn rhs_inplace(&self, y: &[f64], dydt: &mut [f64]) {
        for ((d, yi), s) in dydt.iter_mut().zip(y).zip(&self.drive) {
            *d = s - self.rate * self.smooth_max(yi - 1.0).0;
        }
    }
    fn jacobian_pattern(&self) -> JacobianPattern {
        Decay {
            lambda: vec![0.0; self.len()],
        }
        .jacobian_pattern()
    }
    fn jacobian_inplace(&self, y: &[f64], values: &mut [f64]) {
        for (v, yi) in values.iter_mut().zip(y) {
            *v = -self.rate * self.smooth_max(yi - 1.0).1;
        }
    }
}
