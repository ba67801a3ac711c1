//! A disk that fills during a run: the run ends with exit 1, `failed: disk full …` in its file
//! and one line on stderr saying what is intact and what to do; a resume while the disk is
//! still full is refused without touching the file; once space is freed, `levee resume` gives
//! the uninterrupted run's answer. On a real small tmpfs (needs root to mount; skipped, saying
//! so, without), and on a small disk emulated below HDF5 (`support/small_disk.c`, preloaded:
//! no root needed).

mod support;

use levee::output::RunFile;
use std::path::{Path, PathBuf};
use std::process::Command;
use support::*;

/// The run undisturbed, into `dir`; and its file's size.
fn reference(dir: &TempDir) -> (PathBuf, u64) {
    let path = dir.join("reference.h5");
    let out = run_cmd(SHORT_RUN, &path).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let size = std::fs::metadata(&path).unwrap().len();
    (path, size)
}

/// Room for about 60 % of a run file of `size` bytes, and for the lock file's reserve
/// (N = 1000 cells).
fn small(size: u64) -> u64 {
    size * 6 / 10 + levee::output::lock::reserve_for(1000)
}

/// A small disk for one test: how to run levee on it, and how to free space on it.
trait SmallDisk {
    fn dir(&self) -> &Path;
    /// `levee` as it runs on the small disk.
    fn levee(&self) -> Command;
    /// Make room (the file system grows, or the limit goes).
    fn free_space(&mut self);
}

/// The scenario of both tests, on `disk` ([`small`]), against the undisturbed `reference`.
fn fill_then_resume(disk: &mut dyn SmallDisk, reference: &Path) {
    let path = disk.dir().join("run.h5");
    let out = disk
        .levee()
        .args(["run", "--quiet"])
        .args(sets(SHORT_RUN))
        .arg("-o")
        .arg(&path)
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_one_clean_line(&err, &path);
    let file = path.display();
    assert!(
        err.starts_with(&format!(
            "levee run: disk full while writing {file} at t = "
        )),
        "{err}"
    );
    assert!(err.contains(" outputs and the checkpoint at t = "), "{err}");
    assert!(
        err.trim_end().ends_with(&format!(
            "are intact); free space and run `levee resume {file}`"
        )),
        "{err}"
    );
    let failed = RunFile::open(&path).unwrap();
    assert!(
        failed
            .status
            .starts_with("failed: writing output failed: disk full; free space"),
        "{}",
        failed.status
    );
    assert!(failed.times.len() >= 2 && failed.final_t < Some(300.0));

    // Still full: refused, the file untouched.
    let bytes = std::fs::read(&path).unwrap();
    let out = disk
        .levee()
        .args(["resume", "--quiet"])
        .arg(&path)
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_one_clean_line(&err, &path);
    assert!(
        err.contains("disk full") && err.contains("nothing was changed"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&path).unwrap(),
        bytes,
        "the refused resume changed the file"
    );

    disk.free_space();
    let out = disk
        .levee()
        .args(["resume", "--quiet"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let resumed = RunFile::open(&path).unwrap();
    assert_eq!(resumed.status, "complete");
    assert_eq!(resumed.times, RunFile::open(reference).unwrap().times);
    let d = final_difference_over_volume(&path, reference);
    eprintln!(
        "resumed after the disk filled at t = {:?}: ∫|Δh| dx / V = {d:.3e}",
        failed.final_t
    );
    assert!(d <= 1e-5, "the resumed run differs by {d:e} of V");
}

/// A tmpfs mounted for the test, unmounted when dropped.
struct Tmpfs {
    dir: TempDir,
}

impl Tmpfs {
    fn mount(bytes: u64) -> Result<Tmpfs, String> {
        let dir = TempDir::new("disk-tmpfs");
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o"])
            .arg(format!("size={}k", bytes.div_ceil(1024)))
            .arg("tmpfs")
            .arg(&dir.0)
            .output()
            .map_err(|e| e.to_string())?;
        if out.status.success() {
            Ok(Tmpfs { dir })
        } else {
            let why = String::from_utf8_lossy(&out.stderr);
            Err(why.split_whitespace().collect::<Vec<_>>().join(" "))
        }
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.dir.0).status();
    }
}

impl SmallDisk for Tmpfs {
    fn dir(&self) -> &Path {
        &self.dir.0
    }

    fn levee(&self) -> Command {
        levee()
    }

    fn free_space(&mut self) {
        let ok = Command::new("mount")
            .args(["-o", "remount,size=16m"])
            .arg(&self.dir.0)
            .status()
            .unwrap();
        assert!(ok.success(), "cannot grow the tmpfs");
    }
}

#[test]
fn disk_full_on_a_small_tmpfs_then_resume_gives_the_uninterrupted_answer() {
    let dir = TempDir::new("disk-tmpfs-reference");
    let (reference, size) = reference(&dir);
    let bytes = small(size);
    match Tmpfs::mount(bytes) {
        Ok(mut disk) => fill_then_resume(&mut disk, &reference),
        Err(why) => eprintln!(
            "skipped: cannot mount a {bytes}-byte tmpfs ({why}); mounting needs root. The \
             emulated small disk still runs."
        ),
    }
}

/// A small disk emulated below HDF5: `support/small_disk.c`, built here and preloaded.
struct Emulated {
    dir: TempDir,
    library: PathBuf,
    bytes: Option<u64>,
}

impl SmallDisk for Emulated {
    fn dir(&self) -> &Path {
        &self.dir.0
    }

    fn levee(&self) -> Command {
        let mut cmd = levee();
        if let Some(bytes) = self.bytes {
            cmd.env("LD_PRELOAD", &self.library)
                .env("SMALL_DISK_DIR", &self.dir.0)
                .env("SMALL_DISK_BYTES", bytes.to_string());
        }
        cmd
    }

    fn free_space(&mut self) {
        self.bytes = None;
    }
}

#[cfg(target_os = "linux")]
#[test]
fn disk_full_on_an_emulated_small_disk_then_resume_gives_the_uninterrupted_answer() {
    let dir = TempDir::new("disk-emulated");
    let (reference, size) = reference(&dir);
    let library = dir.join("small_disk.so");
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/small_disk.c");
    let out = Command::new("cc")
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&library)
        .arg(&source)
        .arg("-ldl")
        .output()
        .expect("a C compiler, `cc` (Rust needs it to link too)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let disk_dir = TempDir::new("disk-emulated-files");
    let mut disk = Emulated {
        dir: disk_dir,
        library,
        bytes: Some(small(size)),
    };
    fill_then_resume(&mut disk, &reference);
}
