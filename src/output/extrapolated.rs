//! A run's own error bar in its file: the group `/diagnostics_extrapolated` (written after the
//! run, from the same scene on N / 2 and N / 4 cells) and the root attribute `error_estimate`
//! saying where the estimate stands.
//!
//! | path | dims | contents |
//! | --- | --- | --- |
//! | `/diagnostics_extrapolated/t` | (t) | the run's output times (`/diagnostics/t`) |
//! | `…/<name>` | (t) | Richardson extrapolation of `/diagnostics/<name>`; NaN where the three grids are not in the asymptotic range |
//! | `…/<name>_order` | (t) | observed order (NaN likewise) |
//! | `…/<name>_gci` | (t) | grid convergence index: the error bar of the extrapolated value (NaN likewise) |
//! | `…/<name>_half`, `…/<name>_quarter` | (t) | the diagnostic on N / 2 and N / 4 cells |
//!
//! The group's attributes `cells` (N, N / 2, N / 4) and `dx` (the three nominal spacings) say
//! which grids; `t` is the group's own coordinate (netCDF-4: every group stands alone). It is
//! written in one go, replacing an older one, so it is either whole or absent.

use std::path::Path;

use hdf5::{File, Group};

use super::attrs::{has_attr, read_str_attr, set_str_attr};
use super::layout::{append_history, new_series, time_coordinate};
use super::{DiagnosticSpec, H5Context, OutputError};

/// Name of the group.
pub const GROUP: &str = "diagnostics_extrapolated";
/// Root attribute: the state of the error estimate, one sentence.
pub const STATUS_ATTR: &str = "error_estimate";

/// One diagnostic's series in the group, each as long as `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtrapolatedSeries {
    pub spec: DiagnosticSpec,
    pub value: Vec<f64>,
    pub order: Vec<f64>,
    pub gci: Vec<f64>,
    /// The diagnostic on N / 2 and N / 4 cells.
    pub coarse: [Vec<f64>; 2],
}

/// The whole group.
#[derive(Debug, Clone, PartialEq)]
pub struct Extrapolated {
    pub t: Vec<f64>,
    /// N, N / 2, N / 4.
    pub cells: [u64; 3],
    /// Their nominal spacings.
    pub dx: [f64; 3],
    pub series: Vec<ExtrapolatedSeries>,
}

impl Extrapolated {
    /// A series by diagnostic name.
    pub fn get(&self, name: &str) -> Option<&ExtrapolatedSeries> {
        self.series.iter().find(|s| s.spec.name == name)
    }
}

fn open_rw(path: &Path) -> Result<File, OutputError> {
    File::open_rw(path).ctx(path, "cannot open for writing")
}

/// Set the root attribute [`STATUS_ATTR`] of a closed run file.
pub fn set_estimate_status(path: &Path, text: &str) -> Result<(), OutputError> {
    let file = open_rw(path)?;
    set_str_attr(&file, STATUS_ATTR, text).ctx(path, "cannot write attribute error_estimate")
}

/// Write (or replace) the group in a closed run file, with the status text `status`.
pub fn write_extrapolated(path: &Path, e: &Extrapolated, status: &str) -> Result<(), OutputError> {
    let file = open_rw(path)?;
    if file.link_exists(GROUP) {
        file.unlink(GROUP)
            .ctx(path, "cannot replace /diagnostics_extrapolated")?;
    }
    write_group(&file, e).ctx(path, "cannot write /diagnostics_extrapolated")?;
    set_str_attr(&file, STATUS_ATTR, status).ctx(path, "cannot write attribute error_estimate")?;
    append_history(&file).ctx(path, "cannot write attribute history")?;
    file.flush().ctx(path, "cannot flush")
}

fn write_group(file: &File, e: &Extrapolated) -> hdf5::Result<()> {
    let g = file.create_group(GROUP)?;
    g.new_attr::<u64>()
        .shape(3)
        .create("cells")?
        .write(&e.cells)?;
    g.new_attr::<f64>().shape(3).create("dx")?.write(&e.dx)?;
    set_str_attr(
        &g,
        "comment",
        "Richardson extrapolation of each diagnostic from the run (N cells) and the same scene \
         on N/2 and N/4 cells (analysis::richardson, observed orders in [0.5, 3] only); NaN \
         where the three grids are not in the asymptotic range",
    )?;
    let t = time_coordinate(&g)?;
    write_all(&t, &e.t)?;
    for s in &e.series {
        let (name, units, long) = (&s.spec.name, &s.spec.units, &s.spec.long_name);
        let columns: [(String, &str, String, &[f64]); 5] = [
            (
                name.clone(),
                units,
                format!("Richardson extrapolation of: {long}"),
                &s.value,
            ),
            (
                format!("{name}_order"),
                "1",
                format!("observed order of convergence of {name}"),
                &s.order,
            ),
            (
                format!("{name}_gci"),
                units,
                format!("grid convergence index (error bar) of the extrapolated {name}"),
                &s.gci,
            ),
            (
                format!("{name}_half"),
                units,
                format!("{long}, on N/2 cells"),
                &s.coarse[0],
            ),
            (
                format!("{name}_quarter"),
                units,
                format!("{long}, on N/4 cells"),
                &s.coarse[1],
            ),
        ];
        for (n, u, l, v) in columns {
            let ds = new_series(&g, &n, &t, u, &l)?;
            write_all(&ds, v)?;
        }
    }
    Ok(())
}

fn write_all(ds: &hdf5::Dataset, v: &[f64]) -> hdf5::Result<()> {
    ds.resize(v.len())?;
    ds.write(v)
}

/// The root attribute [`STATUS_ATTR`] and the group of a run file, if present.
pub fn read_extrapolated(
    path: &Path,
) -> Result<(Option<String>, Option<Extrapolated>), OutputError> {
    let file = super::inspect::open_file(path)?;
    let status = if has_attr(&file, STATUS_ATTR).ctx(path, "cannot read the root attributes")? {
        Some(read_str_attr(&file, STATUS_ATTR).ctx(path, "cannot read attribute error_estimate")?)
    } else {
        None
    };
    if !file.link_exists(GROUP) {
        return Ok((status, None));
    }
    let g = file
        .group(GROUP)
        .ctx(path, "cannot open /diagnostics_extrapolated")?;
    read_group(&g, path).map(|e| (status, Some(e)))
}

fn read_group(g: &Group, path: &Path) -> Result<Extrapolated, OutputError> {
    let read = |name: &str| {
        g.dataset(name)
            .and_then(|ds| ds.read_raw::<f64>())
            .with_ctx(path, || format!("cannot read /{GROUP}/{name}"))
    };
    let cells = g.attr("cells").and_then(|a| a.read_raw::<u64>()).ctx(
        path,
        "cannot read attribute cells of /diagnostics_extrapolated",
    )?;
    let dx = g.attr("dx").and_then(|a| a.read_raw::<f64>()).ctx(
        path,
        "cannot read attribute dx of /diagnostics_extrapolated",
    )?;
    let (Ok(cells), Ok(dx)) = (<[u64; 3]>::try_from(cells), <[f64; 3]>::try_from(dx)) else {
        return Err(OutputError::invalid(
            path,
            "/diagnostics_extrapolated: cells and dx must have three values",
        ));
    };
    let t = read("t")?;
    let names = g
        .member_names()
        .ctx(path, "cannot list /diagnostics_extrapolated")?;
    let mut series = Vec::new();
    // the diagnostics in /diagnostics order: those with an `_order` companion
    let order: Vec<String> = crate::output::RunFile::open(path)?
        .diagnostics
        .into_iter()
        .map(|(n, _)| n)
        .filter(|n| names.contains(&format!("{n}_order")))
        .collect();
    for name in order {
        let ds = g
            .dataset(&name)
            .with_ctx(path, || format!("cannot open /{GROUP}/{name}"))?;
        let attr = |a: &str| read_str_attr(&ds, a).unwrap_or_default();
        series.push(ExtrapolatedSeries {
            spec: DiagnosticSpec {
                name: name.clone(),
                units: attr("units"),
                long_name: attr("long_name"),
            },
            value: read(&name)?,
            order: read(&format!("{name}_order"))?,
            gci: read(&format!("{name}_gci"))?,
            coarse: [
                read(&format!("{name}_half"))?,
                read(&format!("{name}_quarter"))?,
            ],
        });
    }
    Ok(Extrapolated {
        t,
        cells,
        dx,
        series,
    })
}
