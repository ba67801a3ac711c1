//! End to end: scene → model → BDF/RK4 → HDF5 → read back.

use levee::output::RunFile;
use levee::run::{run_scene, solve_in_memory, RunOptions};
use levee::scene::{Method, Scene};
use levee_solvers::Status;

fn short_scene(extra: &[&str]) -> Scene {
    let mut o: Vec<String> = vec![
        "t_end=0.1".into(),
        "output.times=[0.01, 0.1]".into(),
        "output.per_decade=0".into(),
        "domain.dx=0.02".into(),
    ];
    o.extend(extra.iter().map(|s| s.to_string()));
    Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &o).expect("valid scene")
}

/// Runs `scene` into the file `path` (overwriting it).
fn run_to(scene: &Scene, path: &std::path::Path) -> levee::run::RunSummary {
    let opts = RunOptions {
        output: Some(path.to_path_buf()),
        force: true,
        ..RunOptions::default()
    };
    run_scene(scene, &opts).unwrap()
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("levee-test-{}-{name}.h5", std::process::id()))
}

/// RK4 and BDF on the same semi-discretisation agree to 1e-4 (max abs, both layers)
/// at t = 0.1 on Δx = 0.02.
#[test]
fn rk4_and_bdf_agree_on_a_short_scene() {
    // both on the paper's uniform grid (RK4's mesh; "auto" would give BDF the moving mesh)
    let bdf = short_scene(&[
        "solver.rtol=1e-8",
        "solver.atol=1e-10",
        "domain.mesh=\"uniform\"",
    ]);
    // RK4 at the largest stable fraction of Δx²/α for this deposit (0.25 diverges in stage 1)
    let rk4 = short_scene(&["solver.method=\"rk4\"", "solver.rk4_factor=0.1"]);
    assert_eq!(rk4.solver.method, Method::Rk4);
    let (_, ob, rb) = solve_in_memory(&bdf).unwrap();
    let (_, or, rr) = solve_in_memory(&rk4).unwrap();
    assert_eq!(ob.status, Status::Completed);
    assert_eq!(or.status, Status::Completed);
    assert_eq!(rb.times, rr.times);
    for (yb, yr) in rb.states.iter().zip(&rr.states) {
        let d = yb
            .iter()
            .zip(yr)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(d <= 1e-4, "max |BDF - RK4| = {d:e}");
    }
}

/// A run writes the documented file; `inspect` reads it back; mass of each layer is
/// conserved to 1e-10 relative.
#[test]
fn run_writes_a_file_that_reads_back() {
    let path = temp("run");
    let scene = short_scene(&["t_end=1", "output.times=[0.1, 1]", "output.per_decade=2"]);
    let summary = run_to(&scene, &path);
    assert!(summary.status.is_completed(), "{}", summary.status);
    let (du, dl) = summary.mass_change();
    assert!(
        du.abs() < 1e-10 && dl.abs() < 1e-10,
        "mass change {du:e} {dl:e}"
    );
    let run = RunFile::open(&path).unwrap();
    assert_eq!(run.status, "complete");
    assert!(run.has_trajectory);
    let mut expected = vec![0.0];
    expected.extend(scene.output_times());
    assert_eq!(run.times, expected);
    assert_eq!(run.x.len(), scene.cells());
    assert_eq!(run.final_t, Some(1.0));
    let mass_u = &run
        .diagnostics
        .iter()
        .find(|(n, _)| n == "mass_u")
        .unwrap()
        .1;
    let rel = (mass_u[mass_u.len() - 1] - mass_u[0]) / mass_u[0];
    assert!(rel.abs() < 1e-10);
    // the stored scene is the resolved scene
    let back = Scene::from_toml_str(&run.scene_toml, &[]).unwrap();
    assert_eq!(back, scene);
    assert!(run.solver.iter().any(|(k, v)| k == "steps" && v != "0"));
    // refusing to overwrite
    let again = run_scene(
        &scene,
        &RunOptions {
            output: Some(path.clone()),
            ..RunOptions::default()
        },
    );
    assert!(again.is_err());
    let _ = std::fs::remove_file(&path);
}

/// A scene can switch the trajectory off and keep only diagnostics and the final state.
#[test]
fn trajectory_off_keeps_diagnostics_and_final_state() {
    let path = temp("notraj");
    let scene = short_scene(&["output.trajectory=false"]);
    let summary = run_to(&scene, &path);
    assert!(summary.status.is_completed());
    let run = RunFile::open(&path).unwrap();
    assert!(!run.has_trajectory);
    assert_eq!(run.times.len(), 3);
    assert!(run.final_h_u.is_some());
    let _ = std::fs::remove_file(&path);
}

/// Positivity and symmetry of a symmetric deposit through stage 1 (on the whole domain: a
/// half-domain solve would be symmetric by construction).
#[test]
fn stage_one_stays_positive_and_symmetric() {
    let scene = short_scene(&["domain.mirror=false"]);
    let (setup, out, rec) = solve_in_memory(&scene).unwrap();
    assert!(out.status.is_completed());
    let n = setup.solved_grid().cells();
    for y in &rec.states {
        let (hu, hl) = levee::model::UniformModel::unpack(y);
        assert!(hu.iter().all(|&v| v > 0.0) && hl.iter().all(|&v| v > 0.0));
        for j in 0..n / 2 {
            assert!(
                (hu[j] - hu[n - 1 - j]).abs() < 1e-8,
                "asymmetric h_u at {j}"
            );
            assert!(
                (hl[j] - hl[n - 1 - j]).abs() < 1e-8,
                "asymmetric h_l at {j}"
            );
        }
    }
}

/// The mirror-symmetric half domain reproduces the whole-domain solve: same output times,
/// whole-domain states, agreement to the solver tolerance, half the unknowns.
#[test]
fn mirror_half_domain_matches_whole_domain() {
    // on the uniform grid, where the half-domain is exactly the whole domain's right half
    let tight = [
        "t_end=1",
        "output.times=[0.1, 1]",
        "solver.rtol=1e-8",
        "solver.atol=1e-10",
        "domain.mesh=\"uniform\"",
    ];
    let with = |extra: &str| {
        let mut o: Vec<&str> = tight.to_vec();
        o.push(extra);
        short_scene(&o)
    };
    let full = with("domain.mirror=false");
    let half = with("domain.mirror=true");
    // "auto" (the default) takes the half-domain for this symmetric scene, the whole domain
    // once the deposit is off centre
    assert!(short_scene(&tight).solves_half_domain() && half.solves_half_domain());
    assert!(!full.solves_half_domain() && !with("deposit.centre=0.5").solves_half_domain());
    let (sf, of, rf) = solve_in_memory(&full).unwrap();
    let (sh, oh, rh) = solve_in_memory(&half).unwrap();
    assert!(of.status.is_completed() && oh.status.is_completed());
    assert_eq!(sh.solved_grid().cells() * 2, sf.solved_grid().cells());
    assert_eq!(rf.times, rh.times);
    for (a, b) in rf.states.iter().zip(&rh.states) {
        assert_eq!(a.len(), b.len());
        let d = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-5, "max |full - mirrored| = {d:e}");
    }
    assert_eq!(of.y.len(), oh.y.len());
    // a mirrored scene needs a centred deposit
    let bad = Scene::from_toml_str(
        levee::scene::DEFAULT_SCENE_TOML,
        &["domain.mirror=true".into(), "deposit.centre=0.5".into()],
    );
    assert!(bad.unwrap_err().to_string().contains("domain.mirror"));
}

/// An axisymmetric run writes the geometry attribute of `/grid`, conserves both
/// volumes of revolution, keeps its diagnostics radial and reads back; mirror and an
/// off-axis deposit are refused with the field named.
#[test]
fn axisymmetric_run_writes_r_and_conserves_volumes() {
    let path = temp("axisym");
    let scene = short_scene(&[
        "domain.geometry=\"axisymmetric\"",
        "domain.dx=0.05",
        "t_end=1",
        "output.times=[0.1, 1]",
    ]);
    assert_eq!(scene.cells(), 200);
    let summary = run_to(&scene, &path);
    assert!(summary.status.is_completed(), "{}", summary.status);
    let (du, dl) = summary.mass_change();
    assert!(du.abs() < 1e-12 && dl.abs() < 1e-12, "{du:e} {dl:e}");
    // the cone's volume of revolution, π/3, on the annuli
    let v = summary.deposit_volume;
    assert!((v - std::f64::consts::PI / 3.0).abs() < 2e-3, "{v}");
    assert!(summary.warnings.is_empty(), "{:?}", summary.warnings);
    assert!(summary.last.x_c > 1.0 && summary.last.x_c < 10.0);
    {
        let f = hdf5::File::open(&path).unwrap();
        let g = f.group("grid").unwrap();
        let geometry: hdf5::types::VarLenUnicode =
            g.attr("geometry").unwrap().read_scalar().unwrap();
        assert_eq!(geometry.as_str(), "axisymmetric");
        assert!(f.link_exists("grid/x"));
    }
    let run = RunFile::open(&path).unwrap();
    assert_eq!(run.x.len(), 200);
    assert!((run.x[0] - 0.025).abs() < 1e-15);
    let _ = std::fs::remove_file(&path);
    for (bad, field) in [
        ("domain.mirror=true", "domain.mirror"),
        ("deposit.centre=0.5", "deposit.centre"),
    ] {
        let e = Scene::from_toml_str(
            levee::scene::DEFAULT_SCENE_TOML,
            &["domain.geometry=\"axisymmetric\"".into(), bad.into()],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(field), "{e}");
    }
    let e = Scene::from_toml_str(
        levee::scene::DEFAULT_SCENE_TOML,
        &["domain.geometry=\"conical\"".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("domain.geometry") && e.contains("axisymmetric"),
        "{e}"
    );
}
