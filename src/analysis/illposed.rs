//! The record of a run's passage through the ill-posed region (density ratio `r > 1`, the bed
//! yielding beneath the liquid: docs/theory/density-ratio.md §6). There the linearised
//! equations are backward-parabolic, grid-scale modes grow at a rate `∝ 1/Δx²` held back only
//! by the scheme's numerical diffusion, and results depend on the grid — so a run must say
//! when and where it entered the region, however good its error control looks.

use super::diagnostics::{flagged_ranges, illposed_faces, DiagnosticParams};
use crate::model::grid::Grid;

/// Flagged x ranges `[(from, to)]` of one output.
pub type Ranges = Vec<(f64, f64)>;

/// When and where a run's outputs were ill posed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct IllPosedLog {
    /// First output with an ill-posed face: its time and the flagged x ranges.
    pub first: Option<(f64, Ranges)>,
    /// Output with the largest ill-posed length: time, length, x ranges.
    pub largest: Option<(f64, f64, Ranges)>,
    /// Outermost flagged face positions over the whole run.
    pub span: Option<(f64, f64)>,
    /// Outputs with an ill-posed face.
    pub outputs: usize,
}

impl IllPosedLog {
    /// Take the output at time `t` into account.
    pub fn observe(
        &mut self,
        t: f64,
        grid: &Grid,
        h_u: &[f64],
        h_l: &[f64],
        p: &DiagnosticParams,
        density_ratio: f64,
    ) {
        let flags = illposed_faces(grid, h_u, h_l, p, density_ratio);
        let ranges = flagged_ranges(grid, &flags);
        if ranges.is_empty() {
            return;
        }
        self.outputs += 1;
        let length = flags.iter().filter(|&&f| f).count() as f64 * grid.dx;
        let (lo, hi) = (ranges[0].0, ranges[ranges.len() - 1].1);
        self.span = Some(self.span.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        if self.first.is_none() {
            self.first = Some((t, ranges.clone()));
        }
        if self.largest.as_ref().is_none_or(|l| length > l.1) {
            self.largest = Some((t, length, ranges));
        }
    }

    /// The warning of the run summary and the file, if the run entered the region.
    pub fn warning(&self, density_ratio: f64) -> Option<String> {
        let (t0, first) = self.first.as_ref()?;
        let (t1, length, largest) = self.largest.as_ref()?;
        let (lo, hi) = self.span?;
        let show = |r: &[(f64, f64)]| {
            let mut parts: Vec<String> = r
                .iter()
                .take(4)
                .map(|(a, b)| format!("[{a:.4}, {b:.4}]"))
                .collect();
            if r.len() > 4 {
                parts.push(format!("and {} more", r.len() - 4));
            }
            parts.join(", ")
        };
        Some(format!(
            "ill-posed region entered: density ratio r = {density_ratio} > 1 and the bed yields under the liquid, so the linearised equations are backward-parabolic there (docs/theory/density-ratio.md §6) and results depend on the grid; first at t = {t0:.4e}, x in {}; largest at t = {t1:.4e}, length {length:.4}, x in {}; over the run x in [{lo:.4}, {hi:.4}], at {} outputs",
            show(first),
            show(largest),
            self.outputs
        ))
    }
}
