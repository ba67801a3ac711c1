//! SIGINT / SIGTERM during `levee run` (the real binary) leave the file flushed and
//! closed with status `interrupted`, holding every output so far plus the latest full state
//! (in `/final` and `/checkpoint`), and the CLI says why it stopped and how to go on, and
//! exits 130 / 143; so does a `levee resume` stopped the same way.

use levee::output::{CheckpointRecord, RunFile};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn temp(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("levee-interrupt-{}-{tag}.h5", std::process::id()))
}

/// A run of about 10 s on an idle machine (dx = 0.02 to t = 1e5).
fn start(path: &Path) -> Child {
    let _ = std::fs::remove_file(path);
    Command::new(env!("CARGO_BIN_EXE_levee"))
        .args([
            "run",
            "--quiet",
            "--set",
            "domain.dx=0.02",
            "--set",
            "output.per_decade=20",
            "--set",
            "output.checkpoint_steps=50",
            "-o",
        ])
        .arg(path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait until the file holds at least `rows` outputs.
fn wait_for_rows(child: &mut Child, path: &Path, rows: usize) {
    let clock = Instant::now();
    loop {
        if let Ok(run) = RunFile::open(path) {
            if run.times.len() >= rows {
                return;
            }
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("run ended ({status}) before writing {rows} rows");
        }
        assert!(clock.elapsed() < Duration::from_secs(120), "no rows");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn wait_with_timeout(mut child: Child, limit: Duration) -> std::process::Output {
    let clock = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if clock.elapsed() > limit {
            let _ = child.kill();
            panic!("the run did not stop within {limit:?} of the signal");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn interrupt_with(signal: &str) {
    let path = temp(signal);
    let mut child = start(&path);
    wait_for_rows(&mut child, &path, 25);
    let sent = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    let out = wait_with_timeout(child, Duration::from_secs(60));
    let stderr = String::from_utf8_lossy(&out.stderr);
    // 128 + the signal: interrupted, resumable (README, "Exit codes").
    let code = match signal {
        "INT" => 130,
        _ => 143,
    };
    assert_eq!(out.status.code(), Some(code), "{signal}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(stderr.contains("levee resume"), "{stderr}");

    let run = RunFile::open(&path).unwrap();
    assert!(
        run.status.starts_with("interrupted"),
        "status = {:?}",
        run.status
    );
    assert!(run.status.contains("reached t ="), "{}", run.status);
    assert!(run.times.len() >= 25, "{} rows", run.times.len());
    assert!(run.times.windows(2).all(|w| w[0] < w[1]));
    for (name, values) in &run.diagnostics {
        assert_eq!(values.len(), run.times.len(), "{name}");
        assert!(values.iter().all(|v| v.is_finite()), "{name}");
    }
    // The latest full state, at or after the last output, in /final and /checkpoint alike.
    let t_final = run.final_t.unwrap();
    let last_out = *run.times.last().unwrap();
    assert!(
        t_final >= last_out && t_final < 1e5,
        "{t_final} vs {last_out}"
    );
    let cp = CheckpointRecord::read(&path)
        .unwrap()
        .expect("a checkpoint");
    assert_eq!(cp.t, t_final);
    assert_eq!(Some(&cp.h_u), run.final_h_u.as_ref());
    assert_eq!(Some(&cp.h_l), run.final_h_l.as_ref());
    assert!(cp.h > 0.0 && cp.h.is_finite());
    assert!(cp.attr("steps").unwrap() > 0.0);
    assert!(cp.h_u.iter().chain(&cp.h_l).all(|v| v.is_finite()));
    // The last trajectory row is readable and matches the last diagnostics row.
    let (t_row, _, _) = RunFile::trajectory_row(&path, run.times.len() - 1).unwrap();
    assert_eq!(t_row, last_out);
    // /solver carries the stop: status tag, time, step size, order, statistics.
    let solver = |k: &str| {
        run.solver
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| panic!("/solver lacks {k}: {:?}", run.solver))
    };
    assert_eq!(solver("status"), "interrupted");
    assert_eq!(solver("stop_t").parse::<f64>().unwrap(), t_final);
    assert!(solver("stop_h").parse::<f64>().unwrap() > 0.0);
    assert!(solver("stop_order").parse::<u64>().unwrap() >= 1);
    assert!(solver("steps").parse::<u64>().unwrap() > 0);

    // Its resume, stopped by the same signal once it has added outputs, exits the same way.
    let rows = run.times.len();
    let mut child = Command::new(env!("CARGO_BIN_EXE_levee"))
        .args(["resume", "--quiet"])
        .arg(&path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_rows(&mut child, &path, rows + 3);
    let sent = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    let out = wait_with_timeout(child, Duration::from_secs(60));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "resume, {signal}: {stderr}");
    let run = RunFile::open(&path).unwrap();
    assert!(run.status.starts_with("interrupted"), "{}", run.status);
    let _ = std::fs::remove_file(&path);
}

#[test]
fn sigint_leaves_a_flushed_interrupted_file() {
    interrupt_with("INT");
}

#[test]
fn sigterm_leaves_a_flushed_interrupted_file() {
    interrupt_with("TERM");
}
