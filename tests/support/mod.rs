//! Helpers of the tests that run the `levee` binary as separate, concurrent processes.
// Each test file uses its own part of this module.
#![allow(dead_code)]

use levee::output::RunFile;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary under test.
pub fn levee() -> Command {
    Command::new(env!("CARGO_BIN_EXE_levee"))
}

/// A fresh directory for one test, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("levee-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `--set` arguments for each of `keys`.
pub fn sets<'a>(keys: &'a [&'a str]) -> impl Iterator<Item = &'a str> + 'a {
    keys.iter().flat_map(|k| ["--set", k])
}

/// dx = 0.02 to t = 300: about 2–4 s, through the yielding stage into the slow one, with a
/// checkpoint every 40 steps.
pub const SHORT_RUN: &[&str] = &[
    "domain.dx=0.02",
    "t_end=300",
    "output.times=[1, 4, 16, 50, 64]",
    "output.per_decade=5",
    "output.checkpoint_steps=40",
];

/// `levee run --quiet` of the built-in scene with `keys` set, into `path`.
pub fn run_cmd(keys: &[&str], path: &Path) -> Command {
    let mut cmd = levee();
    cmd.arg("run")
        .arg("--quiet")
        .args(sets(keys))
        .arg("-o")
        .arg(path);
    cmd
}

/// Start `cmd` with its output piped.
pub fn spawn(mut cmd: Command) -> Child {
    cmd.stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait for `child` (at most two minutes) and collect its output.
pub fn finish(mut child: Child) -> Output {
    let clock = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if clock.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("a levee process did not end within two minutes");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Poll `ready` until it holds, failing if `child` ends first or two minutes pass.
pub fn wait_until(child: &mut Child, what: &str, mut ready: impl FnMut() -> bool) {
    let clock = Instant::now();
    while !ready() {
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the process ended ({status}) before {what}");
        }
        assert!(
            clock.elapsed() < Duration::from_secs(120),
            "no {what} after two minutes"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Whether the run file at `path` holds at least `rows` outputs.
pub fn has_rows(path: &Path, rows: usize) -> bool {
    RunFile::open(path).is_ok_and(|r| r.times.len() >= rows)
}

/// Send `signal` (`INT`, `TERM`, `KILL`) to process `pid`.
pub fn signal(pid: u32, signal: &str) {
    let sent = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(pid.to_string())
        .status()
        .unwrap();
    assert!(sent.success(), "kill -{signal} {pid}");
}

/// The lock file of a run file.
pub fn lock_file(path: &Path) -> PathBuf {
    levee::output::lock::lock_path(path)
}

/// ∫ (|Δh_u| + |Δh_l|) dx between the final states of two run files of one scene, over the
/// deposit's volume V: the measure "the same answer to ≤ 1e-5 of V" is stated in.
pub fn final_difference_over_volume(a: &Path, b: &Path) -> f64 {
    let (ra, rb) = (RunFile::open(a).unwrap(), RunFile::open(b).unwrap());
    let scene = levee::scene::Scene::from_toml_str(&ra.scene_toml, &[]).unwrap();
    let (_, h_u0, _) = RunFile::trajectory_row(a, 0).unwrap();
    let film = scene.regularisation.film;
    let volume: f64 = h_u0.iter().map(|h| (h - film) * ra.dx).sum();
    let diff = |x: &[f64], y: &[f64]| -> f64 {
        assert_eq!(x.len(), y.len());
        x.iter().zip(y).map(|(p, q)| (p - q).abs() * ra.dx).sum()
    };
    let (ua, la) = (ra.final_h_u.unwrap(), ra.final_h_l.unwrap());
    let (ub, lb) = (rb.final_h_u.unwrap(), rb.final_h_l.unwrap());
    (diff(&ua, &ub) + diff(&la, &lb)) / volume
}

/// The message of a command that failed or was refused: one line on stderr, naming the
/// file, without HDF5's internals.
pub fn assert_one_clean_line(stderr: &str, file: &Path) {
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "not one line:\n{stderr}");
    assert!(
        stderr.contains(&file.display().to_string()),
        "does not name {}: {stderr}",
        file.display()
    );
    for internal in ["H5", "HDF5", "errno", "buf =", "os error", "panicked"] {
        assert!(!stderr.contains(internal), "{internal:?} in {stderr}");
    }
}
