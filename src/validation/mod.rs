//! The validation suite (`levee validate`) and the work–precision study (`levee converge`).
//!
//! Each case is a scene (overrides of the default scene) plus the bounds its measured errors
//! must meet, as data in `validation/cases/*.toml` (embedded in the binary, so the suite runs
//! from any directory). [`suite::run_suite`] runs them in the fast or the full mode and
//! [`report::write_report`] writes `REPORT.md`, a CSV of every table and the PNG plots.
//! `tests/validation_fast.rs` runs the fast mode and fails if a bound is crossed.

pub mod axisym;
pub mod cases;
pub mod common;
pub mod converge;
pub mod converged;
pub mod double_double;
pub mod extreme;
pub mod huppert;
pub mod jacobian;
pub mod mesh_study;
pub mod plots;
pub mod report;
pub mod saved;
pub mod suite;

pub use common::scene_with;
use std::time::Instant;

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

/// `levee validate`: run the selected cases, keep each one's results in `out/results/` as soon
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
        let complete = before
            .as_deref()
            .is_some_and(crate::validation::extreme::is_complete);
        if selected("extreme") && !(o.resume && complete) {
            log("extreme suite ...");
            extra.push(crate::validation::extreme::run_extreme_suite(o.out)?);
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

/// `levee converge`: run the work–precision studies labelled in `only` (all
/// when empty; with `resume`, not those already kept), keeping each study's results in
/// `out/results/<label>.toml` as it finishes, and write `out/CONVERGE.md` (+ CSV, PNG) from
/// every study kept there.
pub fn converge_command(
    studies: &[converge::StudyConfig],
    out: &std::path::Path,
    command_line: &str,
    only: &[String],
    resume: bool,
    log: &mut dyn FnMut(&str),
) -> Result<String, String> {
    for o in only {
        if !studies.iter().any(|s| &s.label == o) {
            let labels: Vec<&str> = studies.iter().map(|s| s.label.as_str()).collect();
            return Err(format!("--only {o}: no such study ({})", labels.join(", ")));
        }
    }
    let commit = report::git_revision();
    let mode = cases::Mode::Full;
    let mut kept = vec![];
    let keeper = saved::Keeper {
        out,
        mode,
        commit: &commit,
        command: command_line,
    };
    for s in studies {
        let selected = only.is_empty() || only.contains(&s.label);
        let run = |log: &mut dyn FnMut(&str)| {
            let clock = Instant::now();
            let result = converge::run_study(s, log)?;
            Ok((vec![result], clock.elapsed().as_secs_f64()))
        };
        kept.extend(keeper.run_or_keep(&s.label, selected, resume, run, log)?);
    }
    let provenance = saved::provenance_table(&kept, "study");
    let preamble = format!(
        "Report written by `{command_line}` at commit {commit}; each study ran as listed below. \
         Tables are also CSV files; plots are log10(error) against log10(wall seconds). The \
         moving mesh against the uniform grid, error against wall time for both at each cell \
         count, is `levee converge --mesh-study` (validation/converge/MESH_STUDY.md).\n\n\
         {provenance}"
    );
    let results: Vec<report::CaseResult> = kept
        .iter()
        .flat_map(|s| s.results.iter().cloned())
        .collect();
    report::write_report(
        out,
        "CONVERGE.md",
        "levee work–precision study",
        &preamble,
        &results,
        &[],
    )
}

/// The headline numbers of a suite run, as a markdown table (missing ones are skipped).
pub fn summary_table(results: &[report::CaseResult]) -> String {
    let get = |case: &str, pre: &str| -> Vec<(String, f64)> {
        results
            .iter()
            .filter(|r| r.name == case)
            .flat_map(|r| r.metrics.iter())
            .filter(|(m, _)| m.starts_with(pre))
            .cloned()
            .collect()
    };
    let mut s = String::from("## Summary\n\n| quantity | value |\n|---|---|\n");
    let rows: [(&str, &str, &str); 17] = [
        (
            "huppert",
            "l1_error_finest",
            "Huppert: L1 profile error / V, finest grid",
        ),
        (
            "huppert",
            "front_error_finest",
            "Huppert: relative front error, finest grid",
        ),
        ("huppert", "order_l1", "Huppert: observed order (L1)"),
        (
            "huppert_axisym",
            "l1_error_finest",
            "Huppert axisymmetric: L1 profile error / V, finest grid",
        ),
        (
            "huppert_axisym",
            "front_error_finest",
            "Huppert axisymmetric: relative front error, finest grid",
        ),
        (
            "huppert_axisym",
            "order_",
            "Huppert axisymmetric: observed order",
        ),
        (
            "stage1",
            "max_dev_mu",
            "Stage 1: max abs(H − (3.1)) at t_report",
        ),
        (
            "stage1",
            "min_dev_over_time",
            "Stage 1: smallest deviation over the scanned times",
        ),
        (
            "conservation",
            "mass_",
            "Conservation: max relative mass change",
        ),
        ("conservation", "min_h", "Positivity: minimum thickness"),
        (
            "conservation_axisym",
            "mass_",
            "Axisymmetric conservation: max relative volume change",
        ),
        (
            "conservation_axisym",
            "axis_slope",
            "Axisymmetric: slope at r = dr over the largest slope",
        ),
        (
            "symmetry",
            "max_asymmetry",
            "Symmetry: max abs(h(x) − h(−x))",
        ),
        (
            "jacobian",
            "worst_rel_error",
            "Jacobian vs FD: worst relative column error",
        ),
        ("bdf_vs_rk4", "", "BDF vs RK4"),
        (
            "grid",
            "order_t",
            "Grid convergence: observed order (finest triple)",
        ),
        (
            "grid",
            "trapped_richardson",
            "Grid convergence: Richardson trapped fraction",
        ),
    ];
    for (case, pre, label) in rows {
        for (m, v) in get(case, pre) {
            s += &format!("| {label} (`{m}`) | {} |\n", report::fmt_num(v));
        }
    }
    for (m, v) in get("regularisation", "max_") {
        s += &format!(
            "| Regularisation sensitivity (`{m}`) | {} |\n",
            report::fmt_num(v)
        );
    }
    s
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
