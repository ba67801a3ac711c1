//! Reading a run file back (for `levee inspect`, `resume`, `plot` and the tests).

use std::path::Path;

use hdf5::{File, Group, IndexType, IterationOrder};

use super::attrs::{format_attr, has_attr, read_f64_attr, read_str_attr};
use super::{H5Context, OutputError};

/// Everything in a run file except the trajectory (read rows of that with
/// [`RunFile::trajectory_row`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RunFile {
    pub scene_toml: String,
    pub status: String,
    pub levee_version: String,
    pub created: String,
    /// The CF `history` lines (one per command that wrote the file); empty in files written
    /// before levee recorded it.
    pub history: String,
    pub x: Vec<f64>,
    pub dx: f64,
    /// Output times (`/diagnostics/t`).
    pub times: Vec<f64>,
    /// `(name, values)` for each diagnostic, in the order given when the file was made;
    /// each has `times.len()` values.
    pub diagnostics: Vec<(String, Vec<f64>)>,
    /// `(attribute name, formatted value)` for each attribute of `/solver`, in the order
    /// they were first set.
    pub solver: Vec<(String, String)>,
    pub final_t: Option<f64>,
    pub final_h_u: Option<Vec<f64>>,
    pub final_h_l: Option<Vec<f64>>,
    pub has_trajectory: bool,
}

/// Open a run file read-only. File locking is off so that a file still being written
/// by a running `levee` (which holds the HDF5 write lock) can be inspected.
pub(crate) fn open_file(path: &Path) -> Result<File, OutputError> {
    match path.try_exists() {
        Ok(true) => {}
        Ok(false) => {
            return Err(OutputError::NotFound {
                path: path.to_path_buf(),
            })
        }
        Err(cause) => {
            return Err(OutputError::Io {
                path: path.to_path_buf(),
                what: "cannot check whether the file exists".into(),
                cause,
            })
        }
    }
    let mut builder = File::with_options();
    builder.with_fapl(|p| p.file_locking(false));
    builder.open(path).ctx(path, "cannot open as an HDF5 file")
}

/// Names of the members of `group`, in creation order if the group tracks it.
fn members_in_order(group: &Group) -> hdf5::Result<Vec<String>> {
    group
        .member_names_by(IndexType::CreationOrder, IterationOrder::Increasing)
        .or_else(|_| group.member_names_by(IndexType::Name, IterationOrder::Increasing))
}

/// Attribute names of `group`, in creation order if the group tracks it.
fn attrs_in_order(group: &Group) -> hdf5::Result<Vec<String>> {
    match group.attrs(IndexType::CreationOrder, IterationOrder::Increasing) {
        Ok(attrs) => Ok(attrs.into_iter().map(|(name, _)| name).collect()),
        Err(_) => group.attr_names(),
    }
}

fn require(file: &File, path: &Path, name: &str) -> Result<(), OutputError> {
    if file.link_exists(name) {
        Ok(())
    } else {
        Err(OutputError::invalid(
            path,
            format!("not a levee run file: /{name} is missing"),
        ))
    }
}

impl RunFile {
    /// Read a run file (complete, failed, still running or killed).
    ///
    /// If a run was killed in the middle of an append, the series may differ in length
    /// by one; they are cut to the shortest.
    pub fn open(path: &Path) -> Result<RunFile, OutputError> {
        let file = open_file(path)?;
        let root: &Group = &file;
        let str_attr = |name: &str| {
            read_str_attr(root, name)
                .with_ctx(path, || format!("cannot read root attribute {name:?}"))
        };
        let scene_toml = str_attr("scene")?;
        let status = str_attr("status")?;
        let levee_version = str_attr("levee_version")?;
        let created = str_attr("created")?;
        let history = if has_attr(root, "history").unwrap_or(false) {
            str_attr("history")?
        } else {
            String::new()
        };

        require(&file, path, "grid")?;
        let x_ds = file.dataset("grid/x").ctx(path, "cannot open /grid/x")?;
        let x = x_ds.read_raw::<f64>().ctx(path, "cannot read the grid")?;
        let dx = read_f64_attr(&x_ds, "dx").ctx(path, "cannot read attribute dx of the grid")?;

        require(&file, path, "diagnostics")?;
        let diag = file
            .group("diagnostics")
            .ctx(path, "cannot open /diagnostics")?;
        let mut times = diag
            .dataset("t")
            .and_then(|ds| ds.read_raw::<f64>())
            .ctx(path, "cannot read /diagnostics/t")?;
        let mut diagnostics = Vec::new();
        for name in members_in_order(&diag).ctx(path, "cannot list /diagnostics")? {
            if name == "t" {
                continue;
            }
            let values = diag
                .dataset(&name)
                .and_then(|ds| ds.read_raw::<f64>())
                .with_ctx(path, || format!("cannot read /diagnostics/{name}"))?;
            diagnostics.push((name, values));
        }
        let rows = diagnostics
            .iter()
            .map(|(_, v)| v.len())
            .fold(times.len(), usize::min);
        times.truncate(rows);
        for (_, v) in &mut diagnostics {
            v.truncate(rows);
        }

        let mut solver = Vec::new();
        if file.link_exists("solver") {
            let g = file.group("solver").ctx(path, "cannot open /solver")?;
            for name in attrs_in_order(&g).ctx(path, "cannot list attributes of /solver")? {
                let value = g
                    .attr(&name)
                    .and_then(|a| format_attr(&a))
                    .with_ctx(path, || {
                        format!("cannot read attribute {name:?} of /solver")
                    })?;
                solver.push((name, value));
            }
        }

        let (mut final_t, mut final_h_u, mut final_h_l) = (None, None, None);
        if file.link_exists("final") {
            let g = file.group("final").ctx(path, "cannot open /final")?;
            let h_u = g.dataset("h_u").ctx(path, "cannot open /final/h_u")?;
            let t = if has_attr(&h_u, "t").ctx(path, "cannot read /final/h_u")? {
                read_f64_attr(&h_u, "t")
            } else {
                read_f64_attr(&g, "t")
            }
            .ctx(path, "cannot read attribute t of /final/h_u")?;
            final_t = Some(t);
            final_h_u = Some(h_u.read_raw::<f64>().ctx(path, "cannot read /final/h_u")?);
            final_h_l = Some(
                g.dataset("h_l")
                    .and_then(|ds| ds.read_raw::<f64>())
                    .ctx(path, "cannot read /final/h_l")?,
            );
        }

        Ok(RunFile {
            scene_toml,
            status,
            levee_version,
            created,
            history,
            x,
            dx,
            times,
            diagnostics,
            solver,
            final_t,
            final_h_u,
            final_h_l,
            has_trajectory: file.link_exists("trajectory"),
        })
    }

    /// Row `i` of the trajectory: `(t, h_u, h_l)`.
    pub fn trajectory_row(path: &Path, i: usize) -> Result<(f64, Vec<f64>, Vec<f64>), OutputError> {
        let file = open_file(path)?;
        if !file.link_exists("trajectory") {
            return Err(OutputError::invalid(
                path,
                "the file has no trajectory (the run was made with trajectory output off)",
            ));
        }
        let t = file
            .dataset("trajectory/t")
            .ctx(path, "cannot open /trajectory/t")?;
        let h_u = file
            .dataset("trajectory/h_u")
            .ctx(path, "cannot open /trajectory/h_u")?;
        let h_l = file
            .dataset("trajectory/h_l")
            .ctx(path, "cannot open /trajectory/h_l")?;
        let rows_of = |ds: &hdf5::Dataset| ds.shape().first().copied().unwrap_or(0);
        let rows = rows_of(&t).min(rows_of(&h_u)).min(rows_of(&h_l));
        if i >= rows {
            return Err(OutputError::invalid(
                path,
                format!("trajectory row {i} does not exist: the file has {rows} rows"),
            ));
        }
        let t_i = t
            .read_slice_1d::<f64, _>(i..i + 1)
            .ctx(path, "cannot read /trajectory/t")?
            .to_vec();
        let h_u_i = h_u
            .read_slice_1d::<f64, _>((i, ..))
            .with_ctx(path, || format!("cannot read row {i} of /trajectory/h_u"))?
            .to_vec();
        let h_l_i = h_l
            .read_slice_1d::<f64, _>((i, ..))
            .with_ctx(path, || format!("cannot read row {i} of /trajectory/h_l"))?
            .to_vec();
        let t_i = t_i.first().copied().ok_or_else(|| {
            OutputError::invalid(path, format!("row {i} of /trajectory/t is empty"))
        })?;
        Ok((t_i, h_u_i, h_l_i))
    }
}

/// The latest complete checkpoint of a run file (see [`super::RunWriter::write_checkpoint`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckpointRecord {
    pub t: f64,
    pub h: f64,
    pub h_u: Vec<f64>,
    pub h_l: Vec<f64>,
    /// The solver's own state vector (the moving mesh's), if the run stored one.
    pub model_state: Option<Vec<f64>>,
    /// Every other attribute of the slot (statistics so far, ...).
    pub attrs: Vec<(String, f64)>,
}

impl CheckpointRecord {
    /// An attribute by name.
    pub fn attr(&self, name: &str) -> Option<f64> {
        self.attrs.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    /// The latest checkpoint of a run file, `None` if it has none.
    pub fn read(path: &Path) -> Result<Option<CheckpointRecord>, OutputError> {
        let file = open_file(path)?;
        if !file.link_exists("checkpoint") {
            return Ok(None);
        }
        let group = file
            .group("checkpoint")
            .ctx(path, "cannot open /checkpoint")?;
        if !has_attr(&group, "latest").ctx(path, "cannot read /checkpoint")? {
            return Ok(None);
        }
        let slot = group
            .attr("latest")
            .and_then(|a| a.read_scalar::<u64>())
            .ctx(path, "cannot read attribute latest of /checkpoint")?;
        let g = group
            .group(&slot.to_string())
            .with_ctx(path, || format!("cannot open /checkpoint/{slot}"))?;
        let read = |name: &str| {
            g.dataset(name)
                .and_then(|ds| ds.read_raw::<f64>())
                .with_ctx(path, || format!("cannot read /checkpoint/{slot}/{name}"))
        };
        let (h_u, h_l) = (read("h_u")?, read("h_l")?);
        let model_state = if g.link_exists(super::checkpoint_slots::MODEL_STATE) {
            Some(read(super::checkpoint_slots::MODEL_STATE)?)
        } else {
            None
        };
        let mut attrs = Vec::new();
        for name in g
            .attr_names()
            .with_ctx(path, || format!("cannot list /checkpoint/{slot}"))?
        {
            let v = read_f64_attr(&g, &name).with_ctx(path, || {
                format!("cannot read attribute {name} of /checkpoint/{slot}")
            })?;
            attrs.push((name, v));
        }
        let get = |name: &str| attrs.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
        let (Some(t), Some(h)) = (get("t"), get("h")) else {
            return Err(OutputError::invalid(
                path,
                format!("/checkpoint/{slot} lacks its t or h attribute"),
            ));
        };
        attrs.retain(|(n, _)| n != "t" && n != "h");
        Ok(Some(CheckpointRecord {
            t,
            h,
            h_u,
            h_l,
            model_state,
            attrs,
        }))
    }
}
