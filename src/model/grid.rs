//! The cell-centred grid: `[−X, X]` on a line, or `[0, R]` on a radius.

use std::f64::consts::PI;

/// The geometry of the finite volumes: what a face's area and a cell's volume are, given the
/// positions of the faces. Kept apart from the uniform grid so that any mesh (e.g. a moving
/// one) can weight its fluxes with the same rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    /// Slabs on a line: face area 1, cell volume `x_{j+½} − x_{j−½}` (per unit width).
    #[default]
    Planar,
    /// Annuli about `r = 0`: face area `r_{j+½}`, cell volume `(r_{j+½}² − r_{j−½}²)/2`
    /// (per radian), for `∂h/∂t + (1/r) ∂(rQ)/∂r = 0`.
    Axisymmetric,
}

impl Geometry {
    /// Area of a face at position `x` (per unit width or per radian).
    pub fn face_area(self, x: f64) -> f64 {
        match self {
            Geometry::Planar => 1.0,
            Geometry::Axisymmetric => x,
        }
    }

    /// Volume between the faces at `a < b` (per unit width or per radian).
    pub fn cell_volume(self, a: f64, b: f64) -> f64 {
        match self {
            Geometry::Planar => b - a,
            Geometry::Axisymmetric => 0.5 * (b * b - a * a),
        }
    }

    /// Factor from `Σ h_j V_j` to the reported volume: 1 (per unit width) or 2π (the
    /// volume of revolution `2π ∫ h r dr`).
    pub fn volume_factor(self) -> f64 {
        match self {
            Geometry::Planar => 1.0,
            Geometry::Axisymmetric => 2.0 * PI,
        }
    }

    /// Name of the coordinate (`x` or `r`), in files and plots.
    pub fn coordinate(self) -> &'static str {
        match self {
            Geometry::Planar => "x",
            Geometry::Axisymmetric => "r",
        }
    }

    /// Scene and file name of the geometry.
    pub fn name(self) -> &'static str {
        match self {
            Geometry::Planar => "planar",
            Geometry::Axisymmetric => "axisymmetric",
        }
    }

    /// The geometry of a scene or file name.
    pub fn from_name(name: &str) -> Option<Geometry> {
        match name {
            "planar" => Some(Geometry::Planar),
            "axisymmetric" => Some(Geometry::Axisymmetric),
            _ => None,
        }
    }
}

/// The `cells + 1` edges of uniform cells of width `dx`, the first centred at `x0`.
pub fn uniform_edges(x0: f64, dx: f64, cells: usize) -> Vec<f64> {
    let lo = x0 - 0.5 * dx;
    (0..=cells).map(|k| lo + k as f64 * dx).collect()
}

/// `N` cells of width `Δx`: planar, `Δx = 2X/N` and centres `x_j = −X + (j + ½)Δx` (with `N`
/// even the grid is symmetric about `x = 0` and no centre sits on it, Appendix A);
/// axisymmetric, `Δx = R/N` and centres `r_j = (j + ½)Δx`, the first face on the axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub half_width: f64,
    pub dx: f64,
    pub x: Vec<f64>,
    pub geometry: Geometry,
    /// Area of the face `j+½` between cells `j` and `j+1` (`N − 1` interior faces).
    pub face_area: Vec<f64>,
    /// `1 / V_j` for every cell (`1/Δx` when planar).
    pub inv_volume: Vec<f64>,
}

impl Grid {
    /// The `N + 1` cell edges.
    pub fn edges(&self) -> Vec<f64> {
        uniform_edges(self.x[0], self.dx, self.x.len())
    }

    /// The planar grid on `[−X, X]`.
    pub fn new(half_width: f64, cells: usize) -> Self {
        let dx = 2.0 * half_width / cells as f64;
        Self::with_centres(half_width, dx, -half_width, cells, Geometry::Planar)
    }

    /// The axisymmetric grid on `[0, R]`.
    pub fn radial(radius: f64, cells: usize) -> Self {
        let dx = radius / cells as f64;
        Self::with_centres(radius, dx, 0.0, cells, Geometry::Axisymmetric)
    }

    /// The grid of `geometry` with `cells` cells of a domain of half-width (or radius) `extent`.
    pub fn of(geometry: Geometry, extent: f64, cells: usize) -> Self {
        match geometry {
            Geometry::Planar => Self::new(extent, cells),
            Geometry::Axisymmetric => Self::radial(extent, cells),
        }
    }

    fn with_centres(half_width: f64, dx: f64, start: f64, cells: usize, g: Geometry) -> Self {
        let face = |j: usize| start + j as f64 * dx;
        let x = (0..cells).map(|j| face(j) + 0.5 * dx).collect();
        let face_area = (1..cells).map(|j| g.face_area(face(j))).collect();
        let inv_volume = (0..cells)
            .map(|j| match g {
                // exactly the planar scheme's 1/Δx
                Geometry::Planar => 1.0 / dx,
                Geometry::Axisymmetric => 1.0 / g.cell_volume(face(j), face(j + 1)),
            })
            .collect();
        Grid {
            half_width,
            dx,
            x,
            geometry: g,
            face_area,
            inv_volume,
        }
    }

    /// The cells with `x > 0` (for mirror-symmetric planar solves); needs an even number of
    /// cells.
    pub fn right_half(&self) -> Grid {
        let h = self.cells() / 2;
        Grid {
            half_width: self.half_width,
            dx: self.dx,
            x: self.x[h..].to_vec(),
            geometry: self.geometry,
            face_area: self.face_area[h..].to_vec(),
            inv_volume: self.inv_volume[h..].to_vec(),
        }
    }

    pub fn cells(&self) -> usize {
        self.x.len()
    }

    /// The volume `∫ h dx` (planar, per unit width) or `2π ∫ h r dr` (axisymmetric) of cell
    /// averages `h`, exact for cell averages.
    pub fn integrate(&self, h: &[f64]) -> f64 {
        match self.geometry {
            Geometry::Planar => h.iter().sum::<f64>() * self.dx,
            Geometry::Axisymmetric => {
                let s: f64 = h.iter().zip(&self.inv_volume).map(|(h, iv)| h / iv).sum();
                s * self.geometry.volume_factor()
            }
        }
    }

    /// Volume of cell `j` in the units of [`Grid::integrate`] (`Δx`, or `2π V_j`).
    pub fn cell_measure(&self, j: usize) -> f64 {
        match self.geometry {
            Geometry::Planar => self.dx,
            Geometry::Axisymmetric => self.geometry.volume_factor() / self.inv_volume[j],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annuli_tile_the_disc() {
        let g = Grid::radial(2.0, 40);
        assert_eq!(g.x[0], 0.025);
        let total: f64 = (0..40).map(|j| g.cell_measure(j)).sum();
        assert!((total - PI * 4.0).abs() < 1e-12, "{total}");
        // face j+½ sits at (j+1) Δx
        assert!((g.face_area[0] - 0.05).abs() < 1e-15);
        assert_eq!(g.face_area.len(), 39);
        // planar: unit faces, exactly 1/Δx
        let p = Grid::new(1.0, 10);
        assert!(p.face_area.iter().all(|&a| a == 1.0));
        assert!(p.inv_volume.iter().all(|&v| v == 1.0 / p.dx));
        assert_eq!(p.right_half().x[0], p.x[5]);
    }
}
