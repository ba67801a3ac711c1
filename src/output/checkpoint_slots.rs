//! The `/checkpoint` group: the full state for `levee resume`, in two slots written in turn.
//!
//! `/checkpoint/0` and `/checkpoint/1` each hold `h_u(x)`, `h_l(x)` (over the coordinate
//! `/checkpoint/x`) and scalar f64 attributes `t`, `h` (next step size) and the statistics
//! so far; the attribute `latest` of `/checkpoint` names the slot last written completely, so
//! a crash while one slot is written leaves the other intact. A run whose solver state is not
//! the uniform grid's (the moving mesh) also stores that state, `model_state`, from which a
//! resume restarts exactly.

use std::path::Path;

use hdf5::{Dataset, File, Group};

use super::attrs::{has_attr, set_scalar_attr};
use super::layout::{self, STATE};
use super::{H5Context, OutputError};

/// `/checkpoint` and its coordinate `x`, created on first use (and `x` added to a file
/// written before levee stored coordinates).
fn checkpoint_group(file: &File, path: &Path, x: &[f64]) -> Result<(Group, Dataset), OutputError> {
    let group = if file.link_exists("checkpoint") {
        file.group("checkpoint")
    } else {
        file.create_group("checkpoint")
    }
    .ctx(path, "cannot create /checkpoint")?;
    let xs = if group.link_exists("x") {
        group.dataset("x")
    } else {
        layout::x_coordinate(&group, x)
    }
    .ctx(path, "cannot create /checkpoint/x")?;
    Ok((group, xs))
}

/// The slot to write next: the one `latest` does not name.
fn next_slot(group: &Group) -> u64 {
    let latest = if has_attr(group, "latest").unwrap_or(false) {
        group
            .attr("latest")
            .and_then(|a| a.read_scalar::<u64>())
            .ok()
    } else {
        None
    };
    match latest {
        Some(0) => 1,
        _ => 0,
    }
}

/// What one checkpoint slot holds.
pub(crate) struct Slot<'a> {
    /// Time of the state.
    pub t: f64,
    /// Next step size.
    pub h: f64,
    /// `[h_u, h_l]` on the output grid, each as long as `x`.
    pub state: [&'a [f64]; 2],
    /// The solver's own state vector, where it is not the output grid's.
    pub model_state: Option<&'a [f64]>,
    /// Scalar attributes (statistics so far, ...).
    pub attrs: &'a [(&'a str, f64)],
}

/// Write a slot into the next slot of `/checkpoint`, then flush and point `latest` at it.
pub(crate) fn write(
    file: &File,
    path: &Path,
    x: &[f64],
    slot_data: Slot<'_>,
) -> Result<(), OutputError> {
    let Slot {
        t,
        h,
        state,
        model_state,
        attrs,
    } = slot_data;
    let (group, xs) = checkpoint_group(file, path, x)?;
    let slot = next_slot(&group);
    let name = slot.to_string();
    let g = if group.link_exists(&name) {
        group.group(&name)
    } else {
        group.create_group(&name)
    }
    .with_ctx(path, || format!("cannot create /checkpoint/{name}"))?;
    for ((ds_name, long_name), values) in STATE.into_iter().zip(state) {
        let ds = if g.link_exists(ds_name) {
            g.dataset(ds_name)
        } else {
            layout::new_profile(&g, ds_name, &xs, long_name)
        }
        .with_ctx(path, || {
            format!("cannot create /checkpoint/{name}/{ds_name}")
        })?;
        ds.write(values).with_ctx(path, || {
            format!("cannot write /checkpoint/{name}/{ds_name}")
        })?;
    }
    if let Some(y) = model_state {
        write_model_state(&g, y).with_ctx(path, || {
            format!("cannot write /checkpoint/{name}/{MODEL_STATE}")
        })?;
    }
    for (key, value) in [("t", t), ("h", h)].iter().chain(attrs.iter()) {
        set_scalar_attr(&g, key, value).with_ctx(path, || {
            format!("cannot write attribute {key:?} of /checkpoint/{name}")
        })?;
    }
    file.flush().ctx(path, "cannot flush output file")?;
    set_scalar_attr(&group, "latest", &slot)
        .ctx(path, "cannot write attribute latest of /checkpoint")?;
    set_scalar_attr(&group, "t", &t).ctx(path, "cannot write attribute t of /checkpoint")?;
    file.flush().ctx(path, "cannot flush output file")
}

/// Name of the solver's own state vector in a checkpoint slot.
pub(crate) const MODEL_STATE: &str = "model_state";

/// The solver's state vector into a slot (created on first use; its length is fixed by the
/// run).
fn write_model_state(g: &Group, y: &[f64]) -> hdf5::Result<()> {
    let ds = if g.link_exists(MODEL_STATE) {
        g.dataset(MODEL_STATE)?
    } else {
        let ds = g.new_dataset::<f64>().shape(y.len()).create(MODEL_STATE)?;
        layout::label(
            &ds,
            "1",
            "the solver's state vector (moving mesh: q_u, q_l and right node per cell)",
        )?;
        ds
    };
    if ds.size() != y.len() {
        return Err(hdf5::Error::from(format!(
            "{MODEL_STATE} holds {} values, the state has {}",
            ds.size(),
            y.len()
        )));
    }
    ds.write(y)
}
