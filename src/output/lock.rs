//! Ownership of a run file: one process at a time changes it.
//!
//! HDF5 locks a file only once it has opened it, and `File::create` opens with `O_TRUNC`: a
//! second `levee run --force` used to empty a live run's file before HDF5 refused it. So every
//! command that changes a run file (`run`, `resume`, a sweep member) first takes an exclusive
//! advisory lock on a lock file beside it, `FILE.lock`, and holds it until the run file is
//! closed ([`OwnerLock`]). The lock is std's `File::try_lock` (`flock(2)` on Linux; in std
//! since Rust 1.89, so no crate is needed for it): the kernel releases it when its process
//! dies, however it dies (SIGKILL, a crash, an out-of-memory kill), so a lock left by a dead
//! owner never blocks the next one; std opens the lock file close-on-exec, so no child process
//! keeps it. It is on a file of its own
//! because HDF5 `flock`s the run file itself, and a second lock on that file, even from this
//! process, would be refused to our own HDF5.
//!
//! The lock file holds a record of its owner — pid, host, start time, command line — so a
//! process that is refused can name the holder, and the next owner after a dead one says whose
//! lock it took over. The owner removes the lock file when it is done, while it still holds
//! the lock. A process that opened the file just before that removal then locks a file no
//! longer in the directory, so after locking it checks that the path still names the file it
//! locked, and otherwise starts again.
//!
//! After the record, the lock file keeps some space on the run file's file system: at least
//! [`RESERVE_BYTES`], and as much as one output row needs once the writer knows the grid
//! ([`OwnerLock::ensure_reserve`]). A run whose disk fills frees it
//! ([`OwnerLock::release_reserve`]) so that HDF5 can flush what it holds and the run can record
//! its failure: a flush cut short leaves a file HDF5 may not open again. A command that cannot
//! even write the reserve refuses to start, before it has changed anything, rather than fail
//! half-way through its first write.

use std::fmt;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::OutputError;

/// The least space the lock file keeps for recording a disk-full failure in the run file: the
/// status attribute, `/solver`'s and HDF5's metadata flushed after a failed write (a few kB;
/// the rest is margin). [`reserve_for`] adds the row that was being written.
pub const RESERVE_BYTES: u64 = 64 * 1024;

/// The reserve of a run file with `cells` cells: [`RESERVE_BYTES`] and one uncompressed output
/// row (`h_u`, `h_l` and at most as many mesh nodes, 8 bytes each), which HDF5 may still hold
/// unwritten when the disk fills.
pub fn reserve_for(cells: usize) -> u64 {
    RESERVE_BYTES + 3 * 8 * cells as u64
}

/// How often a lock that a process is waiting for is tried again.
pub const WAIT_POLL: std::time::Duration = std::time::Duration::from_millis(200);

/// Who owns a run file: what a lock file records.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LockRecord {
    pub pid: u32,
    pub host: String,
    /// When the owner took the lock (ISO 8601, UTC).
    pub started: String,
    /// The owner's command line.
    pub command: String,
}

impl LockRecord {
    /// This process, now.
    pub fn this_process() -> LockRecord {
        let command = std::env::args_os()
            .map(|a| a.to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(" ");
        LockRecord {
            pid: std::process::id(),
            host: host_name(),
            started: chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
            command,
        }
    }

    /// Parse the record at the start of a lock file's text (the reserve after it is TOML
    /// comments, so the whole file parses).
    pub fn parse(text: &str) -> Option<LockRecord> {
        toml::from_str(text).ok()
    }
}

impl fmt::Display for LockRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "pid {} on {} (`{}`, started {})",
            self.pid, self.host, self.command, self.started
        )
    }
}

/// The machine's name, for the lock record: a refused process on another node of a cluster
/// that shares the file system needs it to find the holder.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok().filter(|s| !s.is_empty()))
        .unwrap_or_else(|| "an unnamed host".to_string())
}

/// Who holds a run file that a process wanted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Holder {
    /// A levee process, as its lock file records it.
    Levee(LockRecord),
    /// A process holds the lock file but its record is not (yet) readable: it took the lock an
    /// instant ago, or could not write the record (disk full).
    Unrecorded,
    /// Another program has the run file itself open for writing (HDF5's own lock on it is
    /// held): an older levee, h5py, ...
    OtherProgram,
}

impl fmt::Display for Holder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Holder::Levee(r) => write!(f, "{r}"),
            Holder::Unrecorded => write!(f, "another process (its lock record is not readable)"),
            Holder::OtherProgram => write!(
                f,
                "another program that has it open for writing (its HDF5 lock is held)"
            ),
        }
    }
}

/// The lock file of a run file: the run file's name with `.lock` appended (`a.h5.lock`).
pub fn lock_path(target: &Path) -> PathBuf {
    let mut name = target
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".lock");
    target.with_file_name(name)
}

/// A file's identity, to tell whether a path still names an open file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FileId {
    #[cfg(unix)]
    dev: u64,
    #[cfg(unix)]
    ino: u64,
}

impl FileId {
    fn of(meta: &std::fs::Metadata) -> FileId {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            FileId {
                dev: meta.dev(),
                ino: meta.ino(),
            }
        }
        #[cfg(not(unix))]
        {
            let _ = meta;
            FileId {}
        }
    }

    /// The identity of what `path` names now (`None`: nothing).
    fn at(path: &Path) -> Option<FileId> {
        std::fs::metadata(path).ok().map(|m| FileId::of(&m))
    }
}

/// Whether a lock claim got the file.
#[derive(Debug)]
pub enum Claim {
    Owned(OwnerLock),
    Held(Holder),
}

/// The exclusive ownership of a run file, held until dropped.
///
/// Dropping it removes the lock file (if its path still names the file this owner locked)
/// and releases the lock.
#[derive(Debug)]
pub struct OwnerLock {
    target: PathBuf,
    path: PathBuf,
    file: File,
    id: FileId,
    /// The run file's identity once this owner has created or opened it.
    target_id: Option<FileId>,
    /// The record of an owner that died holding the file (its lock is free, its file stayed).
    previous: Option<LockRecord>,
    /// Length of the record at the start of the lock file (the reserve follows it).
    record_len: u64,
    /// Bytes of reserve after the record.
    reserve: u64,
}

impl OwnerLock {
    /// Take the ownership of `target`, or say who has it.
    ///
    /// `Err` for a lock file that cannot be created or written (the directory is missing or
    /// not writable, the disk is full: [`OutputError::NoSpace`]).
    pub fn try_claim(target: &Path) -> Result<Claim, OutputError> {
        let path = lock_path(target);
        // Nothing is changed yet: these are refusals.
        let io_err = |what: &str, cause: io::Error| OutputError::CannotOpen {
            path: target.to_path_buf(),
            what: format!("{what} {}", path.display()),
            reason: super::os_message(&cause),
        };
        // A few rounds at most: each retry means an owner released the file between our open
        // and our lock, and each release needs an owner that got it.
        for _ in 0..100 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| io_err("cannot create its lock file", e))?;
            if let Err(e) = lock_soon(&file) {
                return match e {
                    TryLockError::WouldBlock => Ok(Claim::Held(
                        read_record(&mut file).map_or(Holder::Unrecorded, Holder::Levee),
                    )),
                    TryLockError::Error(e) => Err(io_err("cannot lock its lock file", e)),
                };
            }
            let id = FileId::of(
                &file
                    .metadata()
                    .map_err(|e| io_err("cannot read the metadata of its lock file", e))?,
            );
            if FileId::at(&path) != Some(id) {
                // The owner before us removed the file after we opened it: ours is not the
                // lock file any more. Try the path again.
                continue;
            }
            let previous = read_record(&mut file);
            let mut lock = OwnerLock {
                target: target.to_path_buf(),
                path,
                file,
                id,
                target_id: None,
                previous,
                record_len: 0,
                reserve: 0,
            };
            lock.write_record(&LockRecord::this_process())?;
            return Ok(Claim::Owned(lock));
        }
        Err(io_err(
            "cannot lock its lock file",
            io::Error::other("it was replaced 100 times while this process tried to lock it"),
        ))
    }

    /// [`Self::try_claim`], with a file held by another process refused as
    /// [`OutputError::InUse`].
    pub fn claim(target: &Path) -> Result<OwnerLock, OutputError> {
        match Self::try_claim(target)? {
            Claim::Owned(lock) => Ok(lock),
            Claim::Held(holder) => Err(OutputError::InUse {
                path: target.to_path_buf(),
                holder,
            }),
        }
    }

    /// Write this owner's record and the reserve, replacing whatever the file held.
    fn write_record(&mut self, record: &LockRecord) -> Result<(), OutputError> {
        let mut text = format!(
            "# levee: {} is being written by the process below; this lock file goes when it \
             is done.\n",
            self.target.display()
        );
        text += &toml::to_string(record).unwrap_or_default();
        let record_len = text.len() as u64;
        let result = (|| -> io::Result<()> {
            self.file.set_len(0)?;
            self.file.seek(SeekFrom::Start(0))?;
            self.file.write_all(text.as_bytes())?;
            write_reserve(&mut self.file, RESERVE_BYTES)
        })();
        match result {
            Ok(()) => {
                self.record_len = record_len;
                self.reserve = RESERVE_BYTES;
                Ok(())
            }
            Err(cause) => {
                // Keep no half record; the lock holds without one.
                let _ = self.file.set_len(0);
                Err(self.reserve_error(cause))
            }
        }
    }

    /// A failure to write the lock file: no room ([`OutputError::NoSpace`]; a file size limit
    /// below the reserve leaves none either), or another refusal.
    fn reserve_error(&self, cause: io::Error) -> OutputError {
        if is_no_space(&cause) || cause.kind() == io::ErrorKind::FileTooLarge {
            OutputError::NoSpace {
                path: self.target.clone(),
            }
        } else {
            OutputError::CannotOpen {
                path: self.target.clone(),
                what: format!("cannot write its lock file {}", self.path.display()),
                reason: super::os_message(&cause),
            }
        }
    }

    /// Grow the reserve to `bytes` (see [`reserve_for`]); [`OutputError::NoSpace`] if the file
    /// system has no room for it, the reserve then as it was.
    pub fn ensure_reserve(&mut self, bytes: u64) -> Result<(), OutputError> {
        if self.reserve >= bytes {
            return Ok(());
        }
        let end = self.record_len + self.reserve;
        let result = self
            .file
            .seek(SeekFrom::Start(end))
            .and_then(|_| write_reserve(&mut self.file, bytes - self.reserve));
        match result {
            Ok(()) => {
                self.reserve = bytes;
                Ok(())
            }
            Err(cause) => {
                let _ = self.file.set_len(end);
                Err(self.reserve_error(cause))
            }
        }
    }

    /// The run file this lock owns.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The record of an owner that died holding the file, if one did.
    pub fn previous(&self) -> Option<&LockRecord> {
        self.previous.as_ref()
    }

    /// Give back the reserve, so that a run whose disk is full can still record its failure.
    pub fn release_reserve(&mut self) {
        if self.reserve > 0 && self.file.set_len(self.record_len).is_ok() {
            self.reserve = 0;
        }
    }

    /// Remember the run file as it is now (once created or opened), so that [`Self::check`]
    /// notices if it is removed or replaced.
    pub fn watch_target(&mut self) {
        self.target_id = FileId::at(&self.target);
    }

    /// `Err(why)` if this process no longer owns the run file: its lock file was removed or
    /// replaced (by hand, or by a process that then locked a new one), or the run file itself
    /// was.
    pub fn check(&self) -> Result<(), String> {
        if FileId::at(&self.path) != Some(self.id) {
            return Err(format!(
                "its lock file {} was removed or replaced by another process",
                self.path.display()
            ));
        }
        if let Some(id) = self.target_id {
            if FileId::at(&self.target) != Some(id) {
                return Err(format!(
                    "{} was removed or replaced by another process",
                    self.target.display()
                ));
            }
        }
        Ok(())
    }
}

impl Drop for OwnerLock {
    fn drop(&mut self) {
        // Remove the lock file while still holding the lock (the file closes after this), and
        // only if it is still ours: a lock file that replaced it belongs to someone else.
        // Where a path cannot be compared with an open file, the file stays.
        if cfg!(unix) && FileId::at(&self.path) == Some(self.id) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Lock `file`, trying a few times over 100 ms: [`holder`] takes a free lock for an instant,
/// and a claim at that instant must not be refused for it.
fn lock_soon(file: &File) -> Result<(), TryLockError> {
    for _ in 0..5 {
        match file.try_lock() {
            Err(TryLockError::WouldBlock) => {
                std::thread::sleep(std::time::Duration::from_millis(20))
            }
            other => return other,
        }
    }
    file.try_lock()
}

/// The record at the start of a lock file, if it holds one.
fn read_record(file: &mut File) -> Option<LockRecord> {
    let mut text = String::new();
    file.seek(SeekFrom::Start(0)).ok()?;
    // The record is a few hundred bytes; the reserve after it need not be read.
    file.take(16 * 1024).read_to_string(&mut text).ok()?;
    let record = text.split("\n#~").next().unwrap_or("");
    LockRecord::parse(record)
}

/// `bytes` (rounded up to whole lines) of reserve at the file's position: TOML comment lines
/// (`#~` and 62 letters), so the lock file stays readable text, of letters a compressing file
/// system cannot shrink to nothing. Synced: a network file system may report a full disk only
/// then.
fn write_reserve(file: &mut File, bytes: u64) -> io::Result<()> {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut state = u64::from(std::process::id()) | 1 << 40;
    let mut line = [0u8; 65];
    line[0] = b'#';
    line[1] = b'~';
    line[64] = b'\n';
    let mut buf = Vec::with_capacity(bytes as usize + line.len());
    while (buf.len() as u64) < bytes {
        for c in &mut line[2..64] {
            // xorshift64
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            *c = ALPHABET[(state >> 58) as usize];
        }
        buf.extend_from_slice(&line);
    }
    file.write_all(&buf)?;
    file.sync_data()
}

/// Whether an I/O error means the file system (or the user's quota) has no room.
pub(crate) fn is_no_space(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::StorageFull | io::ErrorKind::QuotaExceeded
    )
}

/// Who holds `target`, if anyone (for `levee inspect`, and the message of a sweep that waits).
/// Creates nothing and takes nothing: a free lock is tried shared and let go at once.
pub fn holder(target: &Path) -> Option<Holder> {
    let mut file = File::open(lock_path(target)).ok()?;
    match file.try_lock_shared() {
        Ok(()) => {
            let _ = file.unlock();
            None
        }
        Err(TryLockError::WouldBlock) => {
            Some(read_record(&mut file).map_or(Holder::Unrecorded, Holder::Levee))
        }
        Err(TryLockError::Error(_)) => None,
    }
}

/// Whether another program has `target` open for writing through HDF5 (which holds an
/// exclusive `flock` on it while it does): an older levee without lock files, or any HDF5
/// writer. Readers hold shared locks and do not count.
pub(crate) fn open_for_writing_elsewhere(target: &Path) -> bool {
    let Ok(file) = File::open(target) else {
        return false;
    };
    match file.try_lock_shared() {
        Ok(()) => {
            let _ = file.unlock();
            false
        }
        Err(TryLockError::WouldBlock) => true,
        Err(TryLockError::Error(_)) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    fn temp(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("levee-lock-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("run.h5")
    }

    fn owned(c: Claim) -> OwnerLock {
        match c {
            Claim::Owned(l) => l,
            Claim::Held(h) => panic!("held by {h}"),
        }
    }

    #[test]
    fn a_second_claim_is_refused_naming_the_holder_and_a_release_frees_the_file() {
        let target = temp("second");
        let lock = owned(OwnerLock::try_claim(&target).unwrap());
        assert!(lock.previous().is_none());
        assert!(lock_path(&target).is_file());
        match OwnerLock::try_claim(&target).unwrap() {
            Claim::Held(Holder::Levee(r)) => {
                assert_eq!(r.pid, std::process::id());
                assert_eq!(r.host, host_name());
                assert!(!r.command.is_empty() && !r.started.is_empty());
            }
            other => panic!("{other:?}"),
        }
        let e = OwnerLock::claim(&target).unwrap_err();
        assert!(matches!(e, OutputError::InUse { .. }), "{e}");
        assert_eq!(
            holder(&target).map(|h| matches!(h, Holder::Levee(_))),
            Some(true)
        );
        drop(lock);
        assert!(
            !lock_path(&target).exists(),
            "the lock file is removed on release"
        );
        assert_eq!(holder(&target), None);
        let again = owned(OwnerLock::try_claim(&target).unwrap());
        assert!(again.previous().is_none());
    }

    #[test]
    fn the_lock_of_a_dead_owner_is_taken_over_with_its_record() {
        let target = temp("dead");
        // What a killed owner leaves: its record, and no lock (the kernel released it).
        let dead = LockRecord {
            pid: 4_000_000,
            host: "node7".into(),
            started: "2026-01-01T00:00:00Z".into(),
            command: "levee run \"a b.toml\" -o run.h5".into(),
        };
        let text = format!("# levee\n{}", toml::to_string(&dead).unwrap());
        std::fs::write(lock_path(&target), text + "#~reserve\n").unwrap();
        assert_eq!(holder(&target), None, "a free lock file has no holder");
        let lock = owned(OwnerLock::try_claim(&target).unwrap());
        assert_eq!(lock.previous(), Some(&dead));
        match OwnerLock::try_claim(&target).unwrap() {
            Claim::Held(Holder::Levee(r)) => assert_eq!(r.pid, std::process::id()),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_reserve_is_kept_until_released() {
        let target = temp("reserve");
        let mut lock = owned(OwnerLock::try_claim(&target).unwrap());
        let len = || std::fs::metadata(lock_path(&target)).unwrap().len();
        assert!(len() >= RESERVE_BYTES, "{}", len());
        lock.ensure_reserve(reserve_for(10_000)).unwrap();
        assert!(len() >= reserve_for(10_000), "{}", len());
        lock.release_reserve();
        assert!(len() < 1024, "{}", len());
        // the record is still there to name the holder
        assert!(matches!(holder(&target), Some(Holder::Levee(_))));
    }

    #[test]
    fn an_owner_notices_when_its_lock_file_or_its_run_file_is_replaced() {
        let target = temp("lost");
        std::fs::write(&target, b"run").unwrap();
        // held open, as HDF5 holds the run file: its inode cannot be reused by the new one
        let _open = File::open(&target).unwrap();
        let mut lock = owned(OwnerLock::try_claim(&target).unwrap());
        lock.watch_target();
        assert_eq!(lock.check(), Ok(()));
        std::fs::remove_file(&target).unwrap();
        std::fs::write(&target, b"another run").unwrap();
        assert!(lock
            .check()
            .unwrap_err()
            .contains("run.h5 was removed or replaced"));
        let target = temp("lost-lock");
        let lock = owned(OwnerLock::try_claim(&target).unwrap());
        std::fs::remove_file(lock_path(&target)).unwrap();
        let other = owned(OwnerLock::try_claim(&target).unwrap());
        assert!(lock.check().unwrap_err().contains("lock file"));
        assert_eq!(other.check(), Ok(()));
        // the first owner's release leaves the second's lock file alone
        drop(lock);
        assert!(lock_path(&target).is_file());
        assert!(matches!(holder(&target), Some(Holder::Levee(_))));
    }

    /// Owners that claim and release one file as fast as they can: never two at once. Without
    /// the check that the path still names the locked file, a claimer that opened the lock
    /// file just before its owner removed it would lock the removed file while a third locks
    /// the new one.
    #[test]
    fn claims_racing_with_releases_never_give_two_owners() {
        let target = temp("race");
        let owners = Arc::new(AtomicUsize::new(0));
        let got = Arc::new(AtomicUsize::new(0));
        let threads: Vec<_> = (0..6)
            .map(|_| {
                let (target, owners, got) = (target.clone(), owners.clone(), got.clone());
                std::thread::spawn(move || {
                    for _ in 0..300 {
                        if let Claim::Owned(lock) = OwnerLock::try_claim(&target).unwrap() {
                            assert_eq!(owners.fetch_add(1, Ordering::SeqCst), 0, "two owners");
                            got.fetch_add(1, Ordering::SeqCst);
                            owners.fetch_sub(1, Ordering::SeqCst);
                            drop(lock);
                        }
                    }
                })
            })
            .collect();
        for t in threads {
            t.join().unwrap();
        }
        assert!(got.load(Ordering::SeqCst) > 0);
    }
}
