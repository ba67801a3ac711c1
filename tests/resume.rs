//! A run killed with SIGKILL mid-way and continued with `levee resume` (the real
//! binary) ends where an uninterrupted run ends, within the scene's tolerance, in the same
//! file, with every output time once.

use levee::output::{CheckpointRecord, RunFile};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn temp(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("levee-resume-{}-{tag}.h5", std::process::id()))
}

/// dx = 0.02 to t = 300: a few seconds, through the yielding stage into the slow one.
const SCENE: &[&str] = &[
    "domain.dx=0.02",
    "t_end=300",
    "output.times=[1, 4, 16, 50, 64]",
    "output.per_decade=5",
    "output.checkpoint_steps=40",
];

fn levee_run(path: &Path) -> Command {
    let _ = std::fs::remove_file(path);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_levee"));
    cmd.args(["run", "--quiet"]);
    for s in SCENE {
        cmd.args(["--set", s]);
    }
    cmd.arg("-o").arg(path);
    cmd
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn killed_run_resumes_to_the_uninterrupted_result() {
    // Uninterrupted reference.
    let reference = temp("reference");
    let out = levee_run(&reference).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let full = RunFile::open(&reference).unwrap();
    assert_eq!(full.status, "complete");

    // The same run, killed (no handler, no flush, no status) once a checkpoint past t = 2
    // exists.
    let path = temp("killed");
    let mut child = levee_run(&path)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let clock = Instant::now();
    let t_cp = loop {
        if let Ok(Some(cp)) = CheckpointRecord::read(&path) {
            if cp.t > 2.0 {
                break cp.t;
            }
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the run ended ({status}) before its first checkpoint past t = 2");
        }
        assert!(clock.elapsed() < Duration::from_secs(120), "no checkpoint");
        std::thread::sleep(Duration::from_millis(5));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    let killed = RunFile::open(&path).unwrap();
    assert_eq!(killed.status, "running", "killed mid-way");
    assert!(t_cp < 300.0);
    let rows_before = killed.times.len();
    assert!(rows_before < full.times.len(), "killed too late");

    // Resume to the end, appending to the same file.
    let out = Command::new(env!("CARGO_BIN_EXE_levee"))
        .args(["resume", "--quiet"])
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let resumed = RunFile::open(&path).unwrap();
    assert_eq!(resumed.status, "complete");
    // Every output time once, in order, the same as the uninterrupted run's.
    assert_eq!(resumed.times, full.times);
    assert_eq!(resumed.final_t, Some(300.0));
    // The rows from before the kill are untouched.
    for (name, values) in &killed.diagnostics {
        let after = &resumed
            .diagnostics
            .iter()
            .find(|(n, _)| n == name)
            .unwrap()
            .1;
        assert_eq!(&after[..rows_before], &values[..], "{name}");
    }

    // Final state against the uninterrupted run, within the scene's tolerance. The two runs
    // take different step sequences after t_cp (BDF restarts at order 1), so they differ by
    // about the global error of either: measure that as the difference between the
    // uninterrupted run and one with 100x tighter tolerances, and require the resumed run to
    // be no further from the uninterrupted one than 3x that.
    let tight = temp("tight");
    let out = levee_run(&tight)
        .args(["--set", "solver.rtol=1e-8", "--set", "solver.atol=1e-10"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let tight_run = RunFile::open(&tight).unwrap();
    let _ = std::fs::remove_file(&tight);
    let diff = |a: &RunFile, b: &RunFile| {
        max_abs_diff(a.final_h_u.as_ref().unwrap(), b.final_h_u.as_ref().unwrap()).max(
            max_abs_diff(a.final_h_l.as_ref().unwrap(), b.final_h_l.as_ref().unwrap()),
        )
    };
    let d_resume = diff(&resumed, &full);
    let d_global = diff(&tight_run, &full);
    eprintln!(
        "resume from the checkpoint at t = {t_cp:.4}: max |resumed - uninterrupted| = \
         {d_resume:.3e} over both layers at t = 300; the uninterrupted run's own error (vs \
         rtol 1e-8) is {d_global:.3e}"
    );
    assert!(
        d_resume <= 3.0 * d_global + 1e-7,
        "resumed run differs by {d_resume:e}, the scene's global error is {d_global:e}"
    );
    // Mass is still conserved across the restart.
    let mass = |r: &RunFile, k: &str| {
        r.diagnostics
            .iter()
            .find(|(n, _)| n == k)
            .unwrap()
            .1
            .clone()
    };
    for k in ["mass_u", "mass_l"] {
        let m = mass(&resumed, k);
        let rel = (m[m.len() - 1] - m[0]).abs() / m[0];
        assert!(rel < 1e-10, "{k} changed by {rel:e}");
    }
    // Statistics are cumulative over both segments.
    let steps = |r: &RunFile| -> u64 {
        r.solver
            .iter()
            .find(|(n, _)| n == "steps")
            .unwrap()
            .1
            .parse()
            .unwrap()
    };
    assert!(steps(&resumed) > 0);
    let cp = CheckpointRecord::read(&path).unwrap().unwrap();
    assert_eq!(cp.t, 300.0);
    assert_eq!(cp.attr("steps").unwrap() as u64, steps(&resumed));

    // A complete run cannot be resumed (bad input, exit 2).
    let out = Command::new(env!("CARGO_BIN_EXE_levee"))
        .args(["resume", "--quiet"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already complete"));
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_file(&reference);
}

/// A complete run to t = 1 extended with `levee resume FILE --t-end 2` equals one
/// run to t = 2, within that run's own error, with the same output times, and the file's
/// scene records the new end time.
#[test]
fn extended_run_matches_the_single_longer_run() {
    let short = extended_matches_single("uniform", &["domain.dx=0.1"]);
    let _ = std::fs::remove_file(&short);
}

/// The same on the moving mesh, which restarts from the mesh state its checkpoint stores.
#[test]
fn extended_moving_mesh_run_matches_the_single_longer_run() {
    let short = extended_matches_single("moving", &["domain.dx=0.1", "domain.mesh=\"moving\""]);
    let cp = CheckpointRecord::read(&short).unwrap().unwrap();
    assert_eq!(cp.model_state.map(|y| y.len()), Some(3 * 100));
    let _ = std::fs::remove_file(&short);
}

/// Runs the extension check on a scene (`base` overrides); returns the extended file.
fn extended_matches_single(mesh: &str, base: &[&str]) -> PathBuf {
    let run = |tag: &str, extra: &[&str]| -> PathBuf {
        let path = temp(&format!("{mesh}-{tag}"));
        let _ = std::fs::remove_file(&path);
        let out = Command::new(env!("CARGO_BIN_EXE_levee"))
            .args(["run", "--quiet"])
            .args(base.iter().chain(extra).flat_map(|s| ["--set", s]))
            .arg("-o")
            .arg(&path)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{tag}: {err}");
        path
    };
    let short = run("extend-short", &["t_end=1"]);
    let long = run("extend-long", &["t_end=2"]);
    let tight = run(
        "extend-tight",
        &["t_end=2", "solver.rtol=1e-8", "solver.atol=1e-10"],
    );
    let resume = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_levee"))
            .args(["resume", "--quiet"])
            .arg(&short)
            .args(extra)
            .output()
            .unwrap()
    };
    // Not after the time reached: bad input naming the flag and both times.
    let out = resume(&["--t-end", "0.5"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--t-end = 0.5") && err.contains("t = 1"),
        "{err}"
    );

    let out = resume(&["--t-end", "2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let extended = RunFile::open(&short).unwrap();
    let single = RunFile::open(&long).unwrap();
    let tight_run = RunFile::open(&tight).unwrap();
    assert_eq!(extended.status, "complete");
    assert_eq!(extended.times, single.times);
    assert_eq!(extended.final_t, Some(2.0));
    let scene = levee::scene::Scene::from_toml_str(&extended.scene_toml, &[]).unwrap();
    assert_eq!(scene.t_end, 2.0);
    for (name, values) in &extended.diagnostics {
        assert_eq!(values.len(), single.times.len(), "{name}");
    }
    let diff = |a: &RunFile, b: &RunFile| {
        max_abs_diff(a.final_h_u.as_ref().unwrap(), b.final_h_u.as_ref().unwrap()).max(
            max_abs_diff(a.final_h_l.as_ref().unwrap(), b.final_h_l.as_ref().unwrap()),
        )
    };
    let d_extend = diff(&extended, &single);
    let d_global = diff(&tight_run, &single);
    eprintln!(
        "{mesh}: extended 1 -> 2: max |extended - single| = {d_extend:.3e}; the single run's own error \
         (vs rtol 1e-8) is {d_global:.3e}"
    );
    assert!(
        d_extend <= 3.0 * d_global + 1e-7,
        "extended run differs by {d_extend:e}, the run's own error is {d_global:e}"
    );
    // Stages are detected over the whole run, not only the extension.
    let stages = |r: &RunFile| -> Vec<(String, String)> {
        r.solver
            .iter()
            .filter(|(n, _)| n.starts_with("stage_"))
            .cloned()
            .collect()
    };
    assert!(
        stages(&single).iter().any(|(_, v)| v != "NaN"),
        "{:?}",
        stages(&single)
    );
    assert_eq!(stages(&extended), stages(&single));
    // The last trajectory row is the final state.
    let (t, h_u, _) = RunFile::trajectory_row(&short, extended.times.len() - 1).unwrap();
    assert_eq!(t, 2.0);
    assert_eq!(Some(&h_u), extended.final_h_u.as_ref());
    for p in [&long, &tight] {
        let _ = std::fs::remove_file(p);
    }
    short
}
