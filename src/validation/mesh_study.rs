//! Accuracy at equal cost: the moving mesh against the uniform grid, both measured against a
//! converged reference run (a uniform fine-grid file).
//!
//! For every mesh and cell count the scene is solved in memory; its outputs (on the scene's
//! uniform output grid of the same cell count, the moving mesh remapped conservatively) are
//! compared with the reference averaged onto that grid: the L1 distance of both layers over the
//! deposit volume at the comparison times, and the trapped fractions, the liquid extent and the
//! crest position at the end. Wall time and steps come from the same run.

use super::common::{l1_distance, restrict};
use super::report::{Table, Val};
use crate::model::grid::uniform_edges;
use crate::model::remap::remap;
use crate::model::UniformModel;
use crate::output::RunFile;
use crate::plot::Plot;
use crate::run::solve_in_memory;
use crate::scene::{MeshKind, Scene};
use std::path::Path;

/// The reference: profiles at the comparison times and the final diagnostics.
pub struct Reference {
    pub cells: usize,
    /// Cell edges of the reference grid.
    pub nodes: Vec<f64>,
    pub times: Vec<f64>,
    /// Interleaved `(h_u, h_l)` on the reference grid at each comparison time.
    pub states: Vec<Vec<f64>>,
    /// Diagnostics at the last comparison time, by name.
    pub last: Vec<(String, f64)>,
}

impl Reference {
    /// Read the comparison `times` (each must be an output time of the file) from a run file.
    pub fn read(path: &Path, times: &[f64]) -> Result<Reference, String> {
        let run = RunFile::open(path).map_err(|e| e.to_string())?;
        let mut states = Vec::new();
        let mut last_index = 0;
        for &t in times {
            let i = run
                .times
                .iter()
                .position(|&s| (s - t).abs() <= 1e-9 * t.abs().max(1.0))
                .ok_or_else(|| format!("{}: no output at t = {t}", path.display()))?;
            let (_, u, l) = RunFile::trajectory_row(path, i).map_err(|e| e.to_string())?;
            states.push(UniformModel::pack(&u, &l));
            last_index = i;
        }
        let last = run
            .diagnostics
            .iter()
            .map(|(n, v)| (n.clone(), v[last_index]))
            .collect();
        let dx = run.x.get(1).map_or(f64::NAN, |x1| x1 - run.x[0]);
        let nodes = uniform_edges(run.x[0], dx, run.x.len());
        Ok(Reference {
            cells: run.x.len(),
            nodes,
            times: times.to_vec(),
            states,
            last,
        })
    }

    /// State `i` averaged onto the uniform cells with edges `nodes` (the same domain):
    /// `k` whole fine cells per cell when the counts nest, else each cell the integral of
    /// the piecewise-constant reference over it (a conservative remap).
    fn state_on(&self, i: usize, nodes: &[f64]) -> Vec<f64> {
        let cells = nodes.len() - 1;
        if self.cells.is_multiple_of(cells) {
            return restrict(&self.states[i], self.cells / cells);
        }
        let (u, l) = UniformModel::unpack(&self.states[i]);
        UniformModel::pack(
            &remap(&self.nodes, &u, nodes),
            &remap(&self.nodes, &l, nodes),
        )
    }

    fn diag(&self, name: &str) -> f64 {
        self.last
            .iter()
            .find(|(n, _)| n == name)
            .map_or(f64::NAN, |(_, v)| *v)
    }
}

/// One run of the study.
#[derive(Debug, Clone)]
pub struct MeshRow {
    pub mesh: MeshKind,
    pub cells: usize,
    pub steps: u64,
    pub newton_failures: u64,
    pub wall: f64,
    /// L1 error of both layers over V at each comparison time.
    pub errors: Vec<f64>,
    pub below_spill: f64,
    pub inside_crests: f64,
    pub liquid_extent: f64,
    pub x_c: f64,
    pub status: String,
}

/// Run `scene` with `mesh` on `cells` cells and compare it with `reference`.
pub fn run_one(
    scene: &Scene,
    mesh: MeshKind,
    cells: usize,
    reference: &Reference,
) -> Result<MeshRow, String> {
    let mut s = scene.clone();
    s.domain.mesh = mesh;
    s.domain.cells = Some(cells);
    s.domain.dx = None;
    s.t_end = *reference.times.last().expect("a comparison time");
    s.output.times = reference.times.clone();
    s.output.per_decade = 0;
    let (setup, outcome, rec) = solve_in_memory(&s).map_err(|e| e.to_string())?;
    let dx = setup.grid.dx;
    let v = setup.initial.deposit_volume;
    let nodes = setup.grid.edges();
    let (lo, hi) = (reference.nodes[0], reference.nodes[reference.cells]);
    let (a, b) = (nodes[0], nodes[cells]);
    if (lo - a).abs() > 1e-9 * (b - a) || (hi - b).abs() > 1e-9 * (b - a) {
        return Err(format!(
            "the reference covers [{lo}, {hi}], the scene's grid [{a}, {b}]: they must be the same domain"
        ));
    }
    let mut errors = Vec::new();
    for (k, t) in reference.times.iter().enumerate() {
        let e = match rec.times.iter().position(|s| s == t) {
            Some(i) => l1_distance(&rec.states[i], &reference.state_on(k, &nodes), dx) / v,
            None => f64::NAN,
        };
        errors.push(e);
    }
    let d = setup.diagnostics(&s, &outcome.y);
    Ok(MeshRow {
        mesh,
        cells,
        steps: outcome.stats.steps,
        newton_failures: outcome.stats.newton_failures,
        wall: outcome.stats.wall_seconds,
        errors,
        below_spill: d.below_spill,
        inside_crests: d.inside_crests,
        liquid_extent: d.liquid_extent,
        x_c: d.x_c,
        status: outcome.status.tag().to_string(),
    })
}

pub fn mesh_name(m: MeshKind) -> &'static str {
    match m {
        MeshKind::Uniform => "uniform",
        MeshKind::Moving => "moving",
        MeshKind::Auto => "auto",
    }
}

/// The study's table (with the reference's own values in its first row) and its
/// work–precision plot (L1 error at the last comparison time against wall time).
pub fn report(rows: &[MeshRow], reference: &Reference) -> (Table, Plot) {
    let mut header = vec![
        "mesh".to_string(),
        "N".into(),
        "steps".into(),
        "Newton failures".into(),
        "wall s".into(),
    ];
    for t in &reference.times {
        header.push(format!("L1/V t={t}"));
    }
    for h in [
        "below_spill",
        "Δ below_spill",
        "inside_crests",
        "Δ inside_crests",
        "liquid_extent",
        "x_c",
        "status",
    ] {
        header.push(h.into());
    }
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut table = Table::new("mesh_study", &hdr);
    let (rb, ri) = (
        reference.diag("below_spill"),
        reference.diag("inside_crests"),
    );
    let mut first = vec![
        Val::S("reference (uniform)".into()),
        Val::I(reference.cells as u64),
        Val::S("".into()),
        Val::S("".into()),
        Val::S("".into()),
    ];
    first.extend(reference.times.iter().map(|_| Val::S("".into())));
    first.extend([
        Val::F(rb),
        Val::S("".into()),
        Val::F(ri),
        Val::S("".into()),
        Val::F(reference.diag("liquid_extent")),
        Val::F(reference.diag("x_c")),
        Val::S("".into()),
    ]);
    table.row(first);
    let mut plot = Plot::new(
        "mesh_study.png",
        "moving vs uniform mesh: error against wall time",
        "wall time (s)",
        "L1 error / V at the end, and |Δ below_spill|",
    );
    plot.log_x = true;
    plot.log_y = true;
    for mesh in [MeshKind::Uniform, MeshKind::Moving] {
        let sel: Vec<&MeshRow> = rows.iter().filter(|r| r.mesh == mesh).collect();
        plot.series(
            &format!("{} L1/V", mesh_name(mesh)),
            sel.iter()
                .map(|r| (r.wall, *r.errors.last().unwrap_or(&f64::NAN)))
                .collect(),
        );
        plot.series(
            &format!("{} |Δ below_spill|", mesh_name(mesh)),
            sel.iter()
                .map(|r| (r.wall, (r.below_spill - rb).abs()))
                .collect(),
        );
    }
    for r in rows {
        let mut row = vec![
            Val::S(mesh_name(r.mesh).into()),
            Val::I(r.cells as u64),
            Val::I(r.steps),
            Val::I(r.newton_failures),
            Val::F(r.wall),
        ];
        row.extend(r.errors.iter().map(|&e| Val::F(e)));
        row.extend([
            Val::F(r.below_spill),
            Val::F(r.below_spill - rb),
            Val::F(r.inside_crests),
            Val::F(r.inside_crests - ri),
            Val::F(r.liquid_extent),
            Val::F(r.x_c),
            Val::S(r.status.clone()),
        ]);
        table.row(row);
    }
    (table, plot)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reference on 10 cells of [−1, 1] (`h_u` = cell index, `h_l` = 1).
    fn reference() -> Reference {
        let u: Vec<f64> = (0..10).map(|i| i as f64).collect();
        Reference {
            cells: 10,
            nodes: (0..=10).map(|i| -1.0 + 0.2 * i as f64).collect(),
            times: vec![1.0],
            states: vec![UniformModel::pack(&u, &[1.0; 10])],
            last: Vec::new(),
        }
    }

    #[test]
    fn a_reference_is_averaged_onto_cells_that_do_not_nest() {
        let r = reference();
        let nodes: Vec<f64> = (0..=4).map(|i| -1.0 + 0.5 * i as f64).collect();
        let (u, l) = UniformModel::unpack(&r.state_on(0, &nodes));
        // the first cell [−1, −0.5]: fine cells 0 and 1 whole, half of cell 2
        assert!((u[0] - (0.0 * 0.2 + 1.0 * 0.2 + 2.0 * 0.1) / 0.5).abs() < 1e-14);
        // the integral is kept, and a constant stays constant
        let total: f64 = u.iter().map(|v| v * 0.5).sum();
        assert!((total - 45.0 * 0.2).abs() < 1e-12);
        assert!(l.iter().all(|v| (v - 1.0).abs() < 1e-14));
    }

    #[test]
    fn nesting_cells_take_whole_fine_cells() {
        let r = reference();
        let nodes: Vec<f64> = (0..=5).map(|i| -1.0 + 0.4 * i as f64).collect();
        let (u, _) = UniformModel::unpack(&r.state_on(0, &nodes));
        assert_eq!(u, vec![0.5, 2.5, 4.5, 6.5, 8.5]);
    }
}
