//! Tests of the writer and the file layout.

use super::hdf5_writer::*;
use super::layout::*;
use super::{DiagnosticSpec, OutputError};
use crate::output::RunFile;
use hdf5::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// HDF5 opens files without close-on-exec, so a child process spawned while another
/// test has a file open inherits its descriptor and with it the HDF5 file lock. Tests
/// that open files hold this shared; the test that spawns a child holds it exclusively.
static FILE_TESTS: std::sync::RwLock<()> = std::sync::RwLock::new(());

pub(crate) fn shared_files() -> std::sync::RwLockReadGuard<'static, ()> {
    FILE_TESTS.read().unwrap_or_else(|e| e.into_inner())
}

/// A unique path in the temp directory, removed when dropped.
pub(crate) struct TempPath(pub(crate) PathBuf);

impl TempPath {
    pub(crate) fn new(tag: &str) -> TempPath {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        let name = format!(
            "levee-output-{tag}-{}-{}-{nanos}.h5",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        );
        TempPath(std::env::temp_dir().join(name))
    }
}

impl Drop for TempPath {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

pub(crate) fn diag(name: &str, units: &str, long_name: &str) -> DiagnosticSpec {
    DiagnosticSpec {
        name: name.into(),
        units: units.into(),
        long_name: long_name.into(),
    }
}

pub(crate) const SCENE: &str =
    "[grid]\nn = 4\nlength = 2.0\n\n[liquid]\nvolume = 1.5 # \"quoted\" ünïcode\n";
pub(crate) const X: [f64; 4] = [0.25, 0.75, 1.25, 1.75];

pub(crate) fn two_diags() -> Vec<DiagnosticSpec> {
    vec![
        diag("front", "L", "liquid front position"),
        diag("volume", "L^2", "liquid volume"),
    ]
}

pub(crate) fn spec<'a>(
    path: &'a Path,
    force: bool,
    trajectory: bool,
    diagnostics: &'a [DiagnosticSpec],
) -> RunFileSpec<'a> {
    RunFileSpec {
        path,
        force,
        scene_toml: SCENE,
        title: "test run",
        x: &X,
        geometry: crate::model::grid::Geometry::Planar,
        dx: 0.5,
        trajectory,
        mesh_nodes: None,
        diagnostics,
    }
}

pub(crate) fn state(i: usize) -> (f64, Vec<f64>, Vec<f64>, Vec<f64>) {
    let s = i as f64;
    let t = 0.5 * s;
    let h_u: Vec<f64> = (0..4).map(|j| 1.0 + s + 0.1 * j as f64).collect();
    let h_l: Vec<f64> = (0..4).map(|j| 2.0 - 0.01 * (s + j as f64)).collect();
    (t, h_u, h_l, vec![1.0 + 0.25 * s, 1.5 - 1e-9 * s])
}

pub(crate) fn write_rows(w: &mut RunWriter, rows: std::ops::Range<usize>) {
    for i in rows {
        let (t, h_u, h_l, d) = state(i);
        w.append(t, &h_u, &h_l, &d).unwrap();
    }
}

#[test]
fn round_trip() {
    let _files = shared_files();
    let tmp = TempPath::new("roundtrip");
    let diags = two_diags();
    let mut w = RunWriter::create(&spec(&tmp.0, false, true, &diags)).unwrap();
    assert_eq!(w.path(), tmp.0.as_path());
    assert_eq!(w.rows(), 0);
    write_rows(&mut w, 0..3);
    assert_eq!(w.rows(), 3);
    let (_, fu, fl, _) = state(7);
    w.write_final_state(0.9, &fu, &fl).unwrap();
    // Written again in place: the reader sees the latest.
    let (_, fu, fl, _) = state(2);
    w.write_final_state(1.0, &fu, &fl).unwrap();
    w.set_solver_attr_str("method", "BDF").unwrap();
    w.set_solver_attr_u64("steps", 41).unwrap();
    w.set_solver_attr_f64("wall_time_s", 1.25).unwrap();
    w.set_solver_attr_u64("steps", 42).unwrap(); // overwrite, same type
    w.set_solver_attr_f64("method_order", 5.0).unwrap();
    w.set_solver_attr_str("wall_time_s", "n/a").unwrap(); // overwrite, other type
    w.set_root_attr_str("warnings", "dt hit minimum once")
        .unwrap();
    w.set_status("failed: test").unwrap();
    w.set_status("complete").unwrap();
    drop(w);

    let run = RunFile::open(&tmp.0).unwrap();
    assert_eq!(run.scene_toml, SCENE);
    assert_eq!(run.status, "complete");
    assert_eq!(run.levee_version, env!("CARGO_PKG_VERSION"));
    assert!(
        chrono::DateTime::parse_from_rfc3339(&run.created).is_ok(),
        "created = {:?}",
        run.created
    );
    assert!(run.created.ends_with('Z'));
    assert_eq!(run.x, X.to_vec());
    assert_eq!(run.dx, 0.5);
    assert_eq!(run.times, vec![0.0, 0.5, 1.0]);
    let names: Vec<&str> = run.diagnostics.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["front", "volume"]);
    for (k, (_, values)) in run.diagnostics.iter().enumerate() {
        let expected: Vec<f64> = (0..3).map(|i| state(i).3[k]).collect();
        assert_eq!(values, &expected);
    }
    assert_eq!(run.final_t, Some(1.0));
    assert_eq!(run.final_h_u.as_ref(), Some(&fu));
    assert_eq!(run.final_h_l.as_ref(), Some(&fl));
    assert!(run.has_trajectory);
    let solver: Vec<(&str, &str)> = run
        .solver
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    assert_eq!(
        solver,
        [
            ("method", "BDF"),
            ("steps", "42"),
            ("method_order", "5"),
            ("wall_time_s", "n/a"),
        ]
    );
    for i in 0..3 {
        let (t, h_u, h_l, _) = state(i);
        assert_eq!(RunFile::trajectory_row(&tmp.0, i).unwrap(), (t, h_u, h_l));
    }
    let err = RunFile::trajectory_row(&tmp.0, 3).unwrap_err();
    assert!(err.to_string().contains("3 rows"), "{err}");

    // Layout details a third-party reader relies on.
    let f = File::open(&tmp.0).unwrap();
    assert_eq!(
        super::attrs::read_str_attr(&f, "warnings").unwrap(),
        "dt hit minimum once"
    );
    let h_u = f.dataset("trajectory/h_u").unwrap();
    assert_eq!(h_u.shape(), vec![3, 4]);
    assert_eq!(h_u.chunk(), Some(vec![1, 4]));
    assert!(h_u.is_resizable());
    assert_eq!(
        h_u.filters(),
        vec![
            hdf5::filters::Filter::shuffle(),
            hdf5::filters::Filter::deflate(4)
        ]
    );
    for (name, units) in [
        ("grid/x", X_UNITS),
        ("diagnostics/t", TIME_UNITS),
        ("diagnostics/front", "L"),
        ("diagnostics/volume", "L^2"),
        ("trajectory/t", TIME_UNITS),
        ("trajectory/h_u", H_UNITS),
        ("trajectory/h_l", H_UNITS),
        ("final/h_u", H_UNITS),
        ("final/h_l", H_UNITS),
    ] {
        let ds = f.dataset(name).unwrap();
        assert_eq!(super::attrs::read_str_attr(&ds, "units").unwrap(), units);
        assert!(!super::attrs::read_str_attr(&ds, "long_name")
            .unwrap()
            .is_empty());
    }
}

#[test]
fn refuses_existing_file_without_force() {
    let _files = shared_files();
    let tmp = TempPath::new("noforce");
    let diags = two_diags();
    let mut w = RunWriter::create(&spec(&tmp.0, false, true, &diags)).unwrap();
    write_rows(&mut w, 0..2);
    w.set_status("complete").unwrap();
    drop(w);

    let err = RunWriter::create(&spec(&tmp.0, false, false, &[])).unwrap_err();
    assert!(matches!(err, OutputError::Exists { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("use --force"), "{msg}");
    assert!(msg.contains(&tmp.0.display().to_string()), "{msg}");
    // The existing file is untouched.
    let run = RunFile::open(&tmp.0).unwrap();
    assert_eq!(run.times.len(), 2);
    assert_eq!(run.status, "complete");

    // Any existing file, not only HDF5 ones.
    let other = TempPath::new("noforce-text");
    std::fs::write(&other.0, "not hdf5").unwrap();
    let err = RunWriter::create(&spec(&other.0, false, false, &[])).unwrap_err();
    assert!(matches!(err, OutputError::Exists { .. }), "{err:?}");
    assert_eq!(std::fs::read_to_string(&other.0).unwrap(), "not hdf5");
}

#[test]
fn force_overwrites() {
    let _files = shared_files();
    let tmp = TempPath::new("force");
    let diags = two_diags();
    let mut w = RunWriter::create(&spec(&tmp.0, false, true, &diags)).unwrap();
    write_rows(&mut w, 0..3);
    w.set_status("complete").unwrap();
    drop(w);

    let new_diags = vec![diag("mass", "L", "granular mass")];
    let mut w = RunWriter::create(&spec(&tmp.0, true, false, &new_diags)).unwrap();
    w.append(4.0, &[], &[], &[7.0]).unwrap();
    drop(w);
    let run = RunFile::open(&tmp.0).unwrap();
    assert_eq!(run.status, "running");
    assert_eq!(run.times, vec![4.0]);
    assert_eq!(run.diagnostics, vec![("mass".to_string(), vec![7.0])]);
    assert!(!run.has_trajectory);
    assert!(run.solver.is_empty());
    assert_eq!(run.final_t, None);

    // force on a path that does not exist yet is fine too.
    let fresh = TempPath::new("force-fresh");
    RunWriter::create(&spec(&fresh.0, true, false, &[])).unwrap();
    assert!(RunFile::open(&fresh.0).unwrap().times.is_empty());
}

#[test]
fn dropped_writer_leaves_readable_file() {
    let _files = shared_files();
    let tmp = TempPath::new("dropped");
    let diags = two_diags();
    let mut w = RunWriter::create(&spec(&tmp.0, false, true, &diags)).unwrap();
    write_rows(&mut w, 0..2);
    drop(w); // no set_status("complete")
    let run = RunFile::open(&tmp.0).unwrap();
    assert_eq!(run.status, "running");
    assert_eq!(run.times, vec![0.0, 0.5]);
    assert_eq!(run.diagnostics[1].1, vec![state(0).3[1], state(1).3[1]]);
    assert_eq!(RunFile::trajectory_row(&tmp.0, 1).unwrap().1, state(1).1);
    assert_eq!(run.final_t, None);
}

const KILL_ENV: &str = "LEVEE_OUTPUT_TEST_KILL_PATH";
const KILL_MARKER: &str = "LEVEE-OUTPUT-ROWS-FLUSHED";

/// Child half of `killed_writer_leaves_readable_file`: does nothing unless run by it.
#[test]
fn killed_writer_child() {
    let Some(path) = std::env::var_os(KILL_ENV) else {
        return;
    };
    let diags = two_diags();
    let mut w = RunWriter::create(&spec(Path::new(&path), false, true, &diags)).unwrap();
    write_rows(&mut w, 0..3);
    let (t, h_u, h_l, _) = state(2);
    w.write_final_state(t, &h_u, &h_l).unwrap();
    println!("{KILL_MARKER}");
    use std::io::Write;
    std::io::stdout().flush().unwrap();
    // Wait to be killed with the file open.
    std::thread::sleep(std::time::Duration::from_secs(120));
}

/// A writer killed with SIGKILL (no destructors, no HDF5 shutdown) leaves a file
/// that opens and holds every row appended.
#[test]
fn killed_writer_leaves_readable_file() {
    let _files = FILE_TESTS.write().unwrap_or_else(|e| e.into_inner());
    use std::io::BufRead;
    use std::process::{Command, Stdio};
    let tmp = TempPath::new("killed");
    let exe = std::env::current_exe().unwrap();
    let mut child = Command::new(exe)
        .args([
            "--exact",
            "output::writer_tests::killed_writer_child",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(KILL_ENV, &tmp.0)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut seen = false;
    for line in std::io::BufReader::new(stdout).lines() {
        if line.unwrap().contains(KILL_MARKER) {
            seen = true;
            break;
        }
    }
    // `levee inspect` works on a file still being written (the writer holds the
    // HDF5 file lock; the reader does not take it).
    let live = if seen {
        RunFile::open(&tmp.0).map(|r| r.times)
    } else {
        Ok(vec![])
    };
    child.kill().unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        seen,
        "child never flushed its rows; stderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!out.status.success());
    assert_eq!(live.unwrap(), vec![0.0, 0.5, 1.0]);

    let run = RunFile::open(&tmp.0).unwrap();
    assert_eq!(run.status, "running");
    assert_eq!(run.times, vec![0.0, 0.5, 1.0]);
    assert_eq!(run.diagnostics[0].1, vec![1.0, 1.25, 1.5]);
    assert_eq!(run.final_t, Some(1.0));
    assert_eq!(run.final_h_l, Some(state(2).2));
    assert_eq!(RunFile::trajectory_row(&tmp.0, 2).unwrap().2, state(2).2);
}

#[test]
fn no_trajectory_group_without_trajectory() {
    let _files = shared_files();
    let tmp = TempPath::new("notraj");
    let diags = two_diags();
    let mut w = RunWriter::create(&spec(&tmp.0, false, false, &diags)).unwrap();
    w.append(0.0, &[], &[], &[1.0, 2.0]).unwrap();
    let (_, h_u, h_l, d) = state(1);
    w.append(0.5, &h_u, &h_l, &d).unwrap(); // state ignored
    w.set_status("complete").unwrap();
    drop(w);
    let f = File::open(&tmp.0).unwrap();
    assert!(!f.link_exists("trajectory"));
    assert!(f.link_exists("diagnostics"));
    drop(f);
    let run = RunFile::open(&tmp.0).unwrap();
    assert!(!run.has_trajectory);
    assert_eq!(run.times, vec![0.0, 0.5]);
    let err = RunFile::trajectory_row(&tmp.0, 0).unwrap_err();
    assert!(err.to_string().contains("no trajectory"), "{err}");
}

#[test]
fn bad_arguments_are_errors() {
    let _files = shared_files();
    let tmp = TempPath::new("badargs");
    for bad in ["", "t", "a/b"] {
        let d = vec![diag(bad, "", "")];
        let err = RunWriter::create(&spec(&tmp.0, true, false, &d)).unwrap_err();
        assert!(matches!(err, OutputError::Invalid { .. }), "{err:?}");
    }
    let twice = vec![diag("a", "", ""), diag("a", "", "")];
    assert!(RunWriter::create(&spec(&tmp.0, true, false, &twice)).is_err());
    let empty_grid = RunFileSpec {
        x: &[],
        ..spec(&tmp.0, true, false, &[])
    };
    assert!(RunWriter::create(&empty_grid).is_err());

    let diags = two_diags();
    let mut w = RunWriter::create(&spec(&tmp.0, true, true, &diags)).unwrap();
    let (t, h_u, h_l, d) = state(0);
    assert!(w.append(t, &h_u, &h_l, &d[..1]).is_err());
    assert!(w.append(t, &h_u[..3], &h_l, &d).is_err());
    assert!(w.write_final_state(t, &h_u, &h_l[..2]).is_err());
    assert_eq!(w.rows(), 0);
    w.append(t, &h_u, &h_l, &d).unwrap();
    drop(w);
    let run = RunFile::open(&tmp.0).unwrap();
    assert_eq!(run.times, vec![t]);

    let missing_dir = std::env::temp_dir()
        .join("levee-output-no-such-dir")
        .join("run.h5");
    let err = RunWriter::create(&spec(&missing_dir, false, false, &[])).unwrap_err();
    assert!(err.to_string().contains("run.h5"), "{err}");
}

/// What HDF5 reported on a full disk becomes the operating system's words and the kind a run
/// acts on, without HDF5's stack (buffer addresses, byte counts).
#[test]
fn a_write_error_keeps_what_the_system_said_and_drops_the_hdf5_stack() {
    let text = "H5Fflush(): unable to flush file's cached information: file write failed: time \
                = Mon Dec 21 01:45:53 2026\n, filename = 'run.h5', file descriptor = 3, errno \
                = 28, error message = 'No space left on device', buf = 0x55c117646d39, total \
                write size = 5860, bytes this sub-write = 5860, bytes actually written = \
                18446744073709551615, offset = 0";
    let os = super::os_error_in(text).unwrap();
    assert_eq!(os.raw_os_error(), Some(28));
    let e = OutputError::Hdf5 {
        path: PathBuf::from("run.h5"),
        what: "cannot flush output file".into(),
        cause: hdf5::Error::from(text),
    }
    .into_write_failure();
    let OutputError::Write(f) = e else {
        panic!("{e:?}");
    };
    assert_eq!(
        f.kind,
        super::WriteFailureKind::DiskFull("No space left on device".into())
    );
    assert_eq!(f.to_string(), "disk full while writing run.h5");
    assert_eq!(f.remedy(), "free space");
    // Another errno is a write error in its own words; no errno, the step that failed.
    let eio = text.replace("errno = 28", "errno = 5");
    let e = OutputError::Hdf5 {
        path: PathBuf::from("run.h5"),
        what: "cannot flush output file".into(),
        cause: hdf5::Error::from(eio.as_str()),
    }
    .into_write_failure();
    assert_eq!(
        e.to_string(),
        "write error (Input/output error) while writing run.h5"
    );
    let e = OutputError::Hdf5 {
        path: PathBuf::from("run.h5"),
        what: "cannot write /final/h_u".into(),
        cause: hdf5::Error::from("H5Dwrite(): can't write data"),
    }
    .into_write_failure();
    assert_eq!(
        e.to_string(),
        "write error (cannot write /final/h_u) while writing run.h5"
    );
    // Refusals stay refusals.
    let e = OutputError::Exists {
        path: PathBuf::from("run.h5"),
    };
    assert!(e.into_write_failure().is_refusal());
}
