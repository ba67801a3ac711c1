//! The `levee inspect` report: a run file rendered for humans.

use std::fmt::Write as _;

use crate::output::{Extrapolated, Holder, RunFile};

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

/// Whether a process owns the run file now ([`crate::output::lock::holder`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ownership {
    /// Nobody holds its lock.
    Free,
    /// This process holds it.
    Held(Holder),
}

/// A human-readable account of a run file, with who writes it now: a file whose status is
/// still `running` is being written, or was left by a run that was killed, and the lock tells
/// which.
pub fn inspect_report_owned(run: &RunFile, owner: &Ownership) -> String {
    let mut out = String::new();
    // Writing into a String cannot fail.
    let _ = write_report(&mut out, run, owner);
    out
}

fn write_report(out: &mut String, run: &RunFile, owner: &Ownership) -> std::fmt::Result {
    let status_note = match (run.status == "running", owner) {
        (_, Ownership::Held(h)) => format!(" (being written by {h})"),
        (true, Ownership::Free) => " (no process is writing it: the run was killed before it \
                                    could record an outcome; `levee resume` continues it)"
            .to_string(),
        (false, _) => String::new(),
    };
    writeln!(out, "status:        {}{status_note}", run.status)?;
    writeln!(out, "levee version: {}", run.levee_version)?;
    writeln!(out, "created:       {}", run.created)?;
    for (i, line) in run.history.lines().enumerate() {
        let head = if i == 0 { "history:" } else { "" };
        writeln!(out, "{head:<15}{line}")?;
    }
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
    if let Some(line) = mesh_line(&run.scene_toml) {
        writeln!(out, "mesh:          {line}")?;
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

/// The run's own error bar (`output.error_estimate`): its state and, if written, every
/// diagnostic's extrapolation at the last output time and the trapped fraction's and inside
/// crests' over time; empty for a file that did not ask for one.
pub fn extrapolated_report(status: Option<&str>, group: Option<&Extrapolated>) -> String {
    let mut out = String::new();
    let _ = write_extrapolated(&mut out, status, group);
    out
}

fn estimate_cell(v: f64, gci: f64, order: f64) -> String {
    if v.is_finite() {
        format!("{v:.6e} ± {gci:.1e} (order {order:.2})")
    } else {
        "not in the asymptotic range".into()
    }
}

fn write_extrapolated(
    out: &mut String,
    status: Option<&str>,
    group: Option<&Extrapolated>,
) -> std::fmt::Result {
    if status.is_none() && group.is_none() {
        return Ok(());
    }
    writeln!(out)?;
    writeln!(
        out,
        "error estimate: {}",
        status.unwrap_or("(no status recorded)")
    )?;
    let Some(e) = group else {
        return Ok(());
    };
    let [n, n2, n4] = e.cells;
    let Some(&t_last) = e.t.last() else {
        return writeln!(out, "    /diagnostics_extrapolated holds no output times");
    };
    writeln!(
        out,
        "extrapolated diagnostics (Richardson from N = {n}, {n2}, {n4}; ± the GCI) at t = {t_last}:"
    )?;
    let width = e
        .series
        .iter()
        .map(|s| s.spec.name.len())
        .max()
        .unwrap_or(0);
    for s in &e.series {
        let last = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
        writeln!(
            out,
            "    {:<width$}  {}  [N/4 {}, N/2 {}]",
            s.spec.name,
            estimate_cell(last(&s.value), last(&s.gci), last(&s.order)),
            fmt_num(last(&s.coarse[1])),
            fmt_num(last(&s.coarse[0]))
        )?;
    }
    let shown: Vec<_> = ["trapped_fraction", "inside_crests"]
        .iter()
        .filter_map(|n| e.get(n))
        .collect();
    if shown.is_empty() {
        return Ok(());
    }
    writeln!(out, "extrapolated over time:")?;
    let mut head = format!("    {:>13}", "t");
    for s in &shown {
        let _ = write!(head, "  {:>40}", s.spec.name);
    }
    writeln!(out, "{head}")?;
    let rows = e.t.len();
    let row = |out: &mut String, i: usize| -> std::fmt::Result {
        let mut line = format!("    {:>13}", fmt_num(e.t[i]));
        for s in &shown {
            let _ = write!(
                line,
                "  {:>40}",
                estimate_cell(s.value[i], s.gci[i], s.order[i])
            );
        }
        writeln!(out, "{line}")
    };
    if rows > MAX_FULL_ROWS {
        for i in 0..EDGE_ROWS {
            row(out, i)?;
        }
        writeln!(out, "    ... {} rows skipped ...", rows - 2 * EDGE_ROWS)?;
        for i in rows - EDGE_ROWS..rows {
            row(out, i)?;
        }
    } else {
        for i in 0..rows {
            row(out, i)?;
        }
    }
    Ok(())
}

/// Which mesh the file's scene was solved on (`domain.mesh` resolved, "auto" included); `None`
/// if the scene does not parse (a file from another version).
fn mesh_line(scene_toml: &str) -> Option<String> {
    use crate::scene::{MeshKind, Scene};
    let scene = Scene::from_toml_str(scene_toml, &[]).ok()?;
    Some(match scene.mesh() {
        MeshKind::Moving => "moving (nodes follow the liquid fronts; the outputs are its \
                             conservative remap onto the grid above, the nodes in \
                             /trajectory/mesh_x when the trajectory is stored)"
            .into(),
        _ => "uniform".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::writer_tests::{
        shared_files, spec, state, two_diags, write_rows, TempPath, SCENE,
    };
    use crate::output::{OutputError, RunWriter};

    /// The first `history` line as the writer stored it.
    fn run_history(path: &std::path::Path) -> String {
        let run = RunFile::open(path).unwrap();
        assert!(run.history.contains(" levee "), "{:?}", run.history);
        run.history.lines().next().unwrap().to_string()
    }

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
        let report = inspect_report_owned(&RunFile::open(&tmp.0).unwrap(), &Ownership::Free);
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
            &format!("history:       {}", run_history(&tmp.0)),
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
        let report = inspect_report_owned(&run, &Ownership::Free);
        assert!(report.contains("10 rows skipped"), "{report}");
        assert!(report.contains("no process is writing it"), "{report}");
        let held = inspect_report_owned(&run, &Ownership::Held(Holder::Unrecorded));
        assert!(held.contains("(being written by another process"), "{held}");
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
    fn report_names_the_mesh_the_scene_was_solved_on() {
        let moving = super::mesh_line("").unwrap(); // the default scene: "auto", planar, BDF
        assert!(moving.starts_with("moving"), "{moving}");
        for text in [
            "[domain]\nmesh = \"uniform\"",
            "[solver]\nmethod = \"rk4\"",
            "[domain]\ngeometry = \"axisymmetric\"\nhalf_width = 10.0",
        ] {
            assert_eq!(super::mesh_line(text).as_deref(), Some("uniform"), "{text}");
        }
        assert_eq!(super::mesh_line("not = [toml"), None);
    }

    #[test]
    fn report_empty_run() {
        let _files = shared_files();
        let tmp = TempPath::new("report-empty");
        RunWriter::create(&spec(&tmp.0, false, false, &[])).unwrap();
        let report = inspect_report_owned(&RunFile::open(&tmp.0).unwrap(), &Ownership::Free);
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
