//! The exit codes are a contract, the same in every command (README.md, "Exit codes"):
//! 0 complete; 1 failed while running, the reason recorded; 2 refused before anything was
//! changed; 130 / 143 interrupted by SIGINT / SIGTERM, resumable. `levee --help` states them.
//! (130 / 143 of `run` and `resume` are checked in tests/interrupt.rs, "file in use" in
//! tests/ownership.rs, a full disk in tests/disk_full.rs.)

mod support;

use levee::output::RunFile;
use std::path::Path;
use support::*;

/// About 0.1 s.
const TINY: &[&str] = &["domain.dx=0.1", "t_end=1"];

fn code(cmd: &mut std::process::Command) -> (Option<i32>, String) {
    let out = cmd.output().unwrap();
    (out.status.code(), stderr(&out))
}

fn sweep_scene(dir: &TempDir, extra: &str) -> std::path::PathBuf {
    let path = dir.join("sweep.toml");
    let text = format!(
        "name = \"codes\"\nt_end = 1\n{extra}[domain]\ndx = 0.1\n[output]\ntimes = [1]\n\
         per_decade = 0\n[sweep]\nmu_s = [0.1, 0.3]\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn help_states_the_exit_codes() {
    let out = levee().arg("--help").output().unwrap();
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for line in [
        "Exit codes (the same for every command):",
        "0        complete",
        "1        failed while running",
        "2        refused before anything was changed",
        "130/143  interrupted by SIGINT/SIGTERM",
    ] {
        assert!(help.contains(line), "{line:?} not in\n{help}");
    }
    // and README.md has the same table
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    for row in [
        "| 0 | complete",
        "| 1 | failed while running",
        "| 2 | refused",
        "| 130 / 143 |",
    ] {
        assert!(readme.contains(row), "README.md lacks {row:?}");
    }
}

#[test]
fn run_and_resume_exit_0_complete_1_failed_2_refused() {
    let dir = TempDir::new("codes-run");
    let done = dir.join("done.h5");
    assert_eq!(code(&mut run_cmd(TINY, &done)).0, Some(0));

    // 1: the solver failed; the file records why, and a resume that fails again says 1 too.
    let failed = dir.join("failed.h5");
    let (c, err) = code(&mut run_cmd(
        &["domain.dx=0.1", "t_end=100", "solver.max_steps=5"],
        &failed,
    ));
    assert_eq!(c, Some(1), "{err}");
    let status = RunFile::open(&failed).unwrap().status;
    assert!(
        status.starts_with("failed: step budget of 5 steps exhausted"),
        "{status}"
    );
    let (c, err) = code(levee().args(["resume", "--quiet"]).arg(&failed));
    assert_eq!(c, Some(1), "{err}");

    // 2: refused, and nothing changed.
    let bytes = std::fs::read(&done).unwrap();
    let refusals: Vec<(&str, std::process::Command)> = vec![
        (
            "bad scene",
            run_cmd(&["physics.alpha=-1"], &dir.join("bad.h5")),
        ),
        ("file exists", run_cmd(TINY, &done)),
        ("directory", {
            let mut c = run_cmd(TINY, &dir.0);
            c.arg("--force");
            c
        }),
        (
            "no such directory",
            run_cmd(TINY, &dir.join("missing/x.h5")),
        ),
        ("resume of a complete run", {
            let mut c = levee();
            c.args(["resume", "--quiet"]).arg(&done);
            c
        }),
        ("resume of no file", {
            let mut c = levee();
            c.args(["resume", "--quiet"]).arg(dir.join("none.h5"));
            c
        }),
        ("resume to an earlier end", {
            let mut c = levee();
            c.args(["resume", "--quiet", "--t-end", "0.5"]).arg(&done);
            c
        }),
        ("continue onto another scene's file", {
            let mut c = run_cmd(&["domain.dx=0.1", "t_end=2"], &done);
            c.arg("--continue");
            c
        }),
    ];
    for (what, mut cmd) in refusals {
        let (c, err) = code(&mut cmd);
        assert_eq!(c, Some(2), "{what}: {err}");
        assert_eq!(err.lines().count(), 1, "{what}: {err}");
        assert_eq!(
            std::fs::read(&done).unwrap(),
            bytes,
            "{what} changed a file"
        );
    }
    assert!(!dir.join("bad.h5").exists() && !dir.join("missing").exists());
    let left: Vec<_> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".lock"))
        .collect();
    assert!(left.is_empty(), "lock files left: {left:?}");

    // `--continue` on this scene's complete file: nothing to do, 0.
    let (c, err) = code(run_cmd(TINY, &done).arg("--continue"));
    assert_eq!(c, Some(0), "{err}");
    assert_eq!(std::fs::read(&done).unwrap(), bytes);
}

#[test]
fn sweep_and_inspect_exit_0_complete_1_failed_2_refused_130_interrupted() {
    let dir = TempDir::new("codes-sweep");
    let scene = sweep_scene(&dir, "");
    let sweep = |scene: &Path, out: &str| {
        let mut c = levee();
        c.arg("sweep").arg(scene).arg("-o").arg(dir.join(out));
        c
    };
    let (c, err) = code(&mut sweep(&scene, "ok"));
    assert_eq!(c, Some(0), "{err}");
    let (c, err) = code(sweep(&scene, "failed").args(["--set", "solver.max_steps=5"]));
    assert_eq!(c, Some(1), "{err}");
    let (c, err) = code(sweep(&scene, "bad").args(["--set", "physics.alpha=-1"]));
    assert_eq!(c, Some(2), "{err}");
    assert!(!dir.join("bad").exists());

    let member = dir.join("ok/codes-triangle-alpha1-mu0.1.h5");
    assert_eq!(code(levee().arg("inspect").arg(&member)).0, Some(0));
    assert_eq!(
        code(levee().arg("inspect").arg(dir.join("none.h5"))).0,
        Some(2)
    );

    // SIGINT while the members run: 130; run again, the sweep completes them.
    let long = dir.join("long.toml");
    std::fs::write(
        &long,
        "name = \"long\"\nt_end = 300\n[domain]\ndx = 0.02\n[sweep]\nmu_s = [0.1, 0.3]\n",
    )
    .unwrap();
    let mut child = spawn(sweep(&long, "long"));
    let first = dir.join("long/long-triangle-alpha1-mu0.1.h5");
    wait_until(&mut child, "the first member's outputs", || {
        has_rows(&first, 3)
    });
    signal(child.id(), "INT");
    let out = finish(child);
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(RunFile::open(&first)
        .unwrap()
        .status
        .starts_with("interrupted"));
    let (c, err) = code(&mut sweep(&long, "long"));
    assert_eq!(c, Some(0), "{err}");
    assert_eq!(RunFile::open(&first).unwrap().status, "complete");
}
