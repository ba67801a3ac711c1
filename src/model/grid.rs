//! The cell-centred grid on `[−X, X]`.

/// `N` cells of width `Δx = 2X/N`, centres `x_j = −X + (j + ½)Δx`. With `N` even the grid is
/// symmetric about `x = 0` and no centre sits on it (Appendix A).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub half_width: f64,
    pub dx: f64,
    pub x: Vec<f64>,
}

impl Grid {
    pub fn new(half_width: f64, cells: usize) -> Self {
        let dx = 2.0 * half_width / cells as f64;
        let x = (0..cells)
            .map(|j| -half_width + (j as f64 + 0.5) * dx)
            .collect();
        Grid { half_width, dx, x }
    }

    /// The cells with `x > 0` (for mirror-symmetric solves); needs an even number of cells.
    pub fn right_half(&self) -> Grid {
        Grid {
            half_width: self.half_width,
            dx: self.dx,
            x: self.x[self.cells() / 2..].to_vec(),
        }
    }

    pub fn cells(&self) -> usize {
        self.x.len()
    }

    /// `∫ h dx` by the midpoint rule (exact for cell averages).
    pub fn integrate(&self, h: &[f64]) -> f64 {
        h.iter().sum::<f64>() * self.dx
    }
}
