//! The `/trajectory` group: the state at every output time, streamed row by row.
//!
//! Layout: coordinates `t` (T, extendable) and `x` (N), arrays `h_u(t, x)`, `h_l(t, x)`.
//!
//! To store another per-time array with its own dimension — e.g. moving-mesh node positions
//! `mesh_x(t, node)` of shape T × (M+1) — the change is local to this file: in
//! [`Trajectory::create`] make its coordinate (a one-dimensional dataset `node` made a
//! dimension scale, as [`layout::x_coordinate`] does for `x`) and the array with
//! `layout::new_rows(&g, "mesh_x", [&t, &node], units, long_name)`; keep it in an
//! `Option<Dataset>` field (opened in [`Trajectory::open`] when the link exists), and write it
//! in [`Trajectory::append`] with `layout::append_row` before `t`. Readers that do not know the
//! array ignore it; netCDF readers see `mesh_x(t, node)`.

use std::path::Path;

use hdf5::{Dataset, File};

use super::layout::{self, append_row, append_value, H_UNITS, STATE};
use super::{H5Context, OutputError};

/// The open datasets of `/trajectory`.
pub(crate) struct Trajectory {
    t: Dataset,
    /// `h_u` and `h_l`, in the order of [`STATE`].
    state: [Dataset; 2],
    /// `mesh_x(t, node)`: node positions of a moving-mesh run.
    mesh: Option<Dataset>,
}

impl Trajectory {
    /// Create `/trajectory` with its coordinates and empty arrays over the cell centres `x`.
    /// With `mesh_nodes`, also the moving mesh's node positions `mesh_x(t, node)`.
    pub(crate) fn create(
        file: &File,
        path: &Path,
        x: &[f64],
        mesh_nodes: Option<usize>,
    ) -> Result<Trajectory, OutputError> {
        let g = file
            .create_group("trajectory")
            .ctx(path, "cannot create /trajectory")?;
        let t = layout::time_coordinate(&g).ctx(path, "cannot create /trajectory/t")?;
        let x = layout::x_coordinate(&g, x).ctx(path, "cannot create /trajectory/x")?;
        let make = |(name, long_name): (&str, &str)| {
            layout::new_rows(&g, name, [&t, &x], H_UNITS, long_name)
                .with_ctx(path, || format!("cannot create /trajectory/{name}"))
        };
        let state = [make(STATE[0])?, make(STATE[1])?];
        let mesh = match mesh_nodes {
            Some(m) => {
                let node =
                    layout::node_coordinate(&g, m).ctx(path, "cannot create /trajectory/node")?;
                Some(
                    layout::new_rows(
                        &g,
                        "mesh_x",
                        [&t, &node],
                        "1",
                        "position of the moving-mesh node",
                    )
                    .ctx(path, "cannot create /trajectory/mesh_x")?,
                )
            }
            None => None,
        };
        Ok(Trajectory { t, state, mesh })
    }

    /// Open an existing `/trajectory` to append to, if the file has one.
    pub(crate) fn open(file: &File, path: &Path) -> Result<Option<Trajectory>, OutputError> {
        if !file.link_exists("trajectory") {
            return Ok(None);
        }
        let open = |name: &str| {
            file.dataset(&format!("trajectory/{name}"))
                .with_ctx(path, || format!("cannot open /trajectory/{name}"))
        };
        let mesh = if file.link_exists("trajectory/mesh_x") {
            Some(open("mesh_x")?)
        } else {
            None
        };
        Ok(Some(Trajectory {
            t: open("t")?,
            state: [open(STATE[0].0)?, open(STATE[1].0)?],
            mesh,
        }))
    }

    /// Number of complete rows (the shortest of the datasets).
    pub(crate) fn rows(&self) -> usize {
        self.state
            .iter()
            .map(layout::len)
            .fold(layout::len(&self.t), usize::min)
    }

    /// Write row `row`: the arrays first, `t` last, so a row cut short by a crash is not
    /// counted as complete.
    pub(crate) fn append(
        &self,
        path: &Path,
        row: usize,
        t: f64,
        state: [&[f64]; 2],
        mesh: Option<&[f64]>,
    ) -> Result<(), OutputError> {
        if let (Some(ds), Some(nodes)) = (&self.mesh, mesh) {
            append_row(ds, row, nodes).with_ctx(path, || {
                format!("cannot append row {row} to /trajectory/mesh_x")
            })?;
        }
        for ((name, _), (ds, values)) in STATE.iter().zip(self.state.iter().zip(state)) {
            append_row(ds, row, values).with_ctx(path, || {
                format!("cannot append row {row} to /trajectory/{name}")
            })?;
        }
        append_value(&self.t, row, t)
            .with_ctx(path, || format!("cannot append row {row} to /trajectory/t"))
    }
}
