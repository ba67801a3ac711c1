//! Issue 5: a run killed with SIGKILL mid-way and continued with `levee resume` (the real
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
    // Statistics are cumulative over both sessions.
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
