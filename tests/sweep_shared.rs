//! Sweeps that share a directory, as real `levee` processes: two sweeps started together run
//! every member once and end with the summary one sweep writes; a Slurm array task run again
//! (requeued, or the array re-submitted) neither redoes a complete member nor overwrites it,
//! and resumes one that was stopped.

mod support;

use levee::commands::sweep::{read_csv, COMMANDS_FILE, SLURM_FILE};
use levee::output::RunFile;
use std::path::Path;
use support::*;

/// Four members of about a second each (dx = 0.02 to t = 100).
const SCENE: &str = r#"
name = "shared"
t_end = 100
[domain]
dx = 0.02
[output]
times = [1, 10]
per_decade = 4
checkpoint_steps = 40
[sweep]
mu_s = [0.15, 0.2, 0.25, 0.3]
"#;

fn sweep_cmd(scene: &Path, out: &Path) -> std::process::Command {
    let mut cmd = levee();
    cmd.arg("sweep")
        .arg(scene)
        .args(["--threads", "1", "-o"])
        .arg(out);
    cmd
}

/// The summary's rows without the file column (the directories differ).
fn summary_rows(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let (header, mut rows) = read_csv(&std::fs::read_to_string(dir.join("summary.csv")).unwrap());
    for r in &mut rows {
        r.pop();
    }
    (header, rows)
}

fn history_lines(path: &Path) -> usize {
    RunFile::open(path).unwrap().history.lines().count()
}

#[test]
fn two_sweeps_on_one_directory_run_every_member_once() {
    let dir = TempDir::new("sweep-shared");
    let scene = dir.join("shared.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let shared = dir.join("out");
    let first_member = shared.join("shared-triangle-alpha1-mu0.15.h5");

    let mut a = spawn(sweep_cmd(&scene, &shared));
    // The second starts while the first runs its first member.
    wait_until(&mut a, "the first member's lock", || {
        lock_file(&first_member).exists()
    });
    let b = spawn(sweep_cmd(&scene, &shared));
    let (a, b) = (finish(a), finish(b));
    let (ea, eb) = (stderr(&a), stderr(&b));
    assert!(a.status.success(), "first sweep:\n{ea}");
    assert!(b.status.success(), "second sweep:\n{eb}");

    let members: Vec<String> = [0.15, 0.2, 0.25, 0.3]
        .iter()
        .map(|mu| format!("shared-triangle-alpha1-mu{mu}"))
        .collect();
    for m in &members {
        // Run by exactly one of the two, and taken from it by the other.
        let ran = |err: &str| {
            err.lines()
                .filter(|l| l.starts_with(&format!("{m}: complete, trapped fraction")))
                .count()
        };
        assert_eq!(ran(&ea) + ran(&eb), 1, "{m}:\n{ea}\n---\n{eb}");
        let path = shared.join(format!("{m}.h5"));
        let run = RunFile::open(&path).unwrap();
        assert_eq!(run.status, "complete", "{m}");
        assert_eq!(history_lines(&path), 1, "{m} was written more than once");
        assert!(!lock_file(&path).exists(), "{m}'s lock file stayed");
    }
    assert!(
        eb.contains("complete (run by another process)"),
        "the second sweep took no member from the first:\n{eb}"
    );
    // Both printed the same table, and the shared summary is a single sweep's.
    assert_eq!(a.stdout, b.stdout);
    let single = dir.join("single");
    let out = sweep_cmd(&scene, &single).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(summary_rows(&shared), summary_rows(&single));
    assert_eq!(summary_rows(&shared).1.len(), 4);
    // Nothing left behind but the members and the summary.
    let mut left: Vec<String> = std::fs::read_dir(&shared)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".h5"))
        .collect();
    left.sort();
    assert_eq!(left, ["summary.csv"]);
}

#[test]
fn a_requeued_slurm_task_neither_redoes_nor_overwrites_its_member() {
    let dir = TempDir::new("sweep-requeue");
    let scene = dir.join("shared.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let plan = dir.join("plan");
    let out = levee()
        .arg("sweep")
        .arg(&scene)
        .arg("--plan")
        .arg(&plan)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let commands = std::fs::read_to_string(plan.join(COMMANDS_FILE)).unwrap();
    assert!(
        commands.lines().all(|l| l.contains(" --continue ")),
        "{commands}"
    );
    // An array task as Slurm runs it: the script, with the task's index.
    let task = |index: usize| {
        let mut cmd = std::process::Command::new("bash");
        cmd.arg(SLURM_FILE)
            .current_dir(&plan)
            .env("SLURM_ARRAY_TASK_ID", index.to_string())
            .env("SLURM_SUBMIT_DIR", &plan);
        cmd
    };
    let member = |index: usize| {
        plan.join(format!(
            "shared-triangle-alpha1-mu{}.h5",
            [0.15, 0.2, 0.25, 0.3][index]
        ))
    };

    // Task 0 runs; run again (requeued), it finds its member complete and changes nothing.
    let out = task(0).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let done = std::fs::read(member(0)).unwrap();
    let again = task(0).output().unwrap();
    let err = stderr(&again);
    assert_eq!(again.status.code(), Some(0), "{err}");
    assert!(err.contains("already; nothing to do"), "{err}");
    assert_eq!(
        std::fs::read(member(0)).unwrap(),
        done,
        "a complete member was rewritten"
    );

    // Task 1 is stopped by Slurm's SIGTERM (a requeue, a time limit): exit 143, resumable.
    let mut running = spawn(task(1));
    let path = member(1);
    wait_until(&mut running, "task 1's checkpoint", || {
        levee::output::CheckpointRecord::read(&path).is_ok_and(|c| c.is_some())
    });
    // The levee process, named by its lock record (Slurm signals every process of the task).
    let record = std::fs::read_to_string(lock_file(&path)).unwrap();
    let pid: u32 = record
        .lines()
        .find_map(|l| l.strip_prefix("pid = "))
        .unwrap()
        .parse()
        .unwrap();
    signal(pid, "TERM");
    let out = finish(running);
    assert_eq!(out.status.code(), Some(143), "{}", stderr(&out));
    let stopped = RunFile::open(&path).unwrap();
    assert!(
        stopped.status.starts_with("interrupted"),
        "{}",
        stopped.status
    );
    // Requeued: it resumes the member (appending to it) instead of starting over.
    let out = task(1).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let resumed = RunFile::open(&path).unwrap();
    assert_eq!(resumed.status, "complete");
    assert_eq!(history_lines(&path), 2, "{}", resumed.history);
    assert_eq!(
        &resumed.times[..stopped.times.len()],
        &stopped.times[..],
        "the rows before the stop are kept"
    );
}
