//! Every run's own error bar (`output.error_estimate`): what the run writes is
//! `analysis::richardson` applied to three separate runs on N, N / 2 and N / 4 cells, exactly,
//! on both meshes; the summary carries it; an interrupted estimate leaves no group and is
//! completed later.

use levee::analysis::diagnostics::DIAGNOSTICS;
use levee::analysis::richardson::asymptotic_estimate;
use levee::output::{read_extrapolated, RunFile};
use levee::run::error_estimate::{estimate_run, pending};
use levee::run::{run_scene, RunOptions, RunSummary};
use levee::scene::{MeshKind, Scene};
use levee_solvers::Status;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

fn scene(cells: usize, extra: &[&str]) -> Scene {
    let mut o: Vec<String> = vec![
        "t_end=1".into(),
        "output.times=[0.1, 0.5]".into(),
        "output.per_decade=3".into(),
        format!("domain.cells={cells}"),
    ];
    o.extend(extra.iter().map(|s| s.to_string()));
    Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &o).expect("valid scene")
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "levee-test-{}-errbar-{name}.h5",
        std::process::id()
    ))
}

fn run_to(scene: &Scene, path: &Path) -> RunSummary {
    let opts = RunOptions {
        output: Some(path.to_path_buf()),
        force: true,
        ..RunOptions::default()
    };
    run_scene(scene, &opts).unwrap()
}

/// The estimate of a run on `n` cells against three separate runs: same diagnostics bit for
/// bit, and every written value, order and GCI that of `asymptotic_estimate` on them (NaN
/// exactly where it gives none).
fn written_equals_three_runs(mesh: &str, n: usize) {
    let set = [mesh];
    let fine = scene(n, &[&set[..], &["output.error_estimate=true"]].concat());
    let path = temp(&format!("{mesh}-fine"));
    let summary = run_to(&fine, &path);
    assert!(summary.status.is_completed());
    let report = summary.report();
    let line = report
        .lines()
        .find(|l| l.contains("trapped fraction"))
        .unwrap();
    assert!(
        line.contains("(extrapolated ") || line.contains("(no extrapolation: "),
        "{line}"
    );
    assert!(report.contains("in /diagnostics_extrapolated"), "{report}");
    let (status, group) = read_extrapolated(&path).unwrap();
    assert!(status.unwrap().starts_with("complete"));
    let e = group.expect("the group is written");
    assert_eq!(e.cells, [n as u64, n as u64 / 2, n as u64 / 4]);

    let runs: Vec<RunFile> = [1, 2, 4]
        .iter()
        .map(|&k| {
            let p = temp(&format!("{mesh}-sep{k}"));
            let s = scene(n / k, &set);
            let sum = run_to(&s, &p);
            assert!(sum.status.is_completed() && sum.error_estimate.is_none());
            let run = RunFile::open(&p).unwrap();
            let _ = std::fs::remove_file(&p);
            run
        })
        .collect();
    let file = RunFile::open(&path).unwrap();
    assert_eq!(file.times, e.t);
    assert_eq!(runs[0].times, e.t);
    assert_eq!(
        file.diagnostics, runs[0].diagnostics,
        "the run itself is unchanged"
    );
    let dx = |k: usize| scene(n / k, &set).dx();
    let mut numbers = 0;
    for (name, _, _) in DIAGNOSTICS {
        let s = e.get(name).unwrap();
        let col = |r: &RunFile| {
            r.diagnostics
                .iter()
                .find(|(m, _)| m == name)
                .unwrap()
                .1
                .clone()
        };
        let [c1, c2, c4] = [col(&runs[0]), col(&runs[1]), col(&runs[2])];
        assert_eq!(s.coarse[0], c2, "{name} on N/2");
        assert_eq!(s.coarse[1], c4, "{name} on N/4");
        for i in 0..e.t.len() {
            let est = asymptotic_estimate(&[(dx(4), c4[i]), (dx(2), c2[i]), (dx(1), c1[i])]);
            let same = |a: f64, b: Option<f64>| match b {
                Some(b) => a == b,
                None => a.is_nan(),
            };
            assert!(same(s.value[i], est.map(|e| e.value)), "{name} at {i}");
            assert!(same(s.order[i], est.and_then(|e| e.order)), "{name} at {i}");
            assert!(same(s.gci[i], est.map(|e| e.error)), "{name} at {i}");
            numbers += usize::from(est.is_some());
        }
    }
    assert!(numbers > 0, "no diagnostic in the asymptotic range at all");
    let _ = std::fs::remove_file(&path);
}

#[test]
fn moving_mesh_run_writes_the_richardson_of_three_runs() {
    assert_eq!(scene(200, &[]).mesh(), MeshKind::Moving);
    written_equals_three_runs("domain.mesh=\"auto\"", 200);
}

#[test]
fn uniform_grid_run_writes_the_richardson_of_three_runs() {
    written_equals_three_runs("domain.mesh=\"uniform\"", 200);
}

/// An interrupted coarse run leaves the run whole, no group and a `not computed` status;
/// `pending` finds it and a later estimate writes the group.
#[test]
fn an_interrupted_estimate_leaves_no_group_and_is_completed_later() {
    let s = scene(
        200,
        &["output.error_estimate=true", "domain.mesh=\"uniform\""],
    );
    let path = temp("interrupted");
    let mut plain = s.clone();
    plain.output.error_estimate = false;
    run_to(&plain, &path);
    // the file of a complete run whose scene asks for an estimate: as after a kill
    let stopped = Arc::new(AtomicBool::new(true));
    let e = estimate_run(&s, &path, &Status::Completed, Some(stopped)).unwrap();
    let why = e.result.unwrap_err();
    assert!(
        why.contains("N/2 = 100") && why.contains("interrupted"),
        "{why}"
    );
    let (status, group) = read_extrapolated(&path).unwrap();
    assert!(status.unwrap().starts_with("not computed"));
    assert!(group.is_none());
    // `pending` reads the scene from the file: this one was written without the key
    assert!(pending(&path).unwrap().is_none());
    let e = estimate_run(&s, &path, &Status::Completed, None).unwrap();
    assert!(e.result.is_ok());
    let (status, group) = read_extrapolated(&path).unwrap();
    assert!(status.unwrap().starts_with("complete") && group.is_some());
    assert_eq!(RunFile::open(&path).unwrap().status, "complete");
    let _ = std::fs::remove_file(&path);
}

/// A run that stops early writes no estimate and says why; the key needs N / 4 whole.
#[test]
fn a_stopped_run_has_no_estimate_and_bad_grids_are_rejected() {
    let s = scene(200, &["output.error_estimate=true", "solver.max_steps=5"]);
    let path = temp("stopped");
    let sum = run_to(&s, &path);
    assert!(!sum.status.is_completed());
    let why = sum.error_estimate.unwrap().result.unwrap_err();
    assert!(why.contains("stopped before t_end"), "{why}");
    assert!(read_extrapolated(&path).unwrap().1.is_none());
    let _ = std::fs::remove_file(&path);
    let bad = Scene::from_toml_str(
        levee::scene::DEFAULT_SCENE_TOML,
        &[
            "domain.cells=204".into(),
            "output.error_estimate=true".into(),
        ],
    );
    let msg = bad.map(|_| ()).unwrap_err().to_string();
    assert!(msg.contains("output.error_estimate"), "{msg}");
}
