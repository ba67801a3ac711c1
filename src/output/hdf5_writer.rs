//! The run file's writer: creates the file or reopens it to append, and streams its rows.
//!
//! What the datasets are called and carry is in [`super::layout`]; the trajectory stream is
//! [`super::trajectory`], the checkpoint slots [`super::checkpoint_slots`].

use std::path::{Path, PathBuf};

use hdf5::plist::group_create::{AttrCreationOrder, LinkCreationOrder};
use hdf5::{Dataset, File, Group};

use super::attrs::{set_scalar_attr, set_str_attr};
use super::layout::{self, append_value, STATE};
use super::lock::{self, Holder, OwnerLock};
use super::trajectory::Trajectory;
use super::{checkpoint_slots, DiagnosticSpec, H5Context, OutputError};
use crate::model::grid::Geometry;

/// What a new run file holds.
#[derive(Debug, Clone, Copy)]
pub struct RunFileSpec<'a> {
    /// Where to write the file.
    pub path: &'a Path,
    /// Overwrite an existing file.
    pub force: bool,
    /// The fully resolved scene, as TOML text (stored as root attribute `scene`).
    pub scene_toml: &'a str,
    /// One line saying what the file holds (root attribute `title`).
    pub title: &'a str,
    /// Cell centres (N of them, N ≥ 1): `x`, or the radii `r` of an axisymmetric run.
    pub x: &'a [f64],
    /// Planar or axisymmetric: the attribute `geometry` of `/grid`.
    pub geometry: Geometry,
    /// Cell width.
    pub dx: f64,
    /// Store `h_u` and `h_l` at every output time under `/trajectory`.
    pub trajectory: bool,
    /// A moving-mesh run: the number of mesh nodes, stored as `/trajectory/mesh_x`.
    pub mesh_nodes: Option<usize>,
    /// The diagnostics recorded at every output time, in this order.
    pub diagnostics: &'a [DiagnosticSpec],
}

struct FinalState {
    group: Group,
    /// `h_u` and `h_l`, in the order of [`STATE`].
    state: [Dataset; 2],
}

/// An open run file that rows are appended to as the run goes.
///
/// Every call that changes the file flushes it, so a run killed at any point leaves a
/// readable file holding every row appended so far. Dropping the writer closes the file
/// without changing `status`; set it first (e.g. `complete`, `failed: <reason>`).
///
/// The writer owns the file through its [`OwnerLock`], taken before the file is created or
/// opened and released after it is closed. A failed write, or a flush that finds the lock
/// lost, is an [`OutputError::Write`]: the caller stops and records it.
pub struct RunWriter {
    path: PathBuf,
    file: File,
    /// Cell centres (the coordinate `x` of the groups created later).
    x: Vec<f64>,
    n: usize,
    rows: usize,
    diag_t: Dataset,
    diagnostics: Vec<Dataset>,
    trajectory: Option<Trajectory>,
    final_state: Option<FinalState>,
    solver: Group,
    /// Last, so that it is released after every HDF5 handle above has closed the file.
    lock: OwnerLock,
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

/// The checks of a new file that need no ownership, made before the lock is taken (so that a
/// refusal creates not even a lock file) and again under it (`owned`): a grid, usable
/// diagnostic names, not a directory, and no existing file unless `force`.
fn check_new_file(spec: &RunFileSpec, owned: bool) -> Result<(), OutputError> {
    let path = spec.path;
    if spec.x.is_empty() {
        return Err(OutputError::invalid(path, "the grid has no cells"));
    }
    check_diagnostic_names(path, spec.diagnostics)?;
    let exists = path.try_exists().map_err(|cause| OutputError::CannotOpen {
        path: path.to_path_buf(),
        what: "cannot check whether the output file exists".into(),
        reason: super::os_message(&cause),
    })?;
    if exists && path.is_dir() {
        return Err(OutputError::invalid(
            path,
            "output path is a directory, not a file",
        ));
    }
    if exists && !spec.force {
        // Say so if a run is writing it: `--force` would not help.
        let holder = if owned { None } else { lock::holder(path) };
        return Err(match holder {
            Some(holder) => OutputError::InUse {
                path: path.to_path_buf(),
                holder,
            },
            None => OutputError::Exists {
                path: path.to_path_buf(),
            },
        });
    }
    Ok(())
}

/// A new file's handles, before it has a writer.
struct NewFile {
    file: File,
    diag_t: Dataset,
    diagnostics: Vec<Dataset>,
    trajectory: Option<Trajectory>,
    solver: Group,
}

impl NewFile {
    fn into_writer(self, path: &Path, x: &[f64], lock: OwnerLock) -> RunWriter {
        RunWriter {
            path: path.to_path_buf(),
            file: self.file,
            x: x.to_vec(),
            n: x.len(),
            rows: 0,
            diag_t: self.diag_t,
            diagnostics: self.diagnostics,
            trajectory: self.trajectory,
            final_state: None,
            solver: self.solver,
            lock,
        }
    }
}

impl RunWriter {
    /// Create a new run file with `status = "running"`, the grid and empty series, owning it
    /// from before it exists (see [`Self::create_owned`]).
    ///
    /// Refuses an existing file unless `spec.force`, and a file another process owns.
    pub fn create(spec: &RunFileSpec) -> Result<RunWriter, OutputError> {
        check_new_file(spec, false)?;
        let lock = OwnerLock::claim(spec.path)?;
        Self::create_owned(spec, lock)
    }

    /// [`Self::create`] with the ownership already taken (`lock` on `spec.path`).
    ///
    /// An existing file is replaced only with `spec.force`, and not while another program
    /// has it open for writing; it is removed and a new file created, never truncated, so a
    /// reader that has the old one open keeps it whole. A write that fails once the new file
    /// exists removes it again (it holds nothing yet) and is an [`OutputError::Write`].
    pub fn create_owned(spec: &RunFileSpec, mut lock: OwnerLock) -> Result<RunWriter, OutputError> {
        let path = spec.path;
        check_new_file(spec, true)?;
        lock.ensure_reserve(lock::reserve_for(spec.x.len()))?;
        if path.exists() {
            if lock::open_for_writing_elsewhere(path) {
                return Err(OutputError::InUse {
                    path: path.to_path_buf(),
                    holder: Holder::OtherProgram,
                });
            }
            std::fs::remove_file(path).map_err(|cause| OutputError::CannotOpen {
                path: path.to_path_buf(),
                what: "cannot replace the existing file".into(),
                reason: cause.to_string(),
            })?;
        }
        let file = File::create_excl(path)
            .ctx(path, "cannot create output file")
            .map_err(OutputError::into_cannot_open)?;
        lock.watch_target();
        match Self::populate(spec, file) {
            Ok(parts) => Ok(parts.into_writer(path, spec.x, lock)),
            Err(e) => {
                let _ = std::fs::remove_file(path);
                Err(e.into_write_failure())
            }
        }
    }

    /// The root attributes, the grid and the empty series of a new file.
    fn populate(spec: &RunFileSpec, file: File) -> Result<NewFile, OutputError> {
        let path = spec.path;
        let root: &Group = &file;
        layout::write_global_attrs(root, spec.scene_toml, spec.title)
            .ctx(path, "cannot write the root attributes")?;

        // Grid.
        let grid = file.create_group("grid").ctx(path, "cannot create /grid")?;
        set_str_attr(&grid, "geometry", spec.geometry.name())
            .ctx(path, "cannot write attribute geometry of /grid")?;
        let x = layout::x_coordinate(&grid, spec.x).ctx(path, "cannot write /grid/x")?;
        set_scalar_attr(&x, "dx", &spec.dx).ctx(path, "cannot write attribute dx of /grid/x")?;

        // Diagnostics, in creation order so a reader gets them back in the given order.
        let diag = file
            .create_group_builder()
            .with_gcpl(|p| p.link_creation_order(LinkCreationOrder::Indexed))
            .create("diagnostics")
            .ctx(path, "cannot create /diagnostics")?;
        let diag_t = layout::time_coordinate(&diag).ctx(path, "cannot create /diagnostics/t")?;
        let mut diagnostics = Vec::with_capacity(spec.diagnostics.len());
        for d in spec.diagnostics {
            let ds = layout::new_series(&diag, &d.name, &diag_t, &d.units, &d.long_name)
                .with_ctx(path, || format!("cannot create /diagnostics/{}", d.name))?;
            diagnostics.push(ds);
        }

        let trajectory = if spec.trajectory {
            Some(Trajectory::create(&file, path, spec.x, spec.mesh_nodes)?)
        } else {
            None
        };

        let solver = file
            .create_group_builder()
            .with_gcpl(|p| p.attr_creation_order(AttrCreationOrder::Indexed))
            .create("solver")
            .ctx(path, "cannot create /solver")?;

        file.flush().ctx(path, "cannot flush output file")?;
        Ok(NewFile {
            file,
            diag_t,
            diagnostics,
            trajectory,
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

    /// Flush the file, then check that this process still owns it.
    fn flush(&self) -> Result<(), OutputError> {
        self.file
            .flush()
            .ctx(&self.path, "cannot flush output file")
            .map_err(OutputError::into_write_failure)?;
        self.check_owner()
    }

    /// [`OutputError::Write`] if this process no longer owns the file ([`OwnerLock::check`]).
    fn check_owner(&self) -> Result<(), OutputError> {
        self.lock.check().map_err(|why| {
            OutputError::Write(super::WriteFailure {
                path: self.path.clone(),
                kind: super::WriteFailureKind::Lost(why),
            })
        })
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
        self.append_with_mesh(t, h_u, h_l, None, diagnostics)
    }

    /// [`Self::append`], with the moving mesh's node positions of the same time (stored if the
    /// file was created with `mesh_nodes`).
    pub fn append_with_mesh(
        &mut self,
        t: f64,
        h_u: &[f64],
        h_l: &[f64],
        mesh: Option<&[f64]>,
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
            traj.append(path, row, t, [h_u, h_l], mesh)
                .map_err(OutputError::into_write_failure)?;
        }
        for (ds, &value) in self.diagnostics.iter().zip(diagnostics) {
            append_value(ds, row, value)
                .with_ctx(path, || format!("cannot append row {row} to {}", ds.name()))
                .map_err(OutputError::into_write_failure)?;
        }
        append_value(&self.diag_t, row, t)
            .with_ctx(path, || {
                format!("cannot append row {row} to /diagnostics/t")
            })
            .map_err(OutputError::into_write_failure)?;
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
        self.check_state("write_final_state", h_u, h_l)
            .map_err(OutputError::into_write_failure)?;
        let path = self.path.as_path();
        if self.final_state.is_none() {
            let group = self
                .file
                .create_group("final")
                .ctx(path, "cannot create /final")
                .map_err(OutputError::into_write_failure)?;
            let x = layout::x_coordinate(&group, &self.x)
                .ctx(path, "cannot create /final/x")
                .map_err(OutputError::into_write_failure)?;
            let make = |(name, long_name): (&str, &str)| {
                layout::new_profile(&group, name, &x, long_name)
                    .with_ctx(path, || format!("cannot create /final/{name}"))
            };
            let state = [
                make(STATE[0]).map_err(OutputError::into_write_failure)?,
                make(STATE[1]).map_err(OutputError::into_write_failure)?,
            ];
            self.final_state = Some(FinalState { group, state });
        }
        if let Some(fin) = &self.final_state {
            for ((name, _), (ds, values)) in STATE.iter().zip(fin.state.iter().zip([h_u, h_l])) {
                ds.write(values)
                    .with_ctx(path, || format!("cannot write /final/{name}"))
                    .map_err(OutputError::into_write_failure)?;
                set_scalar_attr(ds, "t", &t)
                    .with_ctx(path, || {
                        format!("cannot write attribute t of /final/{name}")
                    })
                    .map_err(OutputError::into_write_failure)?;
            }
            set_scalar_attr(&fin.group, "t", &t)
                .ctx(path, "cannot write attribute t of /final")
                .map_err(OutputError::into_write_failure)?;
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
        set_str_attr(&self.solver, key, value)
            .with_ctx(&self.path, || {
                format!("cannot write attribute {key:?} of /solver")
            })
            .map_err(OutputError::into_write_failure)?;
        self.flush()
    }

    /// Set (or overwrite) a floating-point attribute of `/solver`. Flushes the file.
    pub fn set_solver_attr_f64(&mut self, key: &str, value: f64) -> Result<(), OutputError> {
        set_scalar_attr(&self.solver, key, &value)
            .with_ctx(&self.path, || {
                format!("cannot write attribute {key:?} of /solver")
            })
            .map_err(OutputError::into_write_failure)?;
        self.flush()
    }

    /// Set (or overwrite) an unsigned integer attribute of `/solver`. Flushes the file.
    pub fn set_solver_attr_u64(&mut self, key: &str, value: u64) -> Result<(), OutputError> {
        set_scalar_attr(&self.solver, key, &value)
            .with_ctx(&self.path, || {
                format!("cannot write attribute {key:?} of /solver")
            })
            .map_err(OutputError::into_write_failure)?;
        self.flush()
    }

    /// Set (or overwrite) a string attribute of the root group (e.g. `warnings`).
    /// Flushes the file.
    pub fn set_root_attr_str(&mut self, key: &str, value: &str) -> Result<(), OutputError> {
        let root: &Group = &self.file;
        set_str_attr(root, key, value)
            .with_ctx(&self.path, || {
                format!("cannot write root attribute {key:?}")
            })
            .map_err(OutputError::into_write_failure)?;
        self.flush()
    }

    /// Write a checkpoint of the full state (`t`, next step size `h`, `h_u`, `h_l`, the
    /// solver's own state vector if it is not the output grid's, and the scalar `attrs`:
    /// statistics so far, ...) into the next slot of `/checkpoint` (see
    /// [`super::checkpoint_slots`]). Flushes the file.
    pub fn write_checkpoint(
        &mut self,
        t: f64,
        h: f64,
        h_u: &[f64],
        h_l: &[f64],
        model_state: Option<&[f64]>,
        attrs: &[(&str, f64)],
    ) -> Result<(), OutputError> {
        self.check_state("write_checkpoint", h_u, h_l)?;
        let slot = checkpoint_slots::Slot {
            t,
            h,
            state: [h_u, h_l],
            model_state,
            attrs,
        };
        checkpoint_slots::write(&self.file, &self.path, &self.x, slot)
            .map_err(OutputError::into_write_failure)?;
        self.check_owner()
    }

    /// Reopen an existing run file read-write to append to it (`levee resume`), owning it (see
    /// [`Self::open_append_owned`]).
    pub fn open_append(path: &Path) -> Result<RunWriter, OutputError> {
        if !path.is_file() {
            return Err(OutputError::NotFound {
                path: path.to_path_buf(),
            });
        }
        let lock = OwnerLock::claim(path)?;
        Self::open_append_owned(path, lock)
    }

    /// [`Self::open_append`] with the ownership already taken (`lock` on `path`): every series
    /// continues after its last complete row (a row cut short by a crash is overwritten).
    ///
    /// Refuses (nothing changed) a file another program has open for writing, and one that is
    /// not a run file.
    pub fn open_append_owned(path: &Path, mut lock: OwnerLock) -> Result<RunWriter, OutputError> {
        if !path.is_file() {
            return Err(OutputError::NotFound {
                path: path.to_path_buf(),
            });
        }
        let file = match File::open_rw(path) {
            // HDF5's own lock: a writer without a lock file of ours (an older levee, h5py).
            Err(e)
                if super::os_error_in(&e.to_string()).and_then(|o| o.raw_os_error())
                    == Some(11) =>
            {
                return Err(OutputError::InUse {
                    path: path.to_path_buf(),
                    holder: Holder::OtherProgram,
                })
            }
            r => r
                .ctx(path, "cannot open the run file for appending")
                .map_err(OutputError::into_cannot_open)?,
        };
        // The reserve before anything is written: the open has changed nothing yet.
        let cells = file.dataset("grid/x").map_or(0, |x| x.size());
        lock.ensure_reserve(lock::reserve_for(cells))?;
        let parts = Self::open_parts(path, &file).map_err(OutputError::into_cannot_open)?;
        lock.watch_target();
        let (x, diag_t, diagnostics, trajectory, final_state, solver) = parts;
        let n = x.len();
        let mut rows = diagnostics
            .iter()
            .map(layout::len)
            .fold(layout::len(&diag_t), usize::min);
        if let Some(tr) = &trajectory {
            rows = rows.min(tr.rows());
        }
        let writer = RunWriter {
            path: path.to_path_buf(),
            file,
            x,
            n,
            rows,
            diag_t,
            diagnostics,
            trajectory,
            final_state,
            solver,
            lock,
        };
        layout::append_history(&writer.file)
            .ctx(path, "cannot write attribute history")
            .map_err(OutputError::into_write_failure)?;
        Ok(writer)
    }

    /// The handles of an existing run file's datasets (reading only).
    #[allow(clippy::type_complexity)]
    fn open_parts(
        path: &Path,
        file: &File,
    ) -> Result<
        (
            Vec<f64>,
            Dataset,
            Vec<Dataset>,
            Option<Trajectory>,
            Option<FinalState>,
            Group,
        ),
        OutputError,
    > {
        let x = file
            .dataset("grid/x")
            .ctx(path, "not a levee run file: cannot open /grid/x")?;
        let x = x.read_raw::<f64>().ctx(path, "cannot read /grid/x")?;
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
        let trajectory = Trajectory::open(file, path)?;
        let final_state = if file.link_exists("final") {
            let group = file.group("final").ctx(path, "cannot open /final")?;
            let open = |name: &str| {
                group
                    .dataset(name)
                    .with_ctx(path, || format!("cannot open /final/{name}"))
            };
            let state = [open(STATE[0].0)?, open(STATE[1].0)?];
            Some(FinalState { group, state })
        } else {
            None
        };
        let solver = if file.link_exists("solver") {
            file.group("solver")
        } else {
            file.create_group("solver")
        }
        .ctx(path, "cannot open /solver")?;
        Ok((x, diag_t, diagnostics, trajectory, final_state, solver))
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

    /// The owner that died holding the file, whose lock this writer took over.
    pub fn previous_owner(&self) -> Option<&super::LockRecord> {
        self.lock.previous()
    }

    /// Give back the space the lock file keeps, so that a run whose disk is full can still
    /// record its failure ([`OwnerLock::release_reserve`]).
    pub fn release_reserve(&mut self) {
        self.lock.release_reserve();
    }

    /// Close the file and hand back its ownership, to finish what the run writes after the
    /// file is closed (`/physical`) before another process may take it.
    pub fn close(self) -> OwnerLock {
        // The other fields, every HDF5 handle, are dropped as this returns.
        self.lock
    }
}
