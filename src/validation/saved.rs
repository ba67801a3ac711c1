//! Results of finished cases kept on disk (`DIR/results/<case>.toml`), so that a long suite
//! that is stopped resumes where it stopped (`levee validate --resume`), and disjoint sets of
//! cases can run in separate processes (`--only`) and be reported together.

use super::cases::Mode;
use super::report::CaseResult;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One case's results with where they came from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SavedCase {
    pub case: String,
    /// `fast` or `full`.
    pub mode: String,
    /// `git rev-parse HEAD` when the case ran.
    pub commit: String,
    /// The command line that ran it.
    pub command: String,
    /// Wall seconds of the case.
    pub seconds: f64,
    pub results: Vec<CaseResult>,
}

/// Where the results of `case` are kept under `out`.
pub fn path(out: &Path, case: &str) -> PathBuf {
    out.join("results").join(format!("{case}.toml"))
}

/// Write `saved` under `out`.
pub fn save(out: &Path, saved: &SavedCase) -> Result<(), String> {
    let p = path(out, &saved.case);
    if let Some(dir) = p.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let text = toml::to_string(saved).map_err(|e| format!("{}: {e}", p.display()))?;
    std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
}

/// The kept results of `case` in `mode`, if any (results of the other mode are ignored).
pub fn load(out: &Path, case: &str, mode: Mode) -> Result<Option<SavedCase>, String> {
    let p = path(out, case);
    if !p.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    let saved: SavedCase =
        toml::from_str(&text).map_err(|e| format!("{}: not a saved case: {e}", p.display()))?;
    Ok((saved.mode == mode.key() && saved.case == case).then_some(saved))
}

/// Where kept results go and what they are stamped with.
pub struct Keeper<'a> {
    pub out: &'a Path,
    pub mode: Mode,
    pub commit: &'a str,
    pub command: &'a str,
}

impl Keeper<'_> {
    /// `case`'s results: run now with `run` (given `log`; returning the results and its wall
    /// seconds) and
    /// kept at once when `selected` — unless `resume` finds them already kept — else the kept
    /// ones, else `None`.
    pub fn run_or_keep(
        &self,
        case: &str,
        selected: bool,
        resume: bool,
        run: impl FnOnce(&mut dyn FnMut(&str)) -> Result<(Vec<CaseResult>, f64), String>,
        log: &mut dyn FnMut(&str),
    ) -> Result<Option<SavedCase>, String> {
        let before = load(self.out, case, self.mode)?;
        if selected && !(resume && before.is_some()) {
            let (results, seconds) = run(log)?;
            let s = SavedCase {
                case: case.to_string(),
                mode: self.mode.key().to_string(),
                commit: self.commit.to_string(),
                command: self.command.to_string(),
                seconds,
                results,
            };
            save(self.out, &s)?;
            return Ok(Some(s));
        }
        if before.is_some() {
            log(&format!(
                "{case}: kept from {}",
                path(self.out, case).display()
            ));
        }
        Ok(before)
    }
}

/// Markdown table of where each kept case came from; `what` heads the first column.
pub fn provenance_table(kept: &[SavedCase], what: &str) -> String {
    let mut s = format!("| {what} | commit | wall s | run by |\n|---|---|---:|---|\n");
    for k in kept {
        s += &format!(
            "| {} | {} | {:.0} | `{}` |\n",
            k.case, k.commit, k.seconds, k.command
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::Plot;
    use crate::validation::cases::Bound;
    use crate::validation::report::{Table, Val};

    #[test]
    fn a_saved_case_reads_back_with_nan_and_every_part() {
        let mut r = CaseResult {
            name: "grid".into(),
            title: "7. Grid".into(),
            bounds: vec![Bound {
                metric: "order".into(),
                min: Some(0.5),
                max: None,
            }],
            metrics: vec![("order".into(), 1.25), ("missing".into(), f64::NAN)],
            tables: vec![],
            plots: vec![],
            notes: vec!["a note, with \"quotes\"".into()],
        };
        let mut t = Table::new("runs", &["dx", "status", "steps"]);
        t.row(vec![Val::F(0.02), Val::S("completed".into()), Val::I(12)]);
        r.tables.push(t);
        let mut p = Plot::new("p.png", "title", "x", "y");
        p.series("a", vec![(1.0, 2.0), (3.0, f64::INFINITY)]);
        r.plots.push(p);
        let saved = SavedCase {
            case: "grid".into(),
            mode: "full".into(),
            commit: "abc".into(),
            command: "levee validate --full".into(),
            seconds: 12.5,
            results: vec![r.clone()],
        };
        let dir = std::env::temp_dir().join(format!("levee-saved-{}", std::process::id()));
        save(&dir, &saved).unwrap();
        let back = load(&dir, "grid", Mode::Full).unwrap().expect("saved");
        assert!(
            load(&dir, "grid", Mode::Fast).unwrap().is_none(),
            "other mode ignored"
        );
        assert!(load(&dir, "huppert", Mode::Full).unwrap().is_none());
        let b = &back.results[0];
        assert_eq!(b.metrics[0], r.metrics[0]);
        assert!(b.metrics[1].1.is_nan());
        assert_eq!(b.bounds, r.bounds);
        assert_eq!(b.tables[0].rows, r.tables[0].rows);
        assert_eq!(b.plots[0].series[0].1[1].1, f64::INFINITY);
        assert_eq!(b.notes, r.notes);
        assert_eq!(back.seconds, 12.5);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
