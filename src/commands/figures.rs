//! `levee figures --out DIR`: run every figure scene of `data/scenes/paper/` (embedded in the
//! binary, so it works from any directory) and make its PNGs.
//!
//! Each plain scene gives `DIR/<name>.h5` and `DIR/<name>.png` (profiles at the scene's
//! `output.times`, plus the time series); a sweep scene (figs 7 and 8a) runs its members into
//! `DIR/<name>/`, writes `DIR/<name>/summary.csv`, one PNG per member with a trajectory, and
//! `DIR/<name>.png` (trapped fraction against μ_s). Runs already complete with the same scene
//! are not recomputed and stopped ones are resumed, so an interrupted `levee figures` goes on
//! where it stopped.

use crate::commands::plot::{plot_run, plot_sweep};
use crate::commands::sweep::run_sweep;
use crate::run::{continue_scene, Continued, RunOptions};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// The figure scenes: `(file name, TOML text)`.
pub const FIGURE_SCENES: [(&str, &str); 8] = [
    (
        "fig2.toml",
        include_str!("../../data/scenes/paper/fig2.toml"),
    ),
    (
        "fig3.toml",
        include_str!("../../data/scenes/paper/fig3.toml"),
    ),
    (
        "fig4.toml",
        include_str!("../../data/scenes/paper/fig4.toml"),
    ),
    (
        "fig5.toml",
        include_str!("../../data/scenes/paper/fig5.toml"),
    ),
    (
        "fig6.toml",
        include_str!("../../data/scenes/paper/fig6.toml"),
    ),
    (
        "fig7.toml",
        include_str!("../../data/scenes/paper/fig7.toml"),
    ),
    (
        "fig8a.toml",
        include_str!("../../data/scenes/paper/fig8a.toml"),
    ),
    (
        "fig8b.toml",
        include_str!("../../data/scenes/paper/fig8b.toml"),
    ),
];

/// Snapshot times of a figure scene's profile plot: `t = 0` and its explicit output times.
fn snapshot_times(scene: &Scene) -> Vec<f64> {
    let mut t = vec![0.0];
    t.extend(scene.output.times.iter().copied());
    t
}

/// Run one figure scene (sweep or not) into `dir` and plot it. Returns the PNGs written.
pub fn figure(
    scene: &Scene,
    dir: &Path,
    threads: usize,
    overrides_note: &str,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let png = dir.join(format!("{}.png", scene.name));
    if scene.sweep.is_some() {
        let sub = dir.join(&scene.name);
        let rep = run_sweep(scene, &sub, threads, false, None)?;
        if let Some((m, e)) = rep.failed.first() {
            return Err(format!("{}: member {m} failed: {e}", scene.name));
        }
        let mut pngs = Vec::new();
        for row in &rep.rows {
            let member_png = row.file.with_extension("png");
            if plot_run(&row.file, &snapshot_times(scene), &member_png).is_ok() {
                pngs.push(member_png);
            }
        }
        plot_sweep(&rep.summary, &png)?;
        pngs.push(png);
        eprintln!(
            "{}{}: {} members ({} already done), {}",
            scene.name,
            overrides_note,
            rep.rows.len(),
            rep.skipped,
            rep.summary.display()
        );
        return Ok(pngs);
    }
    let h5 = dir.join(format!("{}.h5", scene.name));
    let opts = RunOptions {
        output: Some(h5.clone()),
        force: true,
        progress: false,
        interrupt: None,
    };
    match continue_scene(scene, &opts).map_err(|e| e.to_string())? {
        Continued::AlreadyComplete(_) => eprintln!("{}: already complete", h5.display()),
        Continued::Ran(summary) => {
            eprint!("{}", summary.report());
            if !summary.status.is_completed() {
                return Err(format!("{}: {}", scene.name, summary.status));
            }
        }
    }
    plot_run(&h5, &snapshot_times(scene), &png)?;
    Ok(vec![png])
}

/// Run every figure scene whose name contains one of `only` (all if empty), applying
/// `overrides` (e.g. `domain.dx=0.02` for a quick look) to each.
pub fn figures(
    dir: &Path,
    only: &[String],
    overrides: &[String],
    threads: usize,
) -> Result<Vec<PathBuf>, String> {
    let mut pngs = Vec::new();
    let note = if overrides.is_empty() {
        String::new()
    } else {
        format!(" (with {})", overrides.join(" "))
    };
    for (file, text) in FIGURE_SCENES {
        let stem = file.trim_end_matches(".toml");
        if !only.is_empty() && !only.iter().any(|o| stem.contains(o.as_str())) {
            continue;
        }
        let scene = Scene::from_toml_str(text, overrides).map_err(|e| format!("{file}: {e}"))?;
        pngs.extend(figure(&scene, dir, threads, &note)?);
    }
    Ok(pngs)
}

#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "figures")]
    out: PathBuf,
    /// Only the figures whose names contain one of these strings (e.g. fig2, fig8a).
    #[arg(long = "only", value_name = "NAME")]
    only: Vec<String>,
    /// Override a key of every figure scene (e.g. `--set domain.dx=0.02` for a quick look).
    #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Threads for sweep members (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

/// `levee figures --out DIR [--only NAME] [--set k=v] [--threads N]`: print the PNGs
/// written; exit 1 if a figure failed.
pub fn cli(a: Args) -> std::process::ExitCode {
    match figures(&a.out, &a.only, &a.set, a.threads) {
        Ok(pngs) => {
            for p in &pngs {
                println!("{}", p.display());
            }
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee figures: {e}");
            std::process::ExitCode::from(1)
        }
    }
}
