//! A run owns its file: real `levee` processes started against one file. A second run, with
//! `--force` or not, and a second resume are refused with exit 2 naming the owner, and the
//! owner's file comes out whole; a killed owner's lock does not block; a run whose lock is
//! taken from it stops with `failed` and resumes.

mod support;

use levee::output::lock::Claim;
use levee::output::{OwnerLock, RunFile};
use std::path::Path;
use support::*;

/// A file that must be whole and complete: every output of the scene once, every series as
/// long as the times, the final state at t_end.
fn assert_complete(path: &Path, t_end: f64) {
    let run = RunFile::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(run.status, "complete");
    assert_eq!(run.final_t, Some(t_end));
    assert_eq!(run.times.last(), Some(&t_end));
    assert!(run.times.windows(2).all(|w| w[0] < w[1]), "{:?}", run.times);
    for (name, values) in &run.diagnostics {
        assert_eq!(values.len(), run.times.len(), "{name}");
    }
    let (t, _, _) = RunFile::trajectory_row(path, run.times.len() - 1).unwrap();
    assert_eq!(t, t_end);
}

#[test]
fn force_against_a_live_run_is_refused_and_the_live_run_completes() {
    let dir = TempDir::new("own-force");
    let path = dir.join("same.h5");
    let reference = dir.join("reference.h5");
    let out = run_cmd(SHORT_RUN, &reference).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));

    let mut first = spawn(run_cmd(SHORT_RUN, &path));
    wait_until(&mut first, "the first outputs", || has_rows(&path, 3));
    let pid = first.id().to_string();
    for extra in [&["--force"][..], &[]] {
        let out = run_cmd(SHORT_RUN, &path).args(extra).output().unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(&format!("in use by pid {pid} on ")), "{err}");
        assert!(err.contains("it was not changed"), "{err}");
        assert_one_clean_line(&err, &path);
    }
    let out = finish(first);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_complete(&path, 300.0);
    // Whole: the same outputs, to the bit, as the same run undisturbed.
    let (got, want) = (
        RunFile::open(&path).unwrap(),
        RunFile::open(&reference).unwrap(),
    );
    assert_eq!(got.times, want.times);
    assert_eq!(got.final_h_u, want.final_h_u);
    assert!(
        !lock_file(&path).exists(),
        "the owner removes its lock file"
    );
}

#[test]
fn a_killed_owner_is_taken_over_and_a_second_resume_is_refused() {
    let dir = TempDir::new("own-killed");
    let path = dir.join("killed.h5");
    let mut owner = spawn(run_cmd(SHORT_RUN, &path));
    wait_until(&mut owner, "a checkpoint past t = 2", || {
        levee::output::CheckpointRecord::read(&path).is_ok_and(|c| c.is_some_and(|c| c.t > 2.0))
    });
    let pid = owner.id();
    signal(pid, "KILL");
    let _ = owner.wait();
    // The lock file stays, naming the dead owner; its lock does not.
    let record = std::fs::read_to_string(lock_file(&path)).unwrap();
    assert!(record.contains(&format!("pid = {pid}")), "{record}");
    let out = levee().arg("inspect").arg(&path).output().unwrap();
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("no process is writing it"), "{report}");

    let mut resume = spawn({
        let mut c = levee();
        c.args(["resume", "--quiet"]).arg(&path);
        c
    });
    let rpid = resume.id();
    wait_until(&mut resume, "the resume's lock record", || {
        std::fs::read_to_string(lock_file(&path))
            .is_ok_and(|r| r.contains(&format!("pid = {rpid}")))
    });
    let second = levee()
        .args(["resume", "--quiet"])
        .arg(&path)
        .output()
        .unwrap();
    let err = stderr(&second);
    let first = finish(resume);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("in use by pid {rpid} ")), "{err}");
    let ferr = stderr(&first);
    assert!(first.status.success(), "{ferr}");
    assert!(
        ferr.contains(&format!(
            "took the file over from its owner that had died: pid {pid}"
        )),
        "{ferr}"
    );
    assert_complete(&path, 300.0);
    assert!(!lock_file(&path).exists());
}

/// This test holds the file's lock itself, as another levee would: every command that would
/// change the file is refused with exit 2, and the file keeps every byte.
#[test]
fn a_file_another_process_owns_is_refused_untouched() {
    let dir = TempDir::new("own-held");
    let path = dir.join("held.h5");
    let out = run_cmd(&["domain.dx=0.1", "t_end=1"], &path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = std::fs::read(&path).unwrap();
    let Claim::Owned(held) = OwnerLock::try_claim(&path).unwrap() else {
        panic!("the lock of a finished run is free");
    };
    let me = format!("in use by pid {} on ", std::process::id());
    let tries: [&[&str]; 4] = [
        &["run", "--quiet", "--force", "--set", "domain.dx=0.1", "-o"],
        &[
            "run",
            "--quiet",
            "--continue",
            "--set",
            "domain.dx=0.1",
            "-o",
        ],
        &["resume", "--quiet"],
        &["resume", "--quiet", "--t-end", "2"],
    ];
    for args in tries {
        let out = levee().args(args).arg(&path).output().unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(&me), "{args:?}: {err}");
        assert_one_clean_line(&err, &path);
        assert_eq!(
            std::fs::read(&path).unwrap(),
            bytes,
            "{args:?} changed the file"
        );
    }
    drop(held);
    let out = levee()
        .args(["resume", "--quiet", "--t-end", "2"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_complete(&path, 2.0);
}

#[test]
fn a_run_whose_lock_is_taken_fails_with_the_reason_and_resumes() {
    let dir = TempDir::new("own-lost");
    let path = dir.join("lost.h5");
    let mut run = spawn(run_cmd(SHORT_RUN, &path));
    wait_until(&mut run, "a checkpoint", || {
        levee::output::CheckpointRecord::read(&path).is_ok_and(|c| c.is_some())
    });
    // Someone removes the lock file, and another process locks a new one.
    std::fs::remove_file(lock_file(&path)).unwrap();
    let Claim::Owned(thief) = OwnerLock::try_claim(&path).unwrap() else {
        panic!("a new lock file is free");
    };
    let out = finish(run);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("lost ownership (its lock file"), "{err}");
    assert!(err.contains("are intact"), "{err}");
    assert!(
        err.contains(&format!("run `levee resume {}`", path.display())),
        "{err}"
    );
    assert_one_clean_line(&err, &path);
    let run = RunFile::open(&path).unwrap();
    assert!(
        run.status
            .starts_with("failed: writing output failed: lost ownership"),
        "{}",
        run.status
    );
    // The lock file now is the other process's: the failed run left it in place.
    assert!(lock_file(&path).exists());
    drop(thief);
    let out = levee()
        .args(["resume", "--quiet"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_complete(&path, 300.0);
}
