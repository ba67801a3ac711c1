//! What a run file looks like: the names, units and CF attributes of its datasets, its global
//! attributes, and the builders of its coordinate (dimension-scale) and data datasets.
//!
//! Every group that holds arrays has its own coordinate variables — a one-dimensional
//! dataset named after its dimension and made that dimension's scale — so a netCDF-4 reader
//! opening one group (`xr.open_dataset(f, engine="h5netcdf", group="trajectory")`) finds
//! `h_u(t, x)` with both coordinates. `x` is therefore stored once per group (`/grid`,
//! `/trajectory`, `/final`, `/checkpoint`); it is N values, small beside the arrays.
//!
//! Units are levee's scales (`T_g`, `L`), not UDUNITS strings, and no CF `standard_name` is
//! given: the quantities are dimensionless and no standard name has these canonical units.

use hdf5::{Dataset, Group};

use super::attrs::{has_attr, read_str_attr, set_str_attr};
use super::dims;

/// Chunk length of the one-dimensional extendable datasets (time, diagnostics).
const SERIES_CHUNK: usize = 256;
/// Deflate level of the trajectory datasets.
const DEFLATE_LEVEL: u8 = 4;
/// The CF version the attributes follow (global attribute `Conventions`).
pub(crate) const CONVENTIONS: &str = "CF-1.8";

pub(crate) const TIME_UNITS: &str = "T_g";
pub(crate) const TIME_LONG_NAME: &str = "dimensionless time";
pub(crate) const X_UNITS: &str = "L (bed thickness)";
pub(crate) const X_LONG_NAME: &str = "cell centre";
pub(crate) const H_UNITS: &str = "L";
pub(crate) const H_U_LONG_NAME: &str = "liquid thickness";
pub(crate) const H_L_LONG_NAME: &str = "granular layer thickness";

/// The two state arrays, as (dataset name, long name).
pub(crate) const STATE: [(&str, &str); 2] = [("h_u", H_U_LONG_NAME), ("h_l", H_L_LONG_NAME)];

/// One line of the global `history` attribute: when, which levee, which command line.
pub(crate) fn history_line() -> String {
    let now = chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true);
    let args: Vec<String> = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    format!(
        "{now} levee {}: {}",
        env!("CARGO_PKG_VERSION"),
        args.join(" ")
    )
}

/// Write the global attributes of a new file: `levee_version`, `created`, `scene`,
/// `status = "running"` and the CF `Conventions`, `title`, `history`.
pub(crate) fn write_global_attrs(root: &Group, scene_toml: &str, title: &str) -> hdf5::Result<()> {
    set_str_attr(root, "levee_version", env!("CARGO_PKG_VERSION"))?;
    let created = chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true);
    set_str_attr(root, "created", &created)?;
    set_str_attr(root, "scene", scene_toml)?;
    set_str_attr(root, "status", "running")?;
    set_str_attr(root, "Conventions", CONVENTIONS)?;
    set_str_attr(root, "title", title)?;
    set_str_attr(root, "history", &history_line())
}

/// Add a line to the global `history` (CF: one line per program that changed the file).
pub(crate) fn append_history(root: &Group) -> hdf5::Result<()> {
    let old = if has_attr(root, "history")? {
        read_str_attr(root, "history")?
    } else {
        String::new()
    };
    let line = history_line();
    let new = if old.is_empty() {
        line
    } else {
        format!("{old}\n{line}")
    };
    set_str_attr(root, "history", &new)
}

/// The `units` and `long_name` attributes every dataset carries.
pub(crate) fn label(ds: &Dataset, units: &str, long_name: &str) -> hdf5::Result<()> {
    set_str_attr(ds, "units", units)?;
    set_str_attr(ds, "long_name", long_name)
}

/// Make `ds` the coordinate variable of the dimension named like it, with CF `axis`.
fn make_coordinate(ds: &Dataset, name: &str, axis: &str) -> hdf5::Result<()> {
    dims::set_scale(ds, name)?;
    set_str_attr(ds, "axis", axis)
}

/// The fixed coordinate `x` (cell centres) of `group`.
pub(crate) fn x_coordinate(group: &Group, x: &[f64]) -> hdf5::Result<Dataset> {
    let ds = group.new_dataset_builder().with_data(x).create("x")?;
    label(&ds, X_UNITS, X_LONG_NAME)?;
    make_coordinate(&ds, "x", "X")?;
    Ok(ds)
}

/// The fixed coordinate `node` (mesh node index `0 … M`) of `group`, for the moving mesh's
/// node positions.
pub(crate) fn node_coordinate(group: &Group, nodes: usize) -> hdf5::Result<Dataset> {
    let index: Vec<f64> = (0..nodes).map(|k| k as f64).collect();
    let ds = group
        .new_dataset_builder()
        .with_data(&index)
        .create("node")?;
    label(&ds, "1", "index of the moving-mesh node")?;
    dims::set_scale(&ds, "node")?;
    Ok(ds)
}

/// A one-dimensional, extendable series of f64, initially empty.
fn extendable(group: &Group, name: &str, units: &str, long_name: &str) -> hdf5::Result<Dataset> {
    let ds = group
        .new_dataset::<f64>()
        .chunk(SERIES_CHUNK)
        .shape(0..)
        .create(name)?;
    label(&ds, units, long_name)?;
    Ok(ds)
}

/// The extendable (netCDF: unlimited) coordinate `t` of `group`, initially empty.
pub(crate) fn time_coordinate(group: &Group) -> hdf5::Result<Dataset> {
    let ds = extendable(group, "t", TIME_UNITS, TIME_LONG_NAME)?;
    make_coordinate(&ds, "t", "T")?;
    Ok(ds)
}

/// An extendable series along the time coordinate `t`, initially empty.
pub(crate) fn new_series(
    group: &Group,
    name: &str,
    t: &Dataset,
    units: &str,
    long_name: &str,
) -> hdf5::Result<Dataset> {
    let ds = extendable(group, name, units, long_name)?;
    dims::attach(&ds, t, 0)?;
    Ok(ds)
}

/// A T × M extendable array along `[t, across]` (M = the length of the coordinate
/// `across`), initially 0 × M, chunked by row and compressed.
pub(crate) fn new_rows(
    group: &Group,
    name: &str,
    [t, across]: [&Dataset; 2],
    units: &str,
    long_name: &str,
) -> hdf5::Result<Dataset> {
    let m = across.size();
    let ds = group
        .new_dataset::<f64>()
        .chunk((1, m))
        .shuffle()
        .deflate(DEFLATE_LEVEL)
        .shape((0.., m))
        .create(name)?;
    label(&ds, units, long_name)?;
    dims::attach_all(&ds, &[t, across])?;
    Ok(ds)
}

/// A fixed-size thickness profile along the coordinate `x` (`/final`, checkpoint slots).
pub(crate) fn new_profile(
    group: &Group,
    name: &str,
    x: &Dataset,
    long_name: &str,
) -> hdf5::Result<Dataset> {
    let ds = group.new_dataset::<f64>().shape(x.size()).create(name)?;
    label(&ds, H_UNITS, long_name)?;
    dims::attach(&ds, x, 0)?;
    Ok(ds)
}

/// Write `value` as row `row` of a series, growing it to `row + 1` rows.
pub(crate) fn append_value(ds: &Dataset, row: usize, value: f64) -> hdf5::Result<()> {
    ds.resize(row + 1)?;
    ds.write_slice(&[value][..], row..row + 1)
}

/// Write `values` as row `row` of a T × M array, growing it to `row + 1` rows.
pub(crate) fn append_row(ds: &Dataset, row: usize, values: &[f64]) -> hdf5::Result<()> {
    let m = ds.shape().get(1).copied().unwrap_or(values.len());
    ds.resize((row + 1, m))?;
    ds.write_slice(values, (row, ..))
}

/// Length of the first dimension of `ds` (rows of a series or array).
pub(crate) fn len(ds: &Dataset) -> usize {
    ds.shape().first().copied().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::writer_tests::{
        shared_files, spec, state, two_diags, write_rows, TempPath, X,
    };
    use crate::output::RunWriter;
    use hdf5::File;

    /// Every array is tied to its coordinates through HDF5 dimension scales (what
    /// netCDF-4 readers see as named dimensions), read back through the H5DS API; the CF global
    /// attributes are there and `history` gains a line when the file is reopened to append.
    #[test]
    fn arrays_carry_dimension_scales_and_cf_attributes() {
        use crate::output::dims::is_attached;
        let _files = shared_files();
        let tmp = TempPath::new("dims");
        let diags = two_diags();
        let mut w = RunWriter::create(&spec(&tmp.0, false, true, &diags)).unwrap();
        write_rows(&mut w, 0..2);
        let (t, h_u, h_l, _) = state(1);
        w.write_final_state(t, &h_u, &h_l).unwrap();
        w.write_checkpoint(t, 0.1, &h_u, &h_l, None, &[]).unwrap();
        w.write_checkpoint(t, 0.1, &h_u, &h_l, None, &[]).unwrap(); // both slots
        drop(w);

        let f = File::open(&tmp.0).unwrap();
        let ds = |name: &str| f.dataset(name).unwrap();
        // (array, [scale of dim 0, scale of dim 1, ...])
        let expected: &[(&str, &[&str])] = &[
            ("trajectory/h_u", &["trajectory/t", "trajectory/x"]),
            ("trajectory/h_l", &["trajectory/t", "trajectory/x"]),
            ("diagnostics/front", &["diagnostics/t"]),
            ("diagnostics/volume", &["diagnostics/t"]),
            ("final/h_u", &["final/x"]),
            ("final/h_l", &["final/x"]),
            ("checkpoint/0/h_u", &["checkpoint/x"]),
            ("checkpoint/1/h_l", &["checkpoint/x"]),
        ];
        for (array, scales) in expected {
            let a = ds(array);
            assert_eq!(a.ndim(), scales.len(), "{array}");
            for (dim, scale) in scales.iter().enumerate() {
                assert!(
                    is_attached(&a, &ds(scale), dim).unwrap(),
                    "{scale} on {array}"
                );
                // ... and only on its own dimension.
                if scales.len() == 2 {
                    assert!(
                        !is_attached(&a, &ds(scale), 1 - dim).unwrap(),
                        "{scale} on {array}"
                    );
                }
            }
            // A scale of another group is not attached (each group stands alone).
            assert!(
                !is_attached(&a, &ds("grid/x"), scales.len() - 1).unwrap(),
                "{array}"
            );
        }
        for (scale, name, axis) in [
            ("grid/x", "x", "X"),
            ("trajectory/x", "x", "X"),
            ("trajectory/t", "t", "T"),
            ("diagnostics/t", "t", "T"),
            ("final/x", "x", "X"),
            ("checkpoint/x", "x", "X"),
        ] {
            let s = ds(scale);
            let class = s
                .attr("CLASS")
                .unwrap()
                .read_scalar::<hdf5::types::FixedAscii<16>>();
            assert_eq!(class.unwrap().as_str(), "DIMENSION_SCALE", "{scale}");
            let n = s
                .attr("NAME")
                .unwrap()
                .read_scalar::<hdf5::types::FixedAscii<16>>();
            assert_eq!(n.unwrap().as_str(), name, "{scale}");
            assert_eq!(read_str_attr(&s, "axis").unwrap(), axis);
        }
        assert_eq!(ds("trajectory/x").read_raw::<f64>().unwrap(), X.to_vec());
        assert_eq!(
            ds("trajectory/t").read_raw::<f64>().unwrap(),
            vec![0.0, 0.5]
        );
        let root = |k: &str| read_str_attr(&f, k).unwrap();
        assert_eq!(root("Conventions"), CONVENTIONS);
        assert_eq!(root("title"), "test run");
        let history = root("history");
        assert_eq!(history.lines().count(), 1);
        assert!(history.contains(&format!("levee {}", env!("CARGO_PKG_VERSION"))));
        drop(f);

        let mut w = RunWriter::open_append(&tmp.0).unwrap();
        write_rows(&mut w, 2..3);
        drop(w);
        let f = File::open(&tmp.0).unwrap();
        assert_eq!(read_str_attr(&f, "history").unwrap().lines().count(), 2);
        assert_eq!(
            f.dataset("trajectory/t")
                .unwrap()
                .read_raw::<f64>()
                .unwrap(),
            vec![0.0, 0.5, 1.0]
        );
    }
}
