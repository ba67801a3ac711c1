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
mod trajectory;
#[cfg(test)]
pub(crate) mod writer_tests;

use std::path::{Path, PathBuf};

pub use extrapolated::{
    read_extrapolated, set_estimate_status, write_extrapolated, Extrapolated, ExtrapolatedSeries,
};
pub use hdf5_writer::{RunFileSpec, RunWriter};
pub use inspect::{CheckpointRecord, RunFile};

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
