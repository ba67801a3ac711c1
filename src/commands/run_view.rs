//! A run file opened for plotting: its scene and grid, the yield test's parameters and the
//! window where anything happened, shared by the static plot ([`super::plot::plot_run`]) and
//! the animation ([`super::animate`]). The drawing itself is `crate::plot`'s.

use crate::analysis::diagnostics::{yielded_faces, DiagnosticParams};
use crate::model::grid::{Geometry, Grid};
use crate::output::RunFile;
use crate::plot::profile::Profile;
use crate::scene::Scene;
use std::path::Path;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A diagnostic's series from a run file.
pub(super) fn series<'a>(run: &'a RunFile, name: &str) -> Option<&'a [f64]> {
    run.diagnostics
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_slice())
}

/// Deposit volume of a run: `mass_u(0) - film * width` (the `x_f` diagnostic gives it too).
pub(super) fn initial_volume(run: &RunFile, grid: &Grid) -> f64 {
    let scene = Scene::from_stored(&run.scene_toml, &[]).unwrap_or_default();
    let film_volume = grid.integrate(&vec![scene.regularisation.film; grid.cells()]);
    series(run, "mass_u")
        .and_then(|v| v.first().copied())
        .map(|m| m - film_volume)
        .filter(|v| *v > 0.0)
        .unwrap_or(1.0)
}

pub(super) fn fmt_t(t: f64) -> String {
    if t == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&t.abs()) {
        format!("{}", (t * 1e4).round() / 1e4)
    } else {
        format!("{t:.3e}")
    }
}

/// A run file opened for plotting: its scene and grid, the yield test's parameters and the
/// x window where anything happened (shared by [`super::plot::plot_run`] and the animation).
pub(crate) struct RunView {
    pub(crate) run: RunFile,
    pub(crate) scene: Scene,
    grid: Grid,
    params: DiagnosticParams,
    window: (f64, f64),
}

impl RunView {
    /// Open `file`; needs its trajectory (`output.trajectory = true`).
    pub(crate) fn open(file: &Path) -> Result<RunView, String> {
        let run = RunFile::open(file).map_err(err)?;
        if !run.has_trajectory {
            return Err(format!(
                "{}: no trajectory stored (output.trajectory = false): nothing to plot",
                file.display()
            ));
        }
        let scene = Scene::from_stored(&run.scene_toml, &[])
            .map_err(|e| format!("{}: stored scene: {e}", file.display()))?;
        let grid = Grid::of(scene.domain.geometry, scene.domain.half_width, run.x.len());
        let volume = initial_volume(&run, &grid);
        let params = DiagnosticParams {
            centre: scene.deposit.centre,
            film: scene.regularisation.film,
            deposit_volume: volume,
            mu_s: scene.physics.mu_s,
            bed: scene.bed.thickness,
        };
        // x window: where anything happened, with a margin
        let reach = ["liquid_extent", "x_c"]
            .iter()
            .filter_map(|n| series(&run, n))
            .flat_map(|v| v.iter().copied())
            .filter(|v| v.is_finite())
            .fold(scene.deposit.half_width, f64::max);
        let half = (reach * 1.15 + 0.3).min(scene.domain.half_width);
        let window = match grid.geometry {
            Geometry::Planar => (scene.deposit.centre - half, scene.deposit.centre + half),
            Geometry::Axisymmetric => (0.0, half),
        };
        Ok(RunView {
            run,
            scene,
            grid,
            params,
            window,
        })
    }

    /// `name  t = …` (the scene's name only if `with_name`), with seconds in dimensional mode.
    pub(crate) fn caption(&self, t: f64, with_name: bool) -> String {
        format!(
            "{}  t = {}{}",
            if with_name {
                self.scene.name.as_str()
            } else {
                ""
            },
            fmt_t(t),
            self.scene
                .physical
                .as_ref()
                .map(|p| format!(" ({} s)", fmt_t(t * p.derive().t_g)))
                .unwrap_or_default()
        )
    }

    /// The profile panel of one state: grains, liquid and the yielded band, heights up to
    /// `y_top`, in the window where anything happened.
    pub(crate) fn profile<'a>(
        &'a self,
        caption: String,
        (h_u, h_l): (&'a [f64], &'a [f64]),
        y_top: f64,
    ) -> Profile<'a> {
        Profile {
            caption,
            coordinate: self.grid.geometry.coordinate(),
            x: &self.run.x,
            h_u,
            h_l,
            yielded: yielded_faces(&self.grid, h_u, h_l, &self.params),
            window: self.window,
            y_top,
        }
    }

    /// A diagnostic against `log10 t` (the rows with t > 0 and a finite value).
    pub(crate) fn log_series(&self, name: &str) -> Vec<(f64, f64)> {
        let Some(v) = series(&self.run, name) else {
            return Vec::new();
        };
        self.run
            .times
            .iter()
            .zip(v)
            .filter(|(&t, y)| t > 0.0 && y.is_finite())
            .map(|(&t, &y)| (t.log10(), y))
            .collect()
    }
}
