//! Initial state: a flat bed, a viscous deposit on it, and the coating film (Appendix A).

use crate::model::grid::{Geometry, Grid};
use serde::{Deserialize, Serialize};

/// Shape of the initial viscous deposit `h_u(x, 0)` (excluding the precursor
/// film), with height `h`, half-width `w` and centre `c`. The exact formulae
/// are those of the initial-condition code; in outline:
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// `"triangle"`: `h (1 - |x - c| / w)` for `|x - c| < w` (paper, fig. 2).
    #[default]
    Triangle,
    /// `"quartic"`: a smooth quartic bump of height `h` and half-width `w`
    /// (paper, fig. 7d).
    Quartic,
    /// `"parabola"`: `h (1 - ((x - c) / w)^2)` for `|x - c| < w`.
    Parabola,
}

/// An analytic deposit: a `shape` of maximum thickness `height` on
/// `[centre - half_width, centre + half_width]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mound {
    pub shape: Shape,
    pub height: f64,
    pub half_width: f64,
    pub centre: f64,
}

/// The deposit of an initial state: an analytic mound or a tabulated profile.
#[derive(Debug, Clone, PartialEq)]
pub enum InitialDeposit {
    Mound(Mound),
    Profile(Profile),
}

impl InitialDeposit {
    /// Thickness of the deposit (film excluded) at `x`.
    pub fn thickness(&self, x: f64) -> f64 {
        match self {
            InitialDeposit::Mound(m) => deposit_shape(m, x),
            InitialDeposit::Profile(p) => p.eval(x),
        }
    }

    /// The interval outside which the deposit is empty (its edges: where a moving mesh puts
    /// its fronts).
    pub fn support(&self) -> (f64, f64) {
        match self {
            InitialDeposit::Mound(m) => (m.centre - m.half_width, m.centre + m.half_width),
            InitialDeposit::Profile(p) => {
                let first = p.h.iter().position(|&h| h > 0.0).unwrap_or(0);
                let last = p.h.iter().rposition(|&h| h > 0.0).unwrap_or(p.h.len() - 1);
                (
                    p.x[first.saturating_sub(1)],
                    p.x[(last + 1).min(p.x.len() - 1)],
                )
            }
        }
    }

    /// Cell averages on the cells between `nodes` (16-point midpoint rule).
    pub fn cell_averages(&self, nodes: &[f64]) -> Vec<f64> {
        const SAMPLES: usize = 16;
        nodes
            .windows(2)
            .map(|w| {
                let d = (w[1] - w[0]) / SAMPLES as f64;
                (0..SAMPLES)
                    .map(|k| self.thickness(w[0] + (k as f64 + 0.5) * d))
                    .sum::<f64>()
                    / SAMPLES as f64
            })
            .collect()
    }
}

/// Thickness of the deposit alone (film excluded) at `x`.
pub fn deposit_shape(d: &Mound, x: f64) -> f64 {
    let r = (x - d.centre) / d.half_width;
    if r.abs() >= 1.0 {
        return 0.0;
    }
    d.height
        * match d.shape {
            Shape::Triangle => 1.0 - r.abs(),
            Shape::Parabola => 1.0 - r * r,
            Shape::Quartic => (1.0 - r * r).powi(2),
        }
}

/// Exact volume of a shaped deposit: `∫ h dx` on a line, `2π ∫ h r dr` as a solid of
/// revolution about its centre (cone `π h w²/3`, paraboloid `π h w²/2`, quartic `π h w²/3`).
pub fn shape_volume(d: &Mound, geometry: Geometry) -> f64 {
    let hw = d.height * d.half_width;
    match geometry {
        Geometry::Planar => match d.shape {
            Shape::Triangle => hw,
            Shape::Parabola => 4.0 / 3.0 * hw,
            Shape::Quartic => 16.0 / 15.0 * hw,
        },
        Geometry::Axisymmetric => {
            let pi_hw2 = std::f64::consts::PI * hw * d.half_width;
            match d.shape {
                Shape::Triangle | Shape::Quartic => pi_hw2 / 3.0,
                Shape::Parabola => pi_hw2 / 2.0,
            }
        }
    }
}

/// A deposit profile read from CSV: rows `x, h_u` (a header line is allowed), `x` strictly
/// increasing; linear between rows, zero outside. In an axisymmetric scene the first column
/// is the radius `r`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub x: Vec<f64>,
    pub h: Vec<f64>,
}

impl Profile {
    /// Parse CSV text.
    pub fn parse(text: &str) -> Result<Profile, String> {
        let (mut x, mut h) = (Vec::new(), Vec::new());
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line.split([',', ';', '\t']).map(str::trim).collect();
            let parsed: Option<Vec<f64>> = cols.iter().map(|c| c.parse::<f64>().ok()).collect();
            let Some(vals) = parsed else {
                if x.is_empty() && i == 0 {
                    continue; // header
                }
                return Err(format!("line {}: expected two numbers `x, h_u`", i + 1));
            };
            if vals.len() != 2 {
                return Err(format!("line {}: expected two columns `x, h_u`", i + 1));
            }
            if !vals[0].is_finite() || !vals[1].is_finite() || vals[1] < 0.0 {
                return Err(format!(
                    "line {}: x must be finite and h_u finite and >= 0",
                    i + 1
                ));
            }
            if let Some(&last) = x.last() {
                if vals[0] <= last {
                    return Err(format!("line {}: x must be strictly increasing", i + 1));
                }
            }
            x.push(vals[0]);
            h.push(vals[1]);
        }
        if x.len() < 2 {
            return Err("needs at least two rows `x, h_u`".into());
        }
        Ok(Profile { x, h })
    }

    /// Linear interpolation, zero outside the profile.
    pub fn eval(&self, x: f64) -> f64 {
        if x < self.x[0] || x > self.x[self.x.len() - 1] {
            return 0.0;
        }
        let k = self
            .x
            .partition_point(|&v| v <= x)
            .clamp(1, self.x.len() - 1);
        let (x0, x1) = (self.x[k - 1], self.x[k]);
        let s = (x - x0) / (x1 - x0);
        self.h[k - 1] * (1.0 - s) + self.h[k] * s
    }
}

/// The initial layers and the deposit they came from.
#[derive(Debug, Clone)]
pub struct InitialState {
    /// Liquid thickness: deposit plus film.
    pub h_u: Vec<f64>,
    /// Granular thickness: the flat bed.
    pub h_l: Vec<f64>,
    /// Discrete deposit volume `Σ deposit Δx` (film excluded): the reference of every
    /// volume fraction.
    pub deposit_volume: f64,
}

/// The initial state on `grid`: `deposit` plus a uniform `film` of liquid on a flat bed of
/// thickness `bed`.
pub fn initial_state(
    grid: &Grid,
    deposit: &InitialDeposit,
    film: f64,
    bed: f64,
) -> Result<InitialState, String> {
    let deposit: Vec<f64> = grid.x.iter().map(|&x| deposit.thickness(x)).collect();
    let deposit_volume = grid.integrate(&deposit);
    if !(deposit_volume > 0.0) {
        return Err(
            "deposit: the deposit has no volume on this grid (refine domain.dx or widen it)".into(),
        );
    }
    Ok(InitialState {
        h_u: deposit.iter().map(|d| d + film).collect(),
        h_l: vec![bed; grid.cells()],
        deposit_volume,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_volumes_approach_exact_volumes() {
        let grid = Grid::new(10.0, 5000);
        for shape in [Shape::Triangle, Shape::Parabola, Shape::Quartic] {
            let d = Mound {
                shape,
                height: 1.0,
                half_width: 1.0,
                centre: 0.0,
            };
            let v: f64 = grid.integrate(
                &grid
                    .x
                    .iter()
                    .map(|&x| deposit_shape(&d, x))
                    .collect::<Vec<_>>(),
            );
            assert!(
                (v - shape_volume(&d, Geometry::Planar)).abs() < 1e-5,
                "{shape:?}: {v}"
            );
            let radial = Grid::radial(10.0, 5000);
            let v: f64 = radial.integrate(
                &radial
                    .x
                    .iter()
                    .map(|&x| deposit_shape(&d, x))
                    .collect::<Vec<_>>(),
            );
            let exact = shape_volume(&d, Geometry::Axisymmetric);
            assert!(
                (v - exact).abs() < 1e-5,
                "{shape:?} of revolution: {v} vs {exact}"
            );
        }
    }

    #[test]
    fn profile_parses_interpolates_and_rejects_bad_rows() {
        let p = Profile::parse("x,h_u\n-1,0\n0,1\n1,0\n").unwrap();
        assert_eq!(p.eval(-0.5), 0.5);
        assert_eq!(p.eval(2.0), 0.0);
        assert!(Profile::parse("0,1\n0,2\n")
            .unwrap_err()
            .contains("increasing"));
        assert!(Profile::parse("0,1\n1,x\n").unwrap_err().contains("line 2"));
        assert!(Profile::parse("0,1\n").is_err());
        assert!(Profile::parse("0,1\n1,-1\n").is_err());
    }
}
