//! Scalar diagnostics of a state, computed at every output time and written under
//! `/diagnostics` in the run file.
//!
//! Volumes are fractions of the initial deposit volume `V` (film excluded). The crests are
//! the maxima of the granular thickness `h_l` on either side of the deposit centre; the
//! pond is the liquid between them. On a radius ([`Geometry::Axisymmetric`]) there is one
//! crest, a ring: the pond is the liquid inside it, the spill height is the crest's, volumes
//! are `2π ∫ h r dr`, and every position (`x_c`, `liquid_extent`, the yielded band) is a
//! radius.
//!
//! * `inside_crests`: liquid between the two crests (film subtracted).
//! * `below_spill`: the part of that liquid lying below the *lower* crest's height
//!   `min(h_l(crest_left), h_l(crest_right))` — liquid that can never leave the pond while the
//!   rigid remnant stands. The pond decays towards this level in stage 4 (paper §3.4), so
//!   `below_spill` is the late-time trapped fraction of the paper (figs 7, 8a), and the
//!   `trapped_fraction` diagnostic is defined to be equal to it.
//! * `outside_crests`: the liquid outside the crests (the two films), film subtracted.
//! * `liquid_extent`: the largest `|x - centre|` where the liquid exceeds the film by
//!   [`LIQUID_THRESHOLD`].
//!
//! The granular diagnostics are the levee front `x_c` (largest `|x - centre|` where `h_l`
//! differs from the flat bed by [`DISTURBANCE_THRESHOLD`] times the bed thickness, fig 3d), the
//! quasi-rigid location `x_f = √(V/μ_s)` of eq. (3.1) (on a radius the cone of slope `μ_s`
//! and volume `V`, `r_f = (3V/(π μ_s))^{1/3}`; NaN when `μ_s = 0`), and the length
//! `yielded_length` (𝓛 of fig 5c) of the yielded band below the liquid: the total length, both
//! sides together, of the cell faces where `|∂H/∂x| > μ_s` and both neighbouring cells carry
//! liquid above the film.
//!
//! With a density ratio `r > 1` (docs/theory/density-ratio.md §6) the linearised equations are
//! backward-parabolic wherever the bed yields beneath the liquid: `illposed_length` is the
//! total length of the faces where both neighbouring cells carry liquid and the test of §6.6
//! ([`ill_posed_flag`]) flags the face, at the mean state with the central gradients `H_x`, `h_l,x`.

use crate::model::grid::{Geometry, Grid};
use crate::model::physics::density::{ill_posed_flag, SideParams};
use crate::model::physics::rheology::YieldFunction;

/// Liquid thicker than the film by this much counts as liquid (liquid extent, yielded band,
/// domain-end warning).
pub const LIQUID_THRESHOLD: f64 = 1e-3;
/// A granular thickness differing from the flat bed by this fraction of the bed thickness
/// counts as disturbed (levee front, domain-end warning).
pub const DISTURBANCE_THRESHOLD: f64 = 1e-3;
/// Liquid or granular disturbance within this many cells of a domain end triggers the
/// "domain too small" warning.
pub const EDGE_CELLS: usize = 5;

/// Number of diagnostics.
pub const N_DIAGNOSTICS: usize = 15;

/// Names, units and meanings of the diagnostics, in the order of [`Diagnostics::values`].
/// The single source of the dataset names, `units` and `long_name` attributes in the file.
pub const DIAGNOSTICS: [(&str, &str, &str); N_DIAGNOSTICS] = [
    (
        "mass_u",
        "L^2 (planar) or L^3 (axisymmetric)",
        "liquid volume: per unit width, sum of h_u dx, or of revolution, 2 pi sum of h_u r dr (film included)",
    ),
    (
        "mass_l",
        "L^2 (planar) or L^3 (axisymmetric)",
        "granular volume: per unit width, sum of h_l dx, or of revolution, 2 pi sum of h_l r dr",
    ),
    ("max_h_l", "L", "maximum granular thickness (fig 8b)"),
    (
        "trapped_fraction",
        "1",
        "late-time trapped fraction of the paper (figs 7, 8a): equal to below_spill",
    ),
    ("min_h_u", "L", "minimum liquid thickness"),
    ("min_h_l", "L", "minimum granular thickness"),
    (
        "inside_crests",
        "1",
        "liquid between the two granular crests (inside the crest ring), film excluded, over the deposit volume",
    ),
    (
        "below_spill",
        "1",
        "liquid between the crests (inside the ring) and below the lower crest's height, film excluded, over the deposit volume",
    ),
    (
        "outside_crests",
        "1",
        "liquid outside the granular crests (the films), film excluded, over the deposit volume",
    ),
    (
        "liquid_extent",
        "L",
        "largest |x - centre| (radius r) where h_u exceeds the film by 1e-3",
    ),
    (
        "x_c",
        "L",
        "levee front: largest |x - centre| (radius r) where |h_l - bed| > 1e-3 bed (fig 3d)",
    ),
    (
        "x_f",
        "L",
        "quasi-rigid location sqrt(V / mu_s) of eq. (3.1), (3 V / (pi mu_s))^(1/3) axisymmetric; NaN when mu_s = 0",
    ),
    (
        "yielded_length",
        "L",
        "length of the yielded band below the liquid, |dH/dx| > mu_s, both sides (fig 5c); its radial width axisymmetric",
    ),
    ("crest_height", "L", "granular thickness at the lower of the two crests"),
    (
        "illposed_length",
        "L",
        "length of bed under the liquid where the linearised equations are backward-parabolic (density ratio r > 1 and the bed yields somewhere in the column); 0 for r <= 1",
    ),
];

/// What the diagnostics need besides the layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiagnosticParams {
    /// Centre of the deposit: splits the domain into the two sides of the crests.
    pub centre: f64,
    /// Precursor film thickness, subtracted from the liquid.
    pub film: f64,
    /// Initial deposit volume `V` (film excluded): the reference of every fraction.
    pub deposit_volume: f64,
    /// Yield gradient.
    pub mu_s: f64,
    /// Initial (flat) bed thickness.
    pub bed: f64,
}

/// Diagnostics of one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    pub mass_u: f64,
    pub mass_l: f64,
    pub max_h_l: f64,
    /// Equal to `below_spill` (see the module documentation).
    pub trapped_fraction: f64,
    pub min_h_u: f64,
    pub min_h_l: f64,
    pub inside_crests: f64,
    pub below_spill: f64,
    pub outside_crests: f64,
    pub liquid_extent: f64,
    pub x_c: f64,
    pub x_f: f64,
    pub yielded_length: f64,
    pub crest_height: f64,
    /// Length of ill-posed bed under the liquid (0 unless `r > 1`).
    pub illposed_length: f64,
}

/// Indices of the two crests (maxima of `h_l` left and right of `centre`); on a radius the
/// axis cell and the crest ring (the maximum of `h_l`), so that the pond is `left..=right`.
pub fn crests(grid: &Grid, h_l: &[f64], centre: f64) -> (usize, usize) {
    let n = grid.cells();
    if grid.geometry == Geometry::Axisymmetric {
        let ring = (0..n)
            .max_by(|&a, &b| h_l[a].total_cmp(&h_l[b]))
            .unwrap_or(0);
        return (0, ring);
    }
    let split = grid.x.partition_point(|&x| x < centre);
    let argmax = |r: std::ops::Range<usize>| {
        r.clone()
            .max_by(|&a, &b| h_l[a].total_cmp(&h_l[b]))
            .unwrap_or(r.start)
    };
    let left = argmax(0..split.clamp(1, n));
    let right = argmax(split.min(n - 1)..n);
    (left, right)
}

/// Whether each face `j + 1/2` (between cells `j` and `j + 1`) is yielded below the liquid.
pub fn yielded_faces(grid: &Grid, h_u: &[f64], h_l: &[f64], p: &DiagnosticParams) -> Vec<bool> {
    let liquid = |j: usize| h_u[j] - p.film > LIQUID_THRESHOLD;
    (0..grid.cells().saturating_sub(1))
        .map(|j| {
            let slope = (h_u[j + 1] + h_l[j + 1] - h_u[j] - h_l[j]) / grid.dx;
            slope.abs() > p.mu_s && liquid(j) && liquid(j + 1)
        })
        .collect()
}

/// Whether each face `j + 1/2` is ill posed (§6.6 of docs/theory/density-ratio.md): both
/// neighbouring cells carry liquid above the film, `r > 1`, and the bed yields somewhere in the
/// column at the face's mean state and central gradients. All false for `r <= 1`.
pub fn illposed_faces(
    grid: &Grid,
    h_u: &[f64],
    h_l: &[f64],
    p: &DiagnosticParams,
    density_ratio: f64,
) -> Vec<bool> {
    let n = grid.cells().saturating_sub(1);
    if density_ratio <= 1.0 {
        return vec![false; n];
    }
    let side = SideParams {
        // δ only sizes λ_min, which the flag does not use
        yield_fn: YieldFunction {
            mu_s: p.mu_s,
            delta: 0.0,
        },
        alpha: 1.0,
        density_ratio,
    };
    let liquid = |j: usize| h_u[j] - p.film > LIQUID_THRESHOLD;
    (0..n)
        .map(|j| {
            if !(liquid(j) && liquid(j + 1)) {
                return false;
            }
            let hx = (h_u[j + 1] + h_l[j + 1] - h_u[j] - h_l[j]) / grid.dx;
            let hlx = (h_l[j + 1] - h_l[j]) / grid.dx;
            let (u, l) = (0.5 * (h_u[j] + h_u[j + 1]), 0.5 * (h_l[j] + h_l[j + 1]));
            ill_posed_flag(&side, u, l, hx, hlx)
        })
        .collect()
}

/// The x ranges `[(from, to)]` (face positions) of the runs of consecutive flagged faces.
pub fn flagged_ranges(grid: &Grid, flags: &[bool]) -> Vec<(f64, f64)> {
    let face = |j: usize| 0.5 * (grid.x[j] + grid.x[j + 1]);
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut start = None;
    for (j, &f) in flags.iter().enumerate() {
        match (f, start) {
            (true, None) => start = Some(j),
            (false, Some(a)) => {
                out.push((face(a), face(j - 1)));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        out.push((face(a), face(flags.len() - 1)));
    }
    out
}

impl Diagnostics {
    /// Compute from the layers, for the paper's single density (`r = 1`).
    pub fn compute(grid: &Grid, h_u: &[f64], h_l: &[f64], p: &DiagnosticParams) -> Self {
        Self::compute_with_ratio(grid, h_u, h_l, p, 1.0)
    }

    /// Compute from the layers at density ratio `r` (which only the ill-posed length uses).
    pub fn compute_with_ratio(
        grid: &Grid,
        h_u: &[f64],
        h_l: &[f64],
        p: &DiagnosticParams,
        density_ratio: f64,
    ) -> Self {
        let n = grid.cells();
        let (left, right) = crests(grid, h_l, p.centre);
        let spill = match grid.geometry {
            Geometry::Planar => h_l[left].min(h_l[right]),
            Geometry::Axisymmetric => h_l[right],
        };
        let (mut inside, mut below, mut outside) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let liquid = (h_u[j] - p.film).max(0.0);
            if (left..=right).contains(&j) {
                inside[j] = liquid;
                below[j] = (spill - h_l[j]).clamp(0.0, liquid);
            } else {
                outside[j] = liquid;
            }
        }
        let fraction = |v: &[f64]| grid.integrate(v) / p.deposit_volume;
        let extent = |mask: &dyn Fn(usize) -> bool| {
            (0..n)
                .filter(|&j| mask(j))
                .map(|j| (grid.x[j] - p.centre).abs())
                .fold(0.0, f64::max)
        };
        let liquid_extent = extent(&|j| h_u[j] - p.film > LIQUID_THRESHOLD);
        let x_c = extent(&|j| (h_l[j] - p.bed).abs() > DISTURBANCE_THRESHOLD * p.bed);
        let yielded = yielded_faces(grid, h_u, h_l, p);
        let x_f = match grid.geometry {
            _ if p.mu_s <= 0.0 => f64::NAN,
            Geometry::Planar => (p.deposit_volume / p.mu_s).sqrt(),
            Geometry::Axisymmetric => {
                (3.0 * p.deposit_volume / (std::f64::consts::PI * p.mu_s)).cbrt()
            }
        };
        Diagnostics {
            mass_u: grid.integrate(h_u),
            mass_l: grid.integrate(h_l),
            max_h_l: h_l.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            trapped_fraction: fraction(&below),
            min_h_u: h_u.iter().copied().fold(f64::INFINITY, f64::min),
            min_h_l: h_l.iter().copied().fold(f64::INFINITY, f64::min),
            inside_crests: fraction(&inside),
            below_spill: fraction(&below),
            outside_crests: fraction(&outside),
            liquid_extent,
            x_c,
            x_f,
            yielded_length: yielded.iter().filter(|&&y| y).count() as f64 * grid.dx,
            crest_height: spill,
            illposed_length: illposed_faces(grid, h_u, h_l, p, density_ratio)
                .iter()
                .filter(|&&y| y)
                .count() as f64
                * grid.dx,
        }
    }

    /// Values in the order of [`DIAGNOSTICS`].
    pub fn values(&self) -> [f64; N_DIAGNOSTICS] {
        [
            self.mass_u,
            self.mass_l,
            self.max_h_l,
            self.trapped_fraction,
            self.min_h_u,
            self.min_h_l,
            self.inside_crests,
            self.below_spill,
            self.outside_crests,
            self.liquid_extent,
            self.x_c,
            self.x_f,
            self.yielded_length,
            self.crest_height,
            self.illposed_length,
        ]
    }
}

/// Why the domain may be too small for a state: liquid or disturbed grains within
/// [`EDGE_CELLS`] cells of an end (of the outer wall on a radius: the axis is no end). `None`
/// when the ends are quiet.
pub fn edge_warning(
    h_u: &[f64],
    h_l: &[f64],
    p: &DiagnosticParams,
    geometry: Geometry,
) -> Option<String> {
    let n = h_u.len();
    let k = EDGE_CELLS.min(n);
    let inner = match geometry {
        Geometry::Planar => k,
        Geometry::Axisymmetric => 0,
    };
    let ends = (0..inner).chain(n - k..n);
    let mut what = Vec::new();
    if ends.clone().any(|j| h_u[j] - p.film > LIQUID_THRESHOLD) {
        what.push("liquid");
    }
    if ends
        .clone()
        .any(|j| (h_l[j] - p.bed).abs() > DISTURBANCE_THRESHOLD * p.bed)
    {
        what.push("granular motion");
    }
    (!what.is_empty()).then(|| {
        format!(
            "{} within {EDGE_CELLS} cells of a domain end: the domain is too small (increase domain.half_width)",
            what.join(" and ")
        )
    })
}
