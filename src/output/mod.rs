//! HDF5 output of a run.
//!
//! A run streams its output into one HDF5 file as it goes ([`RunWriter`]); the file is
//! flushed after every row, so a run that is killed leaves a valid file holding every
//! row written so far. [`RunFile`] reads such a file back (for `levee inspect` and for
//! tests; `levee inspect` renders it for humans).
//!
//! File layout (netCDF-4 compatible: readable with h5py or any HDF5 tool, and as named
//! dimensions with coordinates by xarray, netCDF4-python or MATLAB's `ncread`):
//!
//! | path | dims | contents |
//! | --- | --- | --- |
//! | `/` attributes | | `levee_version`, `created` (ISO 8601 UTC), `scene` (TOML), `status`, CF `Conventions`, `title`, `history` (one line per command that wrote the file), extra warnings |
//! | `/grid` attributes | | `geometry`: `planar` or `axisymmetric` (then `x` holds radii) |
//! | `/grid/x` | (x) | cell centres; attribute `dx` |
//! | `/diagnostics/t` | (t) | output times (always present) |
//! | `/diagnostics/<name>` | (t) | one per diagnostic, in the order given at creation |
//! | `/trajectory/t`, `/trajectory/x` | (t), (x) | output times, cell centres (only with trajectory output) |
//! | `/trajectory/h_u`, `/trajectory/h_l` | (t, x) | thicknesses at every output time |
//! | `/final/x`, `/final/h_u`, `/final/h_l` | (x) | latest full state; attribute `t` |
//! | `/solver` attributes | | solver statistics and settings |
//! | `/diagnostics_extrapolated/t`, `…/<name>`, `…/<name>_order`, `…/<name>_gci`, `…/<name>_half`, `…/<name>_quarter` | (t) | with `output.error_estimate`: each diagnostic's Richardson extrapolation from N, N/2 and N/4 cells, its observed order and GCI (NaN outside the asymptotic range), and the coarse runs' values; attributes `cells`, `dx`; root attribute `error_estimate` says where the estimate stands (see `extrapolated`) |
//! | `/checkpoint/x`, `/checkpoint/{0,1}/h_u`, `h_l` | (x) | full state for `levee resume`, two slots written in turn; slot attributes `t`, `h` (next step size) and the statistics so far; `/checkpoint` attribute `latest` names the last complete slot |
//!
//! `t` and `x` in each group are HDF5 dimension scales (coordinate variables, CF `axis`)
//! attached to every array along them; see [`layout`]. Every dataset carries string
//! attributes `units` and `long_name`. All strings are variable-length UTF-8.

mod attrs;
mod checkpoint_slots;
mod dims;
mod extrapolated;
mod hdf5_writer;
mod inspect;
mod layout;
pub mod lock;
mod trajectory;
#[cfg(test)]
pub(crate) mod writer_tests;

use std::path::{Path, PathBuf};

pub use extrapolated::{
    read_extrapolated, set_estimate_status, write_extrapolated, Extrapolated, ExtrapolatedSeries,
};
pub use hdf5_writer::{RunFileSpec, RunWriter};
pub use inspect::{CheckpointRecord, RunFile};
pub use lock::{Holder, LockRecord, OwnerLock};

/// One scalar diagnostic recorded at every output time, stored as `/diagnostics/<name>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DiagnosticSpec {
    /// Dataset name; must be non-empty, must not contain `/`, must not be `t`.
    pub name: String,
    /// Value of the `units` attribute.
    pub units: String,
    /// Value of the `long_name` attribute.
    pub long_name: String,
}

/// An error writing or reading a run file. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output file exists and overwriting was not asked for.
    #[error("output file {} already exists; use --force to overwrite it", .path.display())]
    Exists { path: PathBuf },
    /// A file to read does not exist.
    #[error("run file {} does not exist", .path.display())]
    NotFound { path: PathBuf },
    /// The HDF5 library reported an error.
    #[error("{}: {what}: {cause}", .path.display())]
    Hdf5 {
        path: PathBuf,
        what: String,
        cause: hdf5::Error,
    },
    /// A file-system operation failed.
    #[error("{}: {what}: {cause}", .path.display())]
    Io {
        path: PathBuf,
        what: String,
        cause: std::io::Error,
    },
    /// Bad arguments (wrong lengths, bad names) or a file that is not a levee run file.
    #[error("{}: {what}", .path.display())]
    Invalid { path: PathBuf, what: String },
    /// Another process owns the file: nothing was changed.
    #[error(
        "{} is in use by {holder}; it was not changed (let that process finish, or write \
         to another file)",
        .path.display()
    )]
    InUse { path: PathBuf, holder: Holder },
    /// The file system has no room for the lock file's reserve: nothing was changed.
    #[error(
        "disk full: the file system of {} has no room for levee's {} kB reserve; nothing was \
         changed: free space and run the command again",
        .path.display(),
        lock::RESERVE_BYTES / 1024
    )]
    NoSpace { path: PathBuf },
    /// The file could not be created or opened (a missing directory, no permission, not a run
    /// file): nothing was changed.
    #[error("{}: {what}: {reason}", .path.display())]
    CannotOpen {
        path: PathBuf,
        what: String,
        reason: String,
    },
    /// Writing an open run file failed, or its owner lost it.
    #[error("{0}")]
    Write(WriteFailure),
}

impl OutputError {
    pub(crate) fn invalid(path: &Path, what: impl Into<String>) -> Self {
        OutputError::Invalid {
            path: path.to_path_buf(),
            what: what.into(),
        }
    }

    /// Whether the error refused the command before it changed anything (exit code 2): the
    /// file exists, is in use, is missing, cannot be created or opened, or is not a run file;
    /// or there is no room to start.
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            OutputError::Exists { .. }
                | OutputError::NotFound { .. }
                | OutputError::Invalid { .. }
                | OutputError::InUse { .. }
                | OutputError::NoSpace { .. }
                | OutputError::CannotOpen { .. }
        )
    }

    /// An error of a write to the open run file at `path`, as a [`WriteFailure`]: what the
    /// operating system said (disk full, an I/O error), without HDF5's call stack.
    pub(crate) fn into_write_failure(self) -> OutputError {
        let (path, what, os) = match self {
            OutputError::Hdf5 { path, what, cause } => {
                let os = os_error_in(&cause.to_string());
                (path, what, os)
            }
            OutputError::Io { path, what, cause } => (path, what, Some(cause)),
            other => return other,
        };
        let kind = match os {
            Some(e) if lock::is_no_space(&e) => WriteFailureKind::DiskFull(os_message(&e)),
            Some(e) => WriteFailureKind::Io(os_message(&e)),
            None => WriteFailureKind::Io(what),
        };
        OutputError::Write(WriteFailure { path, kind })
    }

    /// [`OutputError::CannotOpen`] from an error opening or reading an existing file, with what
    /// the operating system said where it said anything.
    pub(crate) fn into_cannot_open(self) -> OutputError {
        match self {
            OutputError::Hdf5 { path, what, cause } => {
                let text = cause.to_string();
                let reason = os_error_in(&text).map_or(text, |e| os_message(&e));
                OutputError::CannotOpen { path, what, reason }
            }
            OutputError::Io { path, what, cause } => OutputError::CannotOpen {
                path,
                what,
                reason: os_message(&cause),
            },
            other => other,
        }
    }
}

/// The operating-system error an HDF5 error stack reports (`…, errno = 28, error message =
/// 'No space left on device', …`), if it reports one: what a user can act on, where the rest
/// of the stack (buffer addresses, byte counts) is HDF5's business.
pub(crate) fn os_error_in(hdf5_text: &str) -> Option<std::io::Error> {
    let at = hdf5_text.rfind("errno = ")? + "errno = ".len();
    let digits: String = hdf5_text[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect();
    digits
        .parse()
        .ok()
        .filter(|&n| n > 0)
        .map(std::io::Error::from_raw_os_error)
}

/// An I/O error's text without its `(os error N)` suffix.
pub(crate) fn os_message(e: &std::io::Error) -> String {
    let text = e.to_string();
    match text.find(" (os error ") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

/// A write to an open run file that failed, or the loss of its ownership: the run cannot go on,
/// but what it wrote before is in the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteFailure {
    /// The run file.
    pub path: PathBuf,
    pub kind: WriteFailureKind,
}

/// Why a write to a run file failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WriteFailureKind {
    /// No room on the file system (or over the quota, or the file size limit): the operating
    /// system's words.
    DiskFull(String),
    /// Any other write error: the operating system's words, or which write failed.
    Io(String),
    /// The process no longer owns the file: why.
    Lost(String),
}

impl WriteFailure {
    /// What went wrong, in a few words (`disk full`, `write error (Input/output error)`).
    pub fn what(&self) -> String {
        match &self.kind {
            WriteFailureKind::DiskFull(os) if os == "No space left on device" => {
                "disk full".to_string()
            }
            WriteFailureKind::DiskFull(os) => format!("disk full ({os})"),
            WriteFailureKind::Io(why) => format!("write error ({why})"),
            WriteFailureKind::Lost(why) => format!("lost ownership ({why})"),
        }
    }

    /// What to do before `levee resume`.
    pub fn remedy(&self) -> &'static str {
        match &self.kind {
            WriteFailureKind::DiskFull(_) => "free space",
            WriteFailureKind::Io(_) => "fix the cause",
            WriteFailureKind::Lost(_) => "make sure no other process writes the file",
        }
    }
}

impl std::fmt::Display for WriteFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} while writing {}", self.what(), self.path.display())
    }
}

/// Attach the file path and a description of the failed step to an HDF5 error.
pub(crate) trait H5Context<T> {
    fn ctx(self, path: &Path, what: &str) -> Result<T, OutputError>;
    fn with_ctx<F: FnOnce() -> String>(self, path: &Path, what: F) -> Result<T, OutputError>;
}

impl<T> H5Context<T> for hdf5::Result<T> {
    fn ctx(self, path: &Path, what: &str) -> Result<T, OutputError> {
        self.map_err(|cause| OutputError::Hdf5 {
            path: path.to_path_buf(),
            what: what.to_string(),
            cause,
        })
    }

    fn with_ctx<F: FnOnce() -> String>(self, path: &Path, what: F) -> Result<T, OutputError> {
        self.map_err(|cause| OutputError::Hdf5 {
            path: path.to_path_buf(),
            what: what(),
            cause,
        })
    }
}
