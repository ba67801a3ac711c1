//! Scalar diagnostics of a state, computed at every output time.

use crate::grid::Grid;

/// Names, units and meanings of the diagnostics, in the order of [`Diagnostics::values`].
pub const DIAGNOSTICS: [(&str, &str, &str); 6] = [
    ("mass_u", "L^2", "liquid volume per unit width, sum of h_u dx (film included)"),
    ("mass_l", "L^2", "granular volume per unit width, sum of h_l dx"),
    ("max_h_l", "L", "maximum granular thickness"),
    (
        "trapped_fraction",
        "1",
        "liquid between the two crests of the granular layer, film excluded, over the initial deposit volume",
    ),
    ("min_h_u", "L", "minimum liquid thickness"),
    ("min_h_l", "L", "minimum granular thickness"),
];

/// Diagnostics of one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    pub mass_u: f64,
    pub mass_l: f64,
    pub max_h_l: f64,
    pub trapped_fraction: f64,
    pub min_h_u: f64,
    pub min_h_l: f64,
}

impl Diagnostics {
    /// Compute from the layers. `centre` splits the domain into the two sides whose granular
    /// crests (maxima of `h_l`) bound the pond; `film` is subtracted from the liquid between
    /// them; `deposit_volume` normalises.
    pub fn compute(
        grid: &Grid,
        h_u: &[f64],
        h_l: &[f64],
        centre: f64,
        film: f64,
        deposit_volume: f64,
    ) -> Self {
        let split = grid.x.partition_point(|&x| x < centre);
        let argmax = |r: std::ops::Range<usize>| {
            r.clone()
                .max_by(|&a, &b| h_l[a].total_cmp(&h_l[b]))
                .unwrap_or(r.start)
        };
        let n = grid.cells();
        let left = argmax(0..split.max(1));
        let right = argmax(split.min(n - 1)..n);
        let trapped: f64 = (left..=right)
            .map(|j| (h_u[j] - film).max(0.0))
            .sum::<f64>()
            * grid.dx;
        Diagnostics {
            mass_u: grid.integrate(h_u),
            mass_l: grid.integrate(h_l),
            max_h_l: h_l.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            trapped_fraction: trapped / deposit_volume,
            min_h_u: h_u.iter().copied().fold(f64::INFINITY, f64::min),
            min_h_l: h_l.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }

    /// Values in the order of [`DIAGNOSTICS`].
    pub fn values(&self) -> [f64; 6] {
        [
            self.mass_u,
            self.mass_l,
            self.max_h_l,
            self.trapped_fraction,
            self.min_h_u,
            self.min_h_l,
        ]
    }
}
