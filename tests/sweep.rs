//! Sweeps: members, parallel run with resume, and the plan/collect round trip
//! (running the planned `levee run` commands directly, as a Slurm array task would).

use levee::commands::sweep::{
    collect, members, plan, read_csv, run_sweep, COMMANDS_FILE, SLURM_FILE,
};
use levee::scene::{Scene, Shape};
use std::path::PathBuf;

fn tiny() -> Scene {
    let text = r#"
name = "tiny"
t_end = 0.02
[domain]
half_width = 4.0
dx = 0.05
[output]
times = [0.01, 0.02]
per_decade = 0
[sweep]
mu_s = [0.1, 0.3]
shape = ["triangle", "quartic"]
"#;
    Scene::from_toml_str(text, &[]).unwrap()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("levee-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn members_cover_the_product_with_equal_volume() {
    let base = tiny();
    let m = members(&base);
    assert_eq!(m.len(), 4);
    let names: Vec<&str> = m.iter().map(|m| m.name.as_str()).collect();
    assert!(names.contains(&"tiny-quartic-alpha1-mu0.3"), "{names:?}");
    for mm in &m {
        assert!(mm.scene.sweep.is_none());
        let v = levee::model::initial::shape_volume(
            &mm.scene.deposit.mound(),
            mm.scene.domain.geometry,
        );
        assert!((v - 1.0).abs() < 1e-12, "{}: {v}", mm.name);
        if mm.scene.deposit.shape == Shape::Quartic {
            assert!((mm.scene.deposit.height - 15.0 / 16.0).abs() < 1e-12);
        }
        mm.scene.validate().unwrap();
    }
    // a bad sweep value names its field
    let e = Scene::from_toml_str("[sweep]\nmu_s = [0.1, -1]\n", &[]).unwrap_err();
    assert!(e.to_string().contains("sweep.mu_s[1]"), "{e}");
}

/// An interrupted sweep (Ctrl-C / SIGTERM set the flag) starts no further member and says so;
/// run again without the interrupt, it does them all.
#[test]
fn an_interrupted_sweep_starts_no_member_and_resumes() {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let base = tiny();
    let dir = temp("interrupted");
    let flag = Arc::new(AtomicBool::new(true));
    let rep = run_sweep(&base, &dir, 2, true, Some(flag)).unwrap();
    assert_eq!(rep.failed.len(), 4, "{:?}", rep.failed);
    assert!(rep.failed.iter().all(|(_, e)| e.contains("interrupted")));
    assert!(rep.rows.is_empty());
    let rep = run_sweep(&base, &dir, 2, true, None).unwrap();
    assert!(rep.failed.is_empty() && rep.rows.len() == 4 && rep.skipped == 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_collect_round_trip_matches_a_local_sweep_and_resumes() {
    let base = tiny();
    // local parallel sweep
    let local = temp("local");
    let rep = run_sweep(&base, &local, 2, true, None).unwrap();
    assert_eq!(rep.rows.len(), 4);
    assert!(rep.failed.is_empty(), "{:?}", rep.failed);
    assert_eq!(rep.skipped, 0);
    assert!(rep.rows.iter().all(|r| r.status == "complete"));
    // resume: nothing recomputed
    let again = run_sweep(&base, &local, 2, true, None).unwrap();
    assert_eq!(again.skipped, 4);

    // plan, then run every planned command directly, then collect
    let dir = temp("plan");
    let files = plan(&base, &dir, env!("CARGO_BIN_EXE_levee")).unwrap();
    assert_eq!(files.len(), 4);
    let slurm = std::fs::read_to_string(dir.join(SLURM_FILE)).unwrap();
    assert!(slurm.contains("#SBATCH --array=0-3"), "{slurm}");
    let commands = std::fs::read_to_string(dir.join(COMMANDS_FILE)).unwrap();
    assert_eq!(commands.lines().count(), 4);
    for line in commands.lines() {
        let status = std::process::Command::new("sh")
            .arg("-c")
            .arg(line)
            .current_dir(&dir)
            .status()
            .unwrap();
        assert!(status.success(), "{line}");
    }
    let (summary, rows, missing) = collect(&dir).unwrap();
    assert!(missing.is_empty(), "{missing:?}");
    assert_eq!(rows.len(), 4);
    // the collected table equals the local one (same members, same numbers)
    let (h1, r1) = read_csv(&std::fs::read_to_string(&summary).unwrap());
    let (h2, r2) = read_csv(&std::fs::read_to_string(&rep.summary).unwrap());
    assert_eq!(h1, h2);
    let strip = |rows: Vec<Vec<String>>| -> Vec<Vec<String>> {
        rows.into_iter()
            .map(|mut r| {
                r.pop(); // file path differs
                r
            })
            .collect()
    };
    assert_eq!(strip(r1), strip(r2));
    let tf = h1.iter().position(|h| h == "trapped_fraction").unwrap();
    assert!(h1.iter().any(|h| h == "t_12"));
    let _ = tf;
    // a missing member is reported
    std::fs::remove_file(dir.join("tiny-triangle-alpha1-mu0.1.h5")).unwrap();
    let (_, rows, missing) = collect(&dir).unwrap();
    assert_eq!((rows.len(), missing.len()), (3, 1));
    // the sweep plot reads the summary
    let png = dir.join("fig.png");
    levee::commands::plot::plot_sweep(&rep.summary, &png).unwrap();
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let series =
        levee::commands::plot::sweep_series(&std::fs::read_to_string(&rep.summary).unwrap())
            .unwrap();
    assert_eq!(series.len(), 2);
    assert!(series.iter().all(|s| s.points.len() == 2));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&local);
}

/// A `dx` list runs every point on each grid; the summary gets a Richardson table
/// that agrees with `levee::analysis::richardson::estimate` on the members' own values, and the plot
/// draws the estimate.
#[test]
fn several_grids_give_a_richardson_estimate_per_point() {
    let text = r#"
name = "grids"
t_end = 0.02
[domain]
half_width = 4.0
[output]
times = [0.02]
per_decade = 0
trajectory = false
[sweep]
mu_s = [0.1]
dx = [0.2, 0.1, 0.05]
"#;
    let base = Scene::from_toml_str(text, &[]).unwrap();
    let m = members(&base);
    let names: Vec<&str> = m.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "grids-triangle-alpha1-mu0.1-dx0.2",
            "grids-triangle-alpha1-mu0.1-dx0.1",
            "grids-triangle-alpha1-mu0.1-dx0.05"
        ]
    );
    assert_eq!(m[2].scene.cells(), 160);
    let e = Scene::from_toml_str("[sweep]\ndx = [0.1, 0]\n", &[]).unwrap_err();
    assert!(e.to_string().contains("sweep.dx[1]"), "{e}");

    let dir = temp("grids");
    let rep = run_sweep(&base, &dir, 2, true, None).unwrap();
    assert!(rep.failed.is_empty(), "{:?}", rep.failed);
    let (header, rows) = read_csv(&std::fs::read_to_string(&rep.summary).unwrap());
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| {
            (
                r[col("dx")].parse().unwrap(),
                r[col("trapped_fraction")].parse().unwrap(),
            )
        })
        .collect();
    let want = levee::analysis::richardson::estimate(&pts).unwrap();
    let (rh, rr) = read_csv(&std::fs::read_to_string(dir.join("richardson.csv")).unwrap());
    assert_eq!(rr.len(), 1);
    let rc = |n: &str| rh.iter().position(|h| h == n).unwrap();
    assert_eq!(rr[0][rc("grids")], "3");
    let got: f64 = rr[0][rc("richardson_estimate")].parse().unwrap();
    assert_eq!(got, want.value);
    let series =
        levee::commands::plot::sweep_series(&std::fs::read_to_string(&rep.summary).unwrap())
            .unwrap();
    assert_eq!(series.len(), 1);
    assert_eq!(series[0].points, vec![(0.1, want.value, Some(want.error))]);
    let png = dir.join("fig.png");
    levee::commands::plot::plot_sweep(&rep.summary, &png).unwrap();
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The converged fig-7 / fig-8a scenes give every point three moving meshes of
/// N = 500, 1000, 2000 cells (the sweep's `dx` is 2X/N), on a domain whose half-domain the
/// moving mesh accepts, with the mesh and the mirror set explicitly.
#[test]
fn converged_figure_scenes_sweep_moving_meshes_of_500_1000_2000_cells() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/paper");
    for (file, points) in [("fig8a-converged.toml", 40), ("fig7-converged.toml", 4)] {
        let base = Scene::from_file(&dir.join(file), &[]).unwrap();
        let m = members(&base);
        assert_eq!(m.len(), 3 * points, "{file}");
        for (k, mm) in m.iter().enumerate() {
            let s = &mm.scene;
            assert_eq!(s.domain.mesh, levee::scene::MeshKind::Moving, "{file}");
            assert_eq!(s.domain.mirror, levee::scene::types::Mirror::On, "{file}");
            assert_eq!(s.cells(), [500, 1000, 2000][k % 3], "{}", mm.name);
        }
        // the moving mesh's half-domain layout accepts the domain (same for every member)
        for mm in &m[..3] {
            levee::run::Setup::new(&mm.scene).unwrap_or_else(|e| panic!("{}: {e}", mm.name));
        }
    }
    let uniform = Scene::from_file(&dir.join("fig8a-converged-uniform.toml"), &[]).unwrap();
    assert_eq!(uniform.domain.mesh, levee::scene::MeshKind::Uniform);
    assert_eq!(uniform.domain.mirror, levee::scene::types::Mirror::On);
    assert_eq!(members(&uniform).len(), 2 * 20);
}
