//! The run file's writer: creates the file or reopens it to append, and streams its rows.
//!
//! What the datasets are called and carry is in [`super::layout`]; the trajectory stream is
//! [`super::trajectory`], the checkpoint slots [`super::checkpoint_slots`].

use std::path::{Path, PathBuf};

use hdf5::plist::group_create::{AttrCreationOrder, LinkCreationOrder};
use hdf5::{Dataset, File, Group};

use super::attrs::{set_scalar_attr, set_str_attr};
use super::layout::{self, append_value, STATE};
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
        Ok(RunWriter {
            path: path.to_path_buf(),
            file,
            x: spec.x.to_vec(),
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
            traj.append(path, row, t, [h_u, h_l], mesh)?;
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
            let x = layout::x_coordinate(&group, &self.x).ctx(path, "cannot create /final/x")?;
            let make = |(name, long_name): (&str, &str)| {
                layout::new_profile(&group, name, &x, long_name)
                    .with_ctx(path, || format!("cannot create /final/{name}"))
            };
            let state = [make(STATE[0])?, make(STATE[1])?];
            self.final_state = Some(FinalState { group, state });
        }
        if let Some(fin) = &self.final_state {
            for ((name, _), (ds, values)) in STATE.iter().zip(fin.state.iter().zip([h_u, h_l])) {
                ds.write(values)
                    .with_ctx(path, || format!("cannot write /final/{name}"))?;
                set_scalar_attr(ds, "t", &t).with_ctx(path, || {
                    format!("cannot write attribute t of /final/{name}")
                })?;
            }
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
        let x = x.read_raw::<f64>().ctx(path, "cannot read /grid/x")?;
        let n = x.len();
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
        let trajectory = Trajectory::open(&file, path)?;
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
        let mut rows = diagnostics
            .iter()
            .map(layout::len)
            .fold(layout::len(&diag_t), usize::min);
        if let Some(tr) = &trajectory {
            rows = rows.min(tr.rows());
        }
        layout::append_history(&file).ctx(path, "cannot write attribute history")?;
        Ok(RunWriter {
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
