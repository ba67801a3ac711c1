//! `levee converge --mesh-study`: the moving mesh against the uniform grid, both against a
//! converged reference run file (`crate::validation::mesh_study`), into `DIR/MESH_STUDY.md`.

use crate::plot::render;
use crate::scene::{MeshKind, Scene};
use crate::validation::mesh_study::{mesh_name, report, run_one, MeshRow, Reference};
use crate::validation::report::git_revision;
use std::path::{Path, PathBuf};

/// What a mesh study runs: the scene, cell counts and meshes, and the reference file and its
/// comparison times.
pub struct MeshStudy {
    pub scene: Scene,
    pub cells: Vec<usize>,
    pub meshes: Vec<MeshKind>,
    pub reference: PathBuf,
    pub times: Vec<f64>,
}

/// Every mesh × cell count, written to `out/MESH_STUDY.md` (with
/// CSV and PNG) as each run finishes, so a stopped study keeps what it did.
pub fn mesh_study_command(
    study: &MeshStudy,
    out: &Path,
    command: &str,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<MeshRow>, String> {
    let MeshStudy {
        scene,
        cells,
        meshes,
        reference: reference_path,
        times,
    } = study;
    let reference = Reference::read(reference_path, times)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut rows = Vec::new();
    for &n in cells.iter() {
        for &mesh in meshes.iter() {
            let r = run_one(scene, mesh, n, &reference)?;
            log(&format!(
                "{} N = {n}: {} steps, {:.2} s, L1/V {:?}, below_spill {:.4}",
                mesh_name(mesh),
                r.steps,
                r.wall,
                r.errors,
                r.below_spill
            ));
            rows.push(r);
            let (table, plot) = report(&rows, &reference);
            let md = format!(
                "# Moving mesh against the uniform grid\n\nCommand: `{command}` (commit {}).\n\
                 Reference: `{}` ({} cells). Errors: L1 of both layers over the deposit volume \
                 against the reference averaged onto each run's output grid; Δ: run minus \
                 reference at t = {}.\n\n{}\n![work-precision](mesh_study.png)\n",
                git_revision(),
                reference_path.display(),
                reference.cells,
                times.last().copied().unwrap_or(f64::NAN),
                table.markdown()
            );
            let write = |name: &str, text: &str| {
                std::fs::write(out.join(name), text).map_err(|e| format!("{name}: {e}"))
            };
            write("MESH_STUDY.md", &md)?;
            write("mesh_study.csv", &table.csv())?;
            render(&plot, &out.join(&plot.file))?;
        }
    }
    Ok(rows)
}
