//! HDF5 output of a run.
//!
//! A run streams its output into one HDF5 file as it goes ([`RunWriter`]); the file is
//! flushed after every row, so a run that is killed leaves a valid file holding every
//! row written so far. [`RunFile`] reads such a file back (for `levee inspect` and for
//! tests) and [`inspect_report`] renders it for humans.
//!
//! File layout (readable with h5py or any HDF5 tool, no knowledge of levee needed):
//!
//! | path | shape | contents |
//! | --- | --- | --- |
//! | `/` attributes | | `levee_version`, `created` (ISO 8601 UTC), `scene` (TOML), `status`, extra warnings |
//! | `/grid/x` | N | cell centres; attribute `dx` |
//! | `/diagnostics/t` | T | output times (always present) |
//! | `/diagnostics/<name>` | T | one per diagnostic, in the order given at creation |
//! | `/trajectory/t` | T | output times (only with trajectory output) |
//! | `/trajectory/h_u`, `/trajectory/h_l` | T × N | thicknesses at every output time |
//! | `/final/h_u`, `/final/h_l` | N | latest full state; attribute `t` |
//! | `/solver` attributes | | solver statistics and settings |
//! | `/checkpoint/{0,1}/h_u`, `h_l` | N | full state for `levee resume`, two slots written in turn; slot attributes `t`, `h` (next step size) and the statistics so far; `/checkpoint` attribute `latest` names the last complete slot |
//!
//! Every dataset carries string attributes `units` and `long_name`. All strings are
//! variable-length UTF-8.

mod attrs;
mod hdf5_writer;
mod inspect;

use std::path::{Path, PathBuf};

pub use hdf5_writer::{RunFileSpec, RunWriter};
pub use inspect::{inspect_report, CheckpointRecord, RunFile};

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
}

impl OutputError {
    pub(crate) fn invalid(path: &Path, what: impl Into<String>) -> Self {
        OutputError::Invalid {
            path: path.to_path_buf(),
            what: what.into(),
        }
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
