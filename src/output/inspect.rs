//! Reading a run file back, and the `levee inspect` report.

use std::fmt::Write as _;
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
fn open_file(path: &Path) -> Result<File, OutputError> {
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

        require(&file, path, "grid")?;
        let x_ds = file.dataset("grid/x").ctx(path, "cannot open /grid/x")?;
        let x = x_ds.read_raw::<f64>().ctx(path, "cannot read /grid/x")?;
        let dx = read_f64_attr(&x_ds, "dx").ctx(path, "cannot read attribute dx of /grid/x")?;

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
            attrs,
        }))
    }
}

/// Rows of the diagnostics table shown in full up to this many.
const MAX_FULL_ROWS: usize = 25;
/// Rows shown at each end of a longer table.
const EDGE_ROWS: usize = 10;

fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:.6e}")
    }
}

fn range(values: &[f64]) -> Option<(f64, f64)> {
    let first = *values.first()?;
    Some(
        values
            .iter()
            .fold((first, first), |(lo, hi), &v| (lo.min(v), hi.max(v))),
    )
}

/// A human-readable account of a run file.
pub fn inspect_report(run: &RunFile) -> String {
    let mut out = String::new();
    // Writing into a String cannot fail.
    let _ = write_report(&mut out, run);
    out
}

fn write_report(out: &mut String, run: &RunFile) -> std::fmt::Result {
    let status_note = if run.status == "running" {
        " (the run is still going, or was killed before it could record an outcome)"
    } else {
        ""
    };
    writeln!(out, "status:        {}{status_note}", run.status)?;
    writeln!(out, "levee version: {}", run.levee_version)?;
    writeln!(out, "created:       {}", run.created)?;
    match range(&run.x) {
        Some((lo, hi)) => writeln!(
            out,
            "grid:          N = {} cells, dx = {}, x from {} to {}",
            run.x.len(),
            run.dx,
            lo,
            hi
        )?,
        None => writeln!(out, "grid:          N = 0 cells, dx = {}", run.dx)?,
    }
    match (run.times.first(), run.times.last()) {
        (Some(first), Some(last)) => writeln!(
            out,
            "output times:  {}, t from {} to {}",
            run.times.len(),
            first,
            last
        )?,
        _ => writeln!(out, "output times:  0")?,
    }
    writeln!(
        out,
        "trajectory:    {}",
        if run.has_trajectory {
            "stored (h_u, h_l at every output time)"
        } else {
            "not stored"
        }
    )?;
    match run.final_t {
        Some(t) => writeln!(out, "final state:   t = {t}")?,
        None => writeln!(out, "final state:   none")?,
    }

    writeln!(out)?;
    writeln!(out, "scene:")?;
    for line in run.scene_toml.lines() {
        writeln!(out, "    {line}")?;
    }

    writeln!(out)?;
    write_table(out, run)?;

    writeln!(out)?;
    if run.solver.is_empty() {
        writeln!(out, "solver: no statistics recorded")?;
    } else {
        writeln!(out, "solver:")?;
        let width = run.solver.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
        for (key, value) in &run.solver {
            writeln!(out, "    {key:<width$}  {value}")?;
        }
    }
    Ok(())
}

fn write_table(out: &mut String, run: &RunFile) -> std::fmt::Result {
    let rows = run.times.len();
    if rows == 0 {
        return writeln!(out, "diagnostics: no output times recorded");
    }
    writeln!(out, "diagnostics:")?;
    let mut headers = vec!["t".to_string()];
    headers.extend(run.diagnostics.iter().map(|(name, _)| name.clone()));
    let mut columns = vec![run.times.as_slice()];
    columns.extend(run.diagnostics.iter().map(|(_, v)| v.as_slice()));
    let widths: Vec<usize> = headers.iter().map(|h| h.len().max(13)).collect();
    let index_width = rows.to_string().len().max(1);

    let mut line = format!("    {:>index_width$}", "#");
    for (h, w) in headers.iter().zip(&widths) {
        let _ = write!(line, "  {h:>w$}");
    }
    writeln!(out, "{line}")?;

    let write_row = |out: &mut String, i: usize| -> std::fmt::Result {
        let mut line = format!("    {i:>index_width$}");
        for (col, w) in columns.iter().zip(&widths) {
            let cell = col.get(i).map_or_else(|| "-".to_string(), |&v| fmt_num(v));
            let _ = write!(line, "  {cell:>w$}");
        }
        writeln!(out, "{line}")
    };
    if rows > MAX_FULL_ROWS {
        for i in 0..EDGE_ROWS {
            write_row(out, i)?;
        }
        writeln!(out, "    ... {} rows skipped ...", rows - 2 * EDGE_ROWS)?;
        for i in rows - EDGE_ROWS..rows {
            write_row(out, i)?;
        }
    } else {
        for i in 0..rows {
            write_row(out, i)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::hdf5_writer::tests::{
        shared_files, spec, state, two_diags, write_rows, TempPath, SCENE,
    };
    use crate::output::RunWriter;

    #[test]
    fn report_short_run() {
        let _files = shared_files();
        let tmp = TempPath::new("report-short");
        let diags = two_diags();
        let mut w = RunWriter::create(&spec(&tmp.0, false, true, &diags)).unwrap();
        write_rows(&mut w, 0..3);
        w.set_solver_attr_u64("steps", 42).unwrap();
        w.set_solver_attr_f64("wall_time_s", 0.5).unwrap();
        w.set_status("complete").unwrap();
        drop(w);
        let report = inspect_report(&RunFile::open(&tmp.0).unwrap());
        for needle in [
            "status:        complete\n",
            "N = 4 cells, dx = 0.5",
            "output times:  3, t from 0 to 1\n",
            "front",
            "volume",
            "1.500000e0",
            "steps",
            "42",
            "wall_time_s",
            "volume = 1.5",
            env!("CARGO_PKG_VERSION"),
        ] {
            assert!(report.contains(needle), "{needle:?} not in\n{report}");
        }
        assert!(!report.contains("skipped"));
        assert!(SCENE.lines().all(|l| report.contains(l)));
    }

    #[test]
    fn report_long_run_skips_middle_rows() {
        let _files = shared_files();
        let tmp = TempPath::new("report-long");
        let diags = two_diags();
        let mut w = RunWriter::create(&spec(&tmp.0, false, false, &diags)).unwrap();
        write_rows(&mut w, 0..30);
        drop(w);
        let run = RunFile::open(&tmp.0).unwrap();
        let report = inspect_report(&run);
        assert!(report.contains("10 rows skipped"), "{report}");
        assert!(report.contains("still going, or was killed"), "{report}");
        assert!(
            report.contains("solver: no statistics recorded"),
            "{report}"
        );
        let table_rows = report
            .lines()
            .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .count();
        assert_eq!(table_rows, 20, "{report}");
        let indices: Vec<usize> = report
            .lines()
            .filter_map(|l| l.split_whitespace().next()?.parse().ok())
            .collect();
        let expected: Vec<usize> = (0..10).chain(20..30).collect();
        assert_eq!(indices, expected, "{report}");
        assert!(report.contains(&fmt_num(state(29).0)));
    }

    #[test]
    fn report_empty_run() {
        let _files = shared_files();
        let tmp = TempPath::new("report-empty");
        RunWriter::create(&spec(&tmp.0, false, false, &[])).unwrap();
        let report = inspect_report(&RunFile::open(&tmp.0).unwrap());
        assert!(report.contains("output times:  0"), "{report}");
        assert!(report.contains("no output times recorded"), "{report}");
    }

    #[test]
    fn open_errors_name_the_file() {
        let _files = shared_files();
        let tmp = TempPath::new("open-missing");
        let err = RunFile::open(&tmp.0).unwrap_err();
        assert!(matches!(err, OutputError::NotFound { .. }), "{err:?}");
        assert!(err.to_string().contains(&tmp.0.display().to_string()));

        std::fs::write(&tmp.0, "this is not an HDF5 file").unwrap();
        let err = RunFile::open(&tmp.0).unwrap_err();
        assert!(matches!(err, OutputError::Hdf5 { .. }), "{err:?}");
        assert!(err.to_string().contains(&tmp.0.display().to_string()));
    }
}
