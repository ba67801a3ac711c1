//! Validation of a resolved scene: the range of every key from the table
//! ([`super::keys::check_ranges`]), then the rules between keys, each a short named check.

use std::path::Path;

use super::keys::check_ranges;
use super::load::{invalid, SceneError};
use crate::model::grid::Geometry;
use crate::model::initial::Profile;

use super::types::{Mirror, Scene, MAX_CELLS, MAX_LOG_OUTPUT_TIMES, MIN_CELLS, REL_TOL};

impl Scene {
    /// Checks every value against its allowed range and the rules between keys; returns the
    /// first problem found, naming the field and its range.
    pub fn validate(&self) -> Result<(), SceneError> {
        check_ranges(self, None)
            .map_err(|(field, value, reason)| invalid(&field, value, reason))?;
        if let Some(p) = &self.physical {
            p.check()
                .map_err(|(field, value, reason)| invalid(&field, value, reason))?;
        }
        self.check_grid()?;
        self.check_axisymmetric()?;
        self.check_mirror()?;
        self.check_deposit()?;
        self.check_output_times()?;
        self.check_error_estimate()
    }

    /// `output.error_estimate`: the coarse runs on N / 2 and N / 4 cells must themselves be
    /// valid grids (at least [`MIN_CELLS`], even when symmetric), and their cells unions of
    /// the fine ones on the uniform grid, so N / 4 must be a whole (even) number.
    fn check_error_estimate(&self) -> Result<(), SceneError> {
        if !self.output.error_estimate {
            return Ok(());
        }
        let n = self.cells();
        let symmetric = self.domain.symmetric && self.domain.geometry == Geometry::Planar;
        let step = if symmetric { 8 } else { 4 };
        if !n.is_multiple_of(step) || n / 4 < MIN_CELLS {
            return Err(invalid(
                "output.error_estimate",
                true,
                format!(
                    "needs domain.cells (here {n}) divisible by {step}{} and N / 4 >= \
                     {MIN_CELLS}: the error estimate also runs the scene on N / 2 and N / 4 \
                     cells",
                    if symmetric {
                        " (N / 4 even: domain.symmetric = true)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        Ok(())
    }

    /// `domain.cells` / `domain.dx`: one of them given, in range, even when symmetric, and
    /// consistent if both are given.
    fn check_grid(&self) -> Result<(), SceneError> {
        let d = &self.domain;
        let axisym = d.geometry == Geometry::Axisymmetric;
        let even_note = if d.symmetric && !axisym {
            " and even (domain.symmetric = true)"
        } else {
            ""
        };
        let span_text = if axisym {
            "domain.half_width"
        } else {
            "2 * domain.half_width"
        };
        match (d.cells, d.dx) {
            (None, None) => {
                return Err(invalid(
                    "domain.cells",
                    "(unset)",
                    "one of domain.cells or domain.dx must be given",
                ))
            }
            (Some(n), dx) => {
                if !(MIN_CELLS..=MAX_CELLS).contains(&n) || (!even_note.is_empty() && n % 2 != 0) {
                    return Err(invalid(
                        "domain.cells",
                        n,
                        format!("must be an integer in [{MIN_CELLS}, {MAX_CELLS}]{even_note}"),
                    ));
                }
                if let Some(dx) = dx {
                    let implied = d.span() / n as f64;
                    if (implied - dx).abs() > REL_TOL * dx {
                        return Err(invalid(
                            "domain.dx",
                            dx,
                            format!(
                                "disagrees with domain.cells = {n}, which gives dx = \
                                 {span_text} / domain.cells = {implied}; give only one \
                                 of domain.cells and domain.dx, or consistent values"
                            ),
                        ));
                    }
                }
            }
            (None, Some(dx)) => {
                let n = (d.span() / dx).round();
                let in_range = n >= MIN_CELLS as f64 && n <= MAX_CELLS as f64;
                if !in_range || (!even_note.is_empty() && n % 2.0 != 0.0) {
                    return Err(invalid(
                        "domain.dx",
                        dx,
                        format!(
                            "gives round({span_text} / domain.dx) = {n} cells, which \
                             must be in [{MIN_CELLS}, {MAX_CELLS}]{even_note}"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// On a radius the axis is the mirror and the deposit sits on it.
    fn check_axisymmetric(&self) -> Result<(), SceneError> {
        if self.domain.geometry != Geometry::Axisymmetric {
            return Ok(());
        }
        if self.domain.mirror == Mirror::On {
            return Err(invalid(
                "domain.mirror",
                "true",
                "must be false with domain.geometry = \"axisymmetric\" (the axis is already \
                 the mirror: the grid covers r in [0, domain.half_width] only)",
            ));
        }
        if self.deposit.centre != 0.0 {
            return Err(invalid(
                "deposit.centre",
                self.deposit.centre,
                "must be 0 with domain.geometry = \"axisymmetric\" (the deposit is a radial \
                 profile about the axis r = 0)",
            ));
        }
        Ok(())
    }

    /// `domain.mirror` needs a deposit symmetric about x = 0.
    fn check_mirror(&self) -> Result<(), SceneError> {
        if self.domain.mirror == Mirror::On && !self.is_symmetric() {
            return Err(SceneError::Invalid {
                field: "domain.mirror".into(),
                value: "true".into(),
                reason: "needs a deposit symmetric about x = 0: domain.symmetric = true, \
                         deposit.centre = 0 and no deposit.profile"
                    .into(),
            });
        }
        Ok(())
    }

    /// The deposit: a readable profile with liquid on the grid, or a mound strictly inside the
    /// domain that covers at least one cell centre.
    fn check_deposit(&self) -> Result<(), SceneError> {
        let d = &self.domain;
        let dep = &self.deposit;
        match &dep.profile {
            Some(path) => {
                check_readable("deposit.profile", path)?;
                self.check_profile(path)?;
            }
            None => {
                if dep.centre.abs() + dep.half_width >= d.half_width {
                    return Err(invalid(
                        "deposit.half_width",
                        dep.half_width,
                        format!(
                            "the deposit [{}, {}] (deposit.centre = {}) must lie strictly \
                             inside the domain ({}, {}): need |deposit.centre| + \
                             deposit.half_width < domain.half_width = {}",
                            dep.centre - dep.half_width,
                            dep.centre + dep.half_width,
                            dep.centre,
                            -d.half_width,
                            d.half_width,
                            d.half_width
                        ),
                    ));
                }
                // The deposit must cover at least one cell centre, or it has no
                // volume on the grid.
                let n = self.cells();
                let dx = self.dx();
                let start = d.start();
                let j = ((dep.centre - start) / dx).floor();
                let nearest = [j - 1.0, j, j + 1.0]
                    .iter()
                    .filter(|&&k| k >= 0.0 && k < n as f64)
                    .map(|&k| (start + (k + 0.5) * dx - dep.centre).abs())
                    .fold(f64::INFINITY, f64::min);
                if !(nearest < dep.half_width) {
                    return Err(invalid(
                        "deposit.half_width",
                        dep.half_width,
                        format!(
                            "the deposit covers no cell centre of the grid (dx = {dx}), so it \
                             has no volume: need deposit.half_width > {nearest}, the distance \
                             from deposit.centre to the nearest cell centre (or a finer grid)"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `output.times` in (0, t_end] and increasing; the log series not too long.
    fn check_output_times(&self) -> Result<(), SceneError> {
        let o = &self.output;
        for (i, &t) in o.times.iter().enumerate() {
            let field = format!("output.times[{i}]");
            if !(t.is_finite() && t > 0.0 && t <= self.t_end) {
                return Err(invalid(
                    &field,
                    t,
                    format!("must be a finite number in (0, t_end = {}]", self.t_end),
                ));
            }
            if i > 0 && t <= o.times[i - 1] {
                return Err(invalid(
                    &field,
                    t,
                    format!(
                        "output.times must be strictly increasing, but output.times[{}] = {}",
                        i - 1,
                        o.times[i - 1]
                    ),
                ));
            }
        }
        if o.per_decade > 0 && o.t_min <= self.t_end {
            let count = o.per_decade as f64 * (self.t_end / o.t_min).log10() + 1.0;
            if count > MAX_LOG_OUTPUT_TIMES as f64 {
                return Err(invalid(
                    "output.per_decade",
                    o.per_decade,
                    format!(
                        "gives about {count:.0} log-spaced output times between output.t_min \
                         and t_end; at most {MAX_LOG_OUTPUT_TIMES} are allowed"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A deposit profile must parse and put some liquid on the grid.
    fn check_profile(&self, path: &Path) -> Result<(), SceneError> {
        let shown = format!("{:?}", path.display().to_string());
        let fail = |reason: String| Err(invalid("deposit.profile", &shown, reason));
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => return fail(format!("cannot read file: {e}")),
        };
        let profile = match Profile::parse(&text) {
            Ok(p) => p,
            Err(e) => {
                return fail(format!(
                    "{e} (must be a CSV file of rows `x, h_u`, x strictly increasing, h_u \
                     finite and >= 0)"
                ))
            }
        };
        let any = self.grid().x.iter().any(|&x| profile.eval(x) > 0.0);
        if !any {
            return fail(format!(
                "the profile is zero at every cell centre of the domain ({}, {}): the deposit \
                 must have a positive thickness somewhere inside the domain",
                self.domain.start(),
                self.domain.half_width
            ));
        }
        Ok(())
    }
}

fn check_readable(field: &str, path: &Path) -> Result<(), SceneError> {
    let shown = format!("{:?}", path.display().to_string());
    match std::fs::metadata(path) {
        Err(e) => Err(invalid(field, shown, format!("cannot read file: {e}"))),
        Ok(m) if !m.is_file() => Err(invalid(field, shown, "is not a regular file")),
        Ok(_) => match std::fs::File::open(path) {
            Ok(_) => Ok(()),
            Err(e) => Err(invalid(field, shown, format!("cannot read file: {e}"))),
        },
    }
}
