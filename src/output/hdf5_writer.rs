//! Streaming writer of a run file.

use std::path::{Path, PathBuf};

use hdf5::plist::group_create::{AttrCreationOrder, LinkCreationOrder};
use hdf5::{Dataset, File, Group};

use super::attrs::{set_scalar_attr, set_str_attr};
use super::{DiagnosticSpec, H5Context, OutputError};

/// Chunk length of the one-dimensional extendable datasets (time, diagnostics).
const SERIES_CHUNK: usize = 256;
/// Deflate level of the trajectory datasets.
const DEFLATE_LEVEL: u8 = 4;

pub(crate) const TIME_UNITS: &str = "T_g";
pub(crate) const TIME_LONG_NAME: &str = "dimensionless time";
pub(crate) const X_UNITS: &str = "L (bed thickness)";
pub(crate) const X_LONG_NAME: &str = "cell centre";
pub(crate) const H_UNITS: &str = "L";
pub(crate) const H_U_LONG_NAME: &str = "liquid thickness";
pub(crate) const H_L_LONG_NAME: &str = "granular layer thickness";

/// What a new run file holds.
#[derive(Debug, Clone, Copy)]
pub struct RunFileSpec<'a> {
    /// Where to write the file.
    pub path: &'a Path,
    /// Overwrite an existing file.
    pub force: bool,
    /// The fully resolved scene, as TOML text (stored as root attribute `scene`).
    pub scene_toml: &'a str,
    /// Cell centres (N of them, N ≥ 1).
    pub x: &'a [f64],
    /// Cell width.
    pub dx: f64,
    /// Store `h_u` and `h_l` at every output time under `/trajectory`.
    pub trajectory: bool,
    /// The diagnostics recorded at every output time, in this order.
    pub diagnostics: &'a [DiagnosticSpec],
}

struct Trajectory {
    t: Dataset,
    h_u: Dataset,
    h_l: Dataset,
}

struct FinalState {
    group: Group,
    h_u: Dataset,
    h_l: Dataset,
}

/// An open run file that rows are appended to as the run goes.
///
/// Every call that changes the file flushes it, so a run killed at any point leaves a
/// readable file holding every row appended so far. Dropping the writer closes the file
/// without changing `status`; set it first (e.g. `complete`, `failed: <reason>`).
pub struct RunWriter {
    path: PathBuf,
    file: File,
    n: usize,
    rows: usize,
    diag_t: Dataset,
    diagnostics: Vec<Dataset>,
    trajectory: Option<Trajectory>,
    final_state: Option<FinalState>,
    solver: Group,
}

impl std::fmt::Debug for RunWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunWriter")
            .field("path", &self.path)
            .field("n", &self.n)
            .field("rows", &self.rows)
            .field("diagnostics", &self.diagnostics.len())
            .field("trajectory", &self.trajectory.is_some())
            .finish()
    }
}

fn check_diagnostic_names(path: &Path, diagnostics: &[DiagnosticSpec]) -> Result<(), OutputError> {
    for (i, d) in diagnostics.iter().enumerate() {
        let bad = if d.name.is_empty() {
            Some("is empty")
        } else if d.name.contains('/') {
            Some("contains '/'")
        } else if d.name == "t" || d.name == "." {
            Some("is reserved")
        } else if diagnostics[..i].iter().any(|e| e.name == d.name) {
            Some("is given twice")
        } else {
            None
        };
        if let Some(why) = bad {
            return Err(OutputError::invalid(
                path,
                format!("diagnostic name {:?} {why}", d.name),
            ));
        }
    }
    Ok(())
}

fn label(ds: &Dataset, units: &str, long_name: &str) -> hdf5::Result<()> {
    set_str_attr(ds, "units", units)?;
    set_str_attr(ds, "long_name", long_name)
}

/// A one-dimensional, extendable series of f64, initially empty.
fn new_series(group: &Group, name: &str, units: &str, long_name: &str) -> hdf5::Result<Dataset> {
    let ds = group
        .new_dataset::<f64>()
        .chunk(SERIES_CHUNK)
        .shape(0..)
        .create(name)?;
    label(&ds, units, long_name)?;
    Ok(ds)
}

/// A T × N extendable array of f64, initially 0 × N, chunked by row and compressed.
fn new_rows(group: &Group, name: &str, n: usize, long_name: &str) -> hdf5::Result<Dataset> {
    let ds = group
        .new_dataset::<f64>()
        .chunk((1, n))
        .shuffle()
        .deflate(DEFLATE_LEVEL)
        .shape((0.., n))
        .create(name)?;
    label(&ds, H_UNITS, long_name)?;
    Ok(ds)
}

fn append_value(ds: &Dataset, row: usize, value: f64) -> hdf5::Result<()> {
    ds.resize(row + 1)?;
    ds.write_slice(&[value][..], row..row + 1)
}

fn append_row(ds: &Dataset, row: usize, n: usize, values: &[f64]) -> hdf5::Result<()> {
    ds.resize((row + 1, n))?;
    ds.write_slice(values, (row, ..))
}

impl RunWriter {
    /// Create a new run file with `status = "running"`, the grid and empty series.
    ///
    /// Refuses an existing file unless `spec.force`.
    pub fn create(spec: &RunFileSpec) -> Result<RunWriter, OutputError> {
        let path = spec.path;
        let n = spec.x.len();
        if n == 0 {
            return Err(OutputError::invalid(path, "the grid has no cells"));
        }
        check_diagnostic_names(path, spec.diagnostics)?;

        let exists = path.try_exists().map_err(|cause| OutputError::Io {
            path: path.to_path_buf(),
            what: "cannot check whether the output file exists".into(),
            cause,
        })?;
        if exists && !spec.force {
            return Err(OutputError::Exists {
                path: path.to_path_buf(),
            });
        }
        if exists && path.is_dir() {
            return Err(OutputError::invalid(
                path,
                "output path is a directory, not a file",
            ));
        }
        let file = if spec.force {
            File::create(path)
        } else {
            // Fails if the file appeared since the check above.
            File::create_excl(path)
        }
        .ctx(path, "cannot create output file")?;

        let root: &Group = &file;
        set_str_attr(root, "levee_version", env!("CARGO_PKG_VERSION"))
            .ctx(path, "cannot write attribute levee_version")?;
        let created = chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true);
        set_str_attr(root, "created", &created).ctx(path, "cannot write attribute created")?;
        set_str_attr(root, "scene", spec.scene_toml).ctx(path, "cannot write attribute scene")?;
        set_str_attr(root, "status", "running").ctx(path, "cannot write attribute status")?;

        // Grid.
        let grid = file.create_group("grid").ctx(path, "cannot create /grid")?;
        let x = grid
            .new_dataset_builder()
            .with_data(spec.x)
            .create("x")
            .ctx(path, "cannot write /grid/x")?;
        label(&x, X_UNITS, X_LONG_NAME).ctx(path, "cannot label /grid/x")?;
        set_scalar_attr(&x, "dx", &spec.dx).ctx(path, "cannot write attribute dx of /grid/x")?;

        // Diagnostics, in creation order so a reader gets them back in the given order.
        let diag = file
            .create_group_builder()
            .with_gcpl(|p| p.link_creation_order(LinkCreationOrder::Indexed))
            .create("diagnostics")
            .ctx(path, "cannot create /diagnostics")?;
        let diag_t = new_series(&diag, "t", TIME_UNITS, TIME_LONG_NAME)
            .ctx(path, "cannot create /diagnostics/t")?;
        let mut diagnostics = Vec::with_capacity(spec.diagnostics.len());
        for d in spec.diagnostics {
            let ds = new_series(&diag, &d.name, &d.units, &d.long_name)
                .with_ctx(path, || format!("cannot create /diagnostics/{}", d.name))?;
            diagnostics.push(ds);
        }

        // Trajectory.
        let trajectory = if spec.trajectory {
            let g = file
                .create_group("trajectory")
                .ctx(path, "cannot create /trajectory")?;
            Some(Trajectory {
                t: new_series(&g, "t", TIME_UNITS, TIME_LONG_NAME)
                    .ctx(path, "cannot create /trajectory/t")?,
                h_u: new_rows(&g, "h_u", n, H_U_LONG_NAME)
                    .ctx(path, "cannot create /trajectory/h_u")?,
                h_l: new_rows(&g, "h_l", n, H_L_LONG_NAME)
                    .ctx(path, "cannot create /trajectory/h_l")?,
            })
        } else {
            None
        };

        let solver = file
            .create_group_builder()
            .with_gcpl(|p| p.attr_creation_order(AttrCreationOrder::Indexed))
            .create("solver")
            .ctx(path, "cannot create /solver")?;

        file.flush().ctx(path, "cannot flush output file")?;
        Ok(RunWriter {
            path: path.to_path_buf(),
            file,
            n,
            rows: 0,
            diag_t,
            diagnostics,
            trajectory,
            final_state: None,
            solver,
        })
    }

    fn check_state(&self, what: &str, h_u: &[f64], h_l: &[f64]) -> Result<(), OutputError> {
        if h_u.len() != self.n || h_l.len() != self.n {
            return Err(OutputError::invalid(
                &self.path,
                format!(
                    "{what}: h_u has {} values and h_l {}, the grid has {} cells",
                    h_u.len(),
                    h_l.len(),
                    self.n
                ),
            ));
        }
        Ok(())
    }

    fn flush(&self) -> Result<(), OutputError> {
        self.file
            .flush()
            .ctx(&self.path, "cannot flush output file")
    }

    /// Append one output time: `t`, one value per diagnostic (in the order given at
    /// creation) and, with trajectory output on, the state `h_u`, `h_l` (ignored
    /// otherwise). Flushes the file.
    pub fn append(
        &mut self,
        t: f64,
        h_u: &[f64],
        h_l: &[f64],
        diagnostics: &[f64],
    ) -> Result<(), OutputError> {
        if diagnostics.len() != self.diagnostics.len() {
            return Err(OutputError::invalid(
                &self.path,
                format!(
                    "append: {} diagnostic values given, the file has {} diagnostics",
                    diagnostics.len(),
                    self.diagnostics.len()
                ),
            ));
        }
        let row = self.rows;
        let path = self.path.as_path();
        if let Some(traj) = &self.trajectory {
            if h_u.len() != self.n || h_l.len() != self.n {
                return Err(OutputError::invalid(
                    path,
                    format!(
                        "append: h_u has {} values and h_l {}, the grid has {} cells",
                        h_u.len(),
                        h_l.len(),
                        self.n
                    ),
                ));
            }
            append_row(&traj.h_u, row, self.n, h_u).with_ctx(path, || {
                format!("cannot append row {row} to /trajectory/h_u")
            })?;
            append_row(&traj.h_l, row, self.n, h_l).with_ctx(path, || {
                format!("cannot append row {row} to /trajectory/h_l")
            })?;
            append_value(&traj.t, row, t)
                .with_ctx(path, || format!("cannot append row {row} to /trajectory/t"))?;
        }
        for (ds, &value) in self.diagnostics.iter().zip(diagnostics) {
            append_value(ds, row, value)
                .with_ctx(path, || format!("cannot append row {row} to {}", ds.name()))?;
        }
        append_value(&self.diag_t, row, t).with_ctx(path, || {
            format!("cannot append row {row} to /diagnostics/t")
        })?;
        self.rows += 1;
        self.flush()
    }

    /// Write the latest full state to `/final` (created on first call, overwritten in
    /// place after). Flushes the file.
    pub fn write_final_state(
        &mut self,
        t: f64,
        h_u: &[f64],
        h_l: &[f64],
    ) -> Result<(), OutputError> {
        self.check_state("write_final_state", h_u, h_l)?;
        let path = self.path.as_path();
        if self.final_state.is_none() {
            let group = self
                .file
                .create_group("final")
                .ctx(path, "cannot create /final")?;
            let make = |name: &str, long_name: &str| -> hdf5::Result<Dataset> {
                let ds = group.new_dataset::<f64>().shape(self.n).create(name)?;
                label(&ds, H_UNITS, long_name)?;
                Ok(ds)
            };
            let h_u = make("h_u", H_U_LONG_NAME).ctx(path, "cannot create /final/h_u")?;
            let h_l = make("h_l", H_L_LONG_NAME).ctx(path, "cannot create /final/h_l")?;
            self.final_state = Some(FinalState { group, h_u, h_l });
        }
        if let Some(fin) = &self.final_state {
            fin.h_u.write(h_u).ctx(path, "cannot write /final/h_u")?;
            fin.h_l.write(h_l).ctx(path, "cannot write /final/h_l")?;
            set_scalar_attr(&fin.h_u, "t", &t)
                .ctx(path, "cannot write attribute t of /final/h_u")?;
            set_scalar_attr(&fin.h_l, "t", &t)
                .ctx(path, "cannot write attribute t of /final/h_l")?;
            set_scalar_attr(&fin.group, "t", &t).ctx(path, "cannot write attribute t of /final")?;
        }
        self.flush()
    }

    /// Set the root attribute `status` (`running`, `complete`, `failed: <reason>`,
    /// `interrupted`, ...). Flushes the file.
    pub fn set_status(&mut self, status: &str) -> Result<(), OutputError> {
        self.set_root_attr_str("status", status)
    }

    /// Set (or overwrite) a string attribute of `/solver`. Flushes the file.
    pub fn set_solver_attr_str(&mut self, key: &str, value: &str) -> Result<(), OutputError> {
        set_str_attr(&self.solver, key, value).with_ctx(&self.path, || {
            format!("cannot write attribute {key:?} of /solver")
        })?;
        self.flush()
    }

    /// Set (or overwrite) a floating-point attribute of `/solver`. Flushes the file.
    pub fn set_solver_attr_f64(&mut self, key: &str, value: f64) -> Result<(), OutputError> {
        set_scalar_attr(&self.solver, key, &value).with_ctx(&self.path, || {
            format!("cannot write attribute {key:?} of /solver")
        })?;
        self.flush()
    }

    /// Set (or overwrite) an unsigned integer attribute of `/solver`. Flushes the file.
    pub fn set_solver_attr_u64(&mut self, key: &str, value: u64) -> Result<(), OutputError> {
        set_scalar_attr(&self.solver, key, &value).with_ctx(&self.path, || {
            format!("cannot write attribute {key:?} of /solver")
        })?;
        self.flush()
    }

    /// Set (or overwrite) a string attribute of the root group (e.g. `warnings`).
    /// Flushes the file.
    pub fn set_root_attr_str(&mut self, key: &str, value: &str) -> Result<(), OutputError> {
        let root: &Group = &self.file;
        set_str_attr(root, key, value).with_ctx(&self.path, || {
            format!("cannot write root attribute {key:?}")
        })?;
        self.flush()
    }

    /// Write a checkpoint of the full state under `/checkpoint`: two slots `/checkpoint/0`
    /// and `/checkpoint/1` written alternately, each with datasets `h_u`, `h_l` and scalar
    /// f64 attributes `t`, `h` and `attrs` (statistics so far, ...); the attribute `latest`
    /// of `/checkpoint` names the slot last written completely. A crash while a slot is
    /// written leaves the other one intact. Flushes the file.
    pub fn write_checkpoint(
        &mut self,
        t: f64,
        h: f64,
        h_u: &[f64],
        h_l: &[f64],
        attrs: &[(&str, f64)],
    ) -> Result<(), OutputError> {
        self.check_state("write_checkpoint", h_u, h_l)?;
        let path = self.path.clone();
        let path = path.as_path();
        let group = if self.file.link_exists("checkpoint") {
            self.file.group("checkpoint")
        } else {
            self.file.create_group("checkpoint")
        }
        .ctx(path, "cannot create /checkpoint")?;
        let latest = if super::attrs::has_attr(&group, "latest").unwrap_or(false) {
            group
                .attr("latest")
                .and_then(|a| a.read_scalar::<u64>())
                .ok()
        } else {
            None
        };
        let slot = match latest {
            Some(0) => 1u64,
            _ => 0u64,
        };
        let name = slot.to_string();
        let g = if group.link_exists(&name) {
            group.group(&name)
        } else {
            group.create_group(&name)
        }
        .with_ctx(path, || format!("cannot create /checkpoint/{name}"))?;
        for (ds_name, values, long_name) in
            [("h_u", h_u, H_U_LONG_NAME), ("h_l", h_l, H_L_LONG_NAME)]
        {
            let ds = if g.link_exists(ds_name) {
                g.dataset(ds_name)
            } else {
                g.new_dataset::<f64>()
                    .shape(self.n)
                    .create(ds_name)
                    .and_then(|ds| label(&ds, H_UNITS, long_name).map(|_| ds))
            }
            .with_ctx(path, || {
                format!("cannot create /checkpoint/{name}/{ds_name}")
            })?;
            ds.write(values).with_ctx(path, || {
                format!("cannot write /checkpoint/{name}/{ds_name}")
            })?;
        }
        for (key, value) in [("t", t), ("h", h)].iter().chain(attrs.iter()) {
            set_scalar_attr(&g, key, value).with_ctx(path, || {
                format!("cannot write attribute {key:?} of /checkpoint/{name}")
            })?;
        }
        self.flush()?;
        set_scalar_attr(&group, "latest", &slot)
            .ctx(path, "cannot write attribute latest of /checkpoint")?;
        set_scalar_attr(&group, "t", &t).ctx(path, "cannot write attribute t of /checkpoint")?;
        self.flush()
    }

    /// Reopen an existing run file read-write to append to it (`levee resume`): every series
    /// continues after its last complete row (a row cut short by a crash is overwritten).
    pub fn open_append(path: &Path) -> Result<RunWriter, OutputError> {
        if !path.is_file() {
            return Err(OutputError::NotFound {
                path: path.to_path_buf(),
            });
        }
        let file = File::open_rw(path).ctx(path, "cannot open the run file for appending")?;
        let x = file
            .dataset("grid/x")
            .ctx(path, "not a levee run file: cannot open /grid/x")?;
        let n = x.size();
        let diag = file
            .group("diagnostics")
            .ctx(path, "not a levee run file: cannot open /diagnostics")?;
        let diag_t = diag.dataset("t").ctx(path, "cannot open /diagnostics/t")?;
        let names = diag
            .member_names_by(
                hdf5::IndexType::CreationOrder,
                hdf5::IterationOrder::Increasing,
            )
            .or_else(|_| diag.member_names())
            .ctx(path, "cannot list /diagnostics")?;
        let mut diagnostics = Vec::new();
        for name in names.iter().filter(|n| n.as_str() != "t") {
            diagnostics.push(
                diag.dataset(name)
                    .with_ctx(path, || format!("cannot open /diagnostics/{name}"))?,
            );
        }
        let trajectory = if file.link_exists("trajectory") {
            let open = |name: &str| {
                file.dataset(&format!("trajectory/{name}"))
                    .with_ctx(path, || format!("cannot open /trajectory/{name}"))
            };
            Some(Trajectory {
                t: open("t")?,
                h_u: open("h_u")?,
                h_l: open("h_l")?,
            })
        } else {
            None
        };
        let final_state = if file.link_exists("final") {
            let group = file.group("final").ctx(path, "cannot open /final")?;
            let h_u = group.dataset("h_u").ctx(path, "cannot open /final/h_u")?;
            let h_l = group.dataset("h_l").ctx(path, "cannot open /final/h_l")?;
            Some(FinalState { group, h_u, h_l })
        } else {
            None
        };
        let solver = if file.link_exists("solver") {
            file.group("solver")
        } else {
            file.create_group("solver")
        }
        .ctx(path, "cannot open /solver")?;
        let len = |ds: &Dataset| ds.shape().first().copied().unwrap_or(0);
        let mut rows = diagnostics.iter().map(len).fold(len(&diag_t), usize::min);
        if let Some(tr) = &trajectory {
            rows = rows.min(len(&tr.t)).min(len(&tr.h_u)).min(len(&tr.h_l));
        }
        Ok(RunWriter {
            path: path.to_path_buf(),
            file,
            n,
            rows,
            diag_t,
            diagnostics,
            trajectory,
            final_state,
            solver,
        })
    }

    /// Time of the last complete row, if any.
    pub fn last_time(&self) -> Result<Option<f64>, OutputError> {
        if self.rows == 0 {
            return Ok(None);
        }
        let r = self.rows - 1;
        let v = self
            .diag_t
            .read_slice_1d::<f64, _>(r..r + 1)
            .ctx(&self.path, "cannot read /diagnostics/t")?;
        Ok(v.first().copied())
    }

    /// Number of output times appended so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::output::RunFile;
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
            x: &X,
            dx: 0.5,
            trajectory,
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
            super::super::attrs::read_str_attr(&f, "warnings").unwrap(),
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
            assert_eq!(
                super::super::attrs::read_str_attr(&ds, "units").unwrap(),
                units
            );
            assert!(!super::super::attrs::read_str_attr(&ds, "long_name")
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
                "output::hdf5_writer::tests::killed_writer_child",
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
}
