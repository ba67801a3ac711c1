//! `levee validate [--full] [--only CASE] [--resume]`: the validation suite
//! (`crate::validation`), its results kept case by case and reported in `DIR/REPORT.md`.

use super::{command_line, log_to_stderr};
use crate::validation::summary::summary_table;
use crate::validation::{cases, extreme, report, saved, suite};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Run the full suite (expensive; the committed report) instead of the fast subset.
    #[arg(long)]
    full: bool,
    /// Output directory.
    #[arg(long, default_value = "validation-out")]
    out: PathBuf,
    /// With --full: skip the stiff/extreme-case section.
    #[arg(long)]
    no_extreme: bool,
    /// Run only this case (repeatable): huppert, huppert_axisym, stage1, conservation,
    /// conservation_axisym, jacobian, bdf_vs_rk4, grid, regularisation, converged_alpha
    /// (with --full only), density_flux, density_one, density_conservation, huppert_density,
    /// grid_density_light, grid_density_heavy, extreme. The report still includes every case
    /// whose results an earlier run kept in DIR/results/.
    #[arg(long = "only", value_name = "CASE")]
    only: Vec<String>,
    /// Skip the cases whose results are already kept in DIR/results/ (resume a stopped
    /// suite).
    #[arg(long)]
    resume: bool,
}

/// `levee validate`: progress on stderr, then the failed checks; exit 1 if any check failed
/// or the suite could not run.
pub fn cli(a: Args) -> ExitCode {
    let mode = if a.full {
        cases::Mode::Full
    } else {
        cases::Mode::Fast
    };
    let cmd = command_line();
    let options = ValidateOptions {
        mode,
        out: &a.out,
        command_line: &cmd,
        with_extreme: !a.no_extreme,
        only: &a.only,
        resume: a.resume,
    };
    match validate_command(&options, &mut log_to_stderr) {
        Ok((_, failures)) => {
            eprintln!("wrote {}", a.out.join("REPORT.md").display());
            for f in &failures {
                eprintln!("FAILED {f}");
            }
            if failures.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("levee validate: {e}");
            ExitCode::from(1)
        }
    }
}

/// What `levee validate` runs and where it writes.
pub struct ValidateOptions<'a> {
    pub mode: cases::Mode,
    /// Output directory: `REPORT.md`, CSV, PNG, `results/<case>.toml`, `EXTREME.md`.
    pub out: &'a std::path::Path,
    /// The command line, for the report's provenance.
    pub command_line: &'a str,
    /// Full mode: run (or include) the stiff/extreme-case section.
    pub with_extreme: bool,
    /// Run only these cases ([`suite::SUITE`] names or `extreme`); empty: all.
    pub only: &'a [String],
    /// Skip the cases whose results are already kept in `out` (a stopped suite resumes).
    pub resume: bool,
}

/// Run the selected cases, keep each one's results in `out/results/` as soon
/// as it finishes, and write `out/REPORT.md` (+ CSV, PNG) from every case kept there in this
/// mode — those run now and those an earlier or parallel run left. Returns the report text and
/// the failed checks (a case with no results is a failure).
pub fn validate_command(
    o: &ValidateOptions<'_>,
    log: &mut dyn FnMut(&str),
) -> Result<(String, Vec<String>), String> {
    let full = o.mode == cases::Mode::Full;
    let extreme_wanted = full && o.with_extreme;
    for name in o.only {
        if !suite::SUITE.contains(&name.as_str()) && name != "extreme" {
            return Err(format!(
                "--only {name}: no such case (cases: {}, extreme)",
                suite::SUITE.join(", ")
            ));
        }
        if name != "extreme" && !cases::runs_in(name, o.mode) {
            return Err(format!(
                "--only {name}: this case runs only in the full mode (add --full)"
            ));
        }
    }
    let selected = |name: &str| o.only.is_empty() || o.only.iter().any(|n| n == name);
    let commit = report::git_revision();
    let mut kept: Vec<saved::SavedCase> = vec![];
    let mut missing: Vec<String> = vec![];
    let keeper = saved::Keeper {
        out: o.out,
        mode: o.mode,
        commit: &commit,
        command: o.command_line,
    };
    for name in suite::SUITE
        .into_iter()
        .filter(|n| cases::runs_in(n, o.mode))
    {
        let run = |log: &mut dyn FnMut(&str)| suite::run_case_logged(name, o.mode, log);
        match keeper.run_or_keep(name, selected(name), o.resume, run, log)? {
            Some(s) => kept.push(s),
            None => missing.push(name.to_string()),
        }
    }
    let mut extra = vec![];
    if extreme_wanted {
        let file = o.out.join("EXTREME.md");
        let before = std::fs::read_to_string(&file).ok();
        let complete = before.as_deref().is_some_and(extreme::is_complete);
        if selected("extreme") && !(o.resume && complete) {
            log("extreme suite ...");
            extra.push(super::extreme::run_cases(
                o.out,
                &[],
                &[],
                extreme::CASE_WALL_LIMIT_S,
            )?);
        } else if let Some(text) = before {
            if !complete {
                missing.push("extreme (EXTREME.md lacks some cases)".into());
            }
            extra.push(text);
        } else {
            missing.push("extreme".into());
        }
    }
    let results: Vec<report::CaseResult> = kept
        .iter()
        .flat_map(|s| s.results.iter().cloned())
        .collect();
    let mut failures: Vec<String> = results.iter().flat_map(|r| r.failures()).collect();
    failures.extend(missing.iter().map(|m| format!("{m}: not run")));
    let provenance = saved::provenance_table(&kept, "case");
    let preamble = format!(
        "Report written by `{}` at commit {commit} ({} mode; `{}`). Each case ran as listed \
         below (a case kept from an earlier run of the same mode keeps its own commit and \
         command). Every table is also a CSV file next to this report; \
         `report_metrics.csv` lists every scalar. Bounds come from `validation/cases/*.toml`. \
         Wall times were measured on a 2-core machine, where another job may have been \
         running at the same time.\n\n{provenance}\n{} of {} checks failed{}.",
        o.command_line,
        o.mode.key(),
        std::env::consts::ARCH,
        failures.len() - missing.len(),
        results.iter().map(|r| r.bounds.len()).sum::<usize>(),
        if missing.is_empty() {
            String::new()
        } else {
            format!("; not run: {}", missing.join(", "))
        },
    ) + "\n\n"
        + &summary_table(&results);
    let md = report::write_report(
        o.out,
        "REPORT.md",
        "levee validation report",
        &preamble,
        &results,
        &extra,
    )?;
    Ok((md, failures))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_only_case_is_refused_in_the_fast_mode() {
        let only = vec!["converged_alpha".to_string()];
        let o = ValidateOptions {
            mode: cases::Mode::Fast,
            out: std::path::Path::new("/nonexistent/levee-validate"),
            command_line: "test",
            with_extreme: false,
            only: &only,
            resume: false,
        };
        let err = validate_command(&o, &mut |_| {}).unwrap_err();
        assert!(
            err.contains("converged_alpha") && err.contains("--full"),
            "{err}"
        );
        let err = suite::run_case("converged_alpha", cases::Mode::Fast).unwrap_err();
        assert!(err.contains("full mode"), "{err}");
    }
}
