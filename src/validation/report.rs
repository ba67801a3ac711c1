//! Results of the cases as data, and the report: `REPORT.md`, one CSV per table, PNG plots.

use super::cases::{Bound, Case};
use crate::plot::{render, Plot};
use std::fmt::Write as _;
use std::path::Path;

/// A table cell.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Val {
    S(String),
    F(f64),
    I(u64),
}

impl Val {
    fn md(&self) -> String {
        match self {
            Val::S(s) => s.clone(),
            Val::I(i) => i.to_string(),
            Val::F(x) => fmt_num(*x),
        }
    }
    fn csv(&self) -> String {
        match self {
            Val::S(s) if s.contains(',') || s.contains('"') => {
                format!("\"{}\"", s.replace('"', "\"\""))
            }
            Val::S(s) => s.clone(),
            Val::I(i) => i.to_string(),
            Val::F(x) => format!("{x:e}"),
        }
    }
}

/// Four significant digits, scientific when small or large.
pub fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e-2 && x.abs() < 1e5 {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// A named table (also written as `<name>.csv`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Table {
    pub name: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<Val>>,
}

impl Table {
    pub fn new(name: &str, header: &[&str]) -> Self {
        Table {
            name: name.into(),
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: vec![],
        }
    }
    pub fn row(&mut self, r: Vec<Val>) {
        self.rows.push(r);
    }
    pub fn markdown(&self) -> String {
        let mut s = format!("| {} |\n", self.header.join(" | "));
        s += &format!("|{}\n", "---|".repeat(self.header.len()));
        for r in &self.rows {
            s += &format!(
                "| {} |\n",
                r.iter().map(Val::md).collect::<Vec<_>>().join(" | ")
            );
        }
        s
    }
    pub fn csv(&self) -> String {
        let mut s = self.header.join(",") + "\n";
        for r in &self.rows {
            s += &(r.iter().map(Val::csv).collect::<Vec<_>>().join(",") + "\n");
        }
        s
    }
}

/// A check of one metric against its bound.
#[derive(Debug, Clone)]
pub struct Check {
    pub bound: Bound,
    pub value: Option<f64>,
}

impl Check {
    pub fn passed(&self) -> bool {
        self.value.is_some_and(|v| self.bound.holds(v))
    }
}

/// What one case measured.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CaseResult {
    pub name: String,
    pub title: String,
    pub bounds: Vec<Bound>,
    /// Named scalar results (the bounds refer to these).
    pub metrics: Vec<(String, f64)>,
    pub tables: Vec<Table>,
    pub plots: Vec<Plot>,
    pub notes: Vec<String>,
}

impl CaseResult {
    pub fn new(case: &Case) -> Self {
        CaseResult {
            name: case.name.clone(),
            title: case.title.clone(),
            bounds: case.bounds.clone(),
            metrics: vec![],
            tables: vec![],
            plots: vec![],
            notes: vec![],
        }
    }
    pub fn metric(&mut self, name: &str, v: f64) {
        self.metrics.push((name.into(), v));
    }
    pub fn note(&mut self, s: &str) {
        self.notes.push(s.into());
    }
    pub fn get(&self, name: &str) -> Option<f64> {
        self.metrics
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
    pub fn checks(&self) -> Vec<Check> {
        self.bounds
            .iter()
            .map(|b| Check {
                bound: b.clone(),
                value: self.get(&b.metric),
            })
            .collect()
    }
    pub fn failures(&self) -> Vec<String> {
        self.checks()
            .iter()
            .filter(|c| !c.passed())
            .map(|c| {
                format!(
                    "{}: {} = {} (bound {})",
                    self.name,
                    c.bound.metric,
                    c.value.map_or("missing".into(), fmt_num),
                    c.bound.describe()
                )
            })
            .collect()
    }
    /// Markdown section (tables, metrics, checks, plot links).
    pub fn markdown(&self) -> String {
        let mut s = format!("## {}\n\n", self.title);
        for n in &self.notes {
            s += &format!("{n}\n\n");
        }
        for t in &self.tables {
            s += &format!("Table `{}` ({}.csv):\n\n{}\n", t.name, t.name, t.markdown());
        }
        for p in &self.plots {
            s += &format!("![{}]({})\n\n", p.title, p.file);
        }
        s += "| check | measured | bound | |\n|---|---|---|---|\n";
        for c in self.checks() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                c.bound.metric,
                c.value.map_or("missing".into(), fmt_num),
                c.bound.describe(),
                if c.passed() { "pass" } else { "**FAIL**" }
            );
        }
        s += "\n";
        s
    }
}

/// Write `REPORT.md`-style markdown with a header plus every case, the CSVs and PNGs into
/// `dir`. Returns the markdown. `title` and `preamble` head the file.
pub fn write_report(
    dir: &Path,
    file: &str,
    title: &str,
    preamble: &str,
    results: &[CaseResult],
    extra_sections: &[String],
) -> Result<String, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut md = format!("# {title}\n\n{preamble}\n\n");
    let stem = file.trim_end_matches(".md").to_lowercase();
    let mut metrics = Table::new(&format!("{stem}_metrics"), &["case", "metric", "value"]);
    md += "| case | checks |\n|---|---|\n";
    for r in results {
        let c = r.checks();
        let pass = c.iter().filter(|c| c.passed()).count();
        md += &format!("| {} | {pass}/{} pass |\n", r.name, c.len());
        for (m, v) in &r.metrics {
            metrics.row(vec![Val::S(r.name.clone()), Val::S(m.clone()), Val::F(*v)]);
        }
    }
    md += "\n";
    for r in results {
        md += &r.markdown();
        for t in &r.tables {
            write(dir, &format!("{}.csv", t.name), &t.csv())?;
        }
        for p in &r.plots {
            if let Err(e) = render(p, &dir.join(&p.file)) {
                md += &format!("(plot {} not drawn: {e})\n\n", p.file);
            }
        }
    }
    for s in extra_sections {
        md += s;
        md += "\n";
    }
    write(dir, &format!("{}.csv", metrics.name), &metrics.csv())?;
    write(dir, file, &md)?;
    Ok(md)
}

fn write(dir: &Path, name: &str, text: &str) -> Result<(), String> {
    let p = dir.join(name);
    std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
}

/// `git rev-parse HEAD` of the working directory, if available (plus `-dirty` if the tree has
/// changes).
pub fn git_revision() -> String {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match run(&["rev-parse", "HEAD"]) {
        Some(h) => {
            let dirty = run(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{h} (working tree had uncommitted changes)")
            } else {
                h
            }
        }
        None => "unknown (not a git checkout)".into(),
    }
}
