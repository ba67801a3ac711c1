//! `levee extreme`: the stiff and extreme-case suite (`crate::validation::extreme`), each case
//! run in turn into `DIR/EXTREME.md`.

use crate::validation::extreme::{markdown, run_case, CaseResult, CASES, CASE_WALL_LIMIT_S};
use crate::validation::report::git_revision;
use levee_solvers::{Statistics, Status};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Directory for EXTREME.md.
    #[arg(long, default_value = "validation")]
    out: PathBuf,
    /// Run only the cases whose names contain one of these strings.
    #[arg(long = "only", value_name = "NAME")]
    only: Vec<String>,
    /// Wall-time limit of one case, in seconds.
    #[arg(long, default_value_t = CASE_WALL_LIMIT_S)]
    case_limit: f64,
    /// Override a scene key in every case, e.g. `--set domain.mesh='"moving"'` (repeatable).
    #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
}

/// `levee extreme`: print the table; exit 1 if the suite could not run or write.
pub fn cli(a: Args) -> ExitCode {
    match run_cases(&a.out, &a.only, &a.set, a.case_limit) {
        Ok(table) => {
            print!("{table}");
            eprintln!("wrote {}", a.out.join("EXTREME.md").display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee extreme: {e}");
            ExitCode::from(1)
        }
    }
}

/// Run the cases whose names contain one of `only` (all when empty), each with the overrides
/// `set` (e.g. `domain.mesh="moving"`), rewriting `out_dir/EXTREME.md` after every case so a
/// partial run leaves its rows. Progress on stderr.
pub fn run_cases(
    out_dir: &Path,
    only: &[String],
    set: &[String],
    wall_limit_s: f64,
) -> Result<String, String> {
    std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let report = out_dir.join("EXTREME.md");
    let header = format!(
        "## Stiff and extreme cases\n\nEach scene of `validation/extreme/` run by \
         `levee extreme` (BDF, in memory) at commit {}. Δmass: relative change of ∫h dx from \
         t = 0 to the last state; min h: smallest value at any accepted step. Wall times are \
         on a 2-core machine, one case at a time (other jobs may have shared it).{}\n\n",
        git_revision(),
        if set.is_empty() {
            String::new()
        } else {
            format!(" Every case with `--set {}`.", set.join(" --set "))
        }
    );
    let mut results = Vec::new();
    for case in CASES {
        if !only.is_empty() && !only.iter().any(|o| case.name.contains(o.as_str())) {
            continue;
        }
        let scene = case.scene_with(set)?;
        eprintln!(
            "extreme: {} (N = {}, t_end = {:e}) ...",
            case.name,
            scene.cells(),
            scene.t_end
        );
        // a scene the model refuses (e.g. a moving mesh that cannot be laid out) is a row too
        let r = run_case(case.name, &scene, wall_limit_s).unwrap_or_else(|e| CaseResult {
            name: case.name.to_string(),
            cells: scene.cells(),
            t_end: scene.t_end,
            status: Status::InvalidProblem(e.clone()),
            t_reached: 0.0,
            wall_seconds: 0.0,
            stats: Statistics::default(),
            mass_change: (0.0, 0.0),
            min_h_u: f64::NAN,
            min_h_l: f64::NAN,
            diagnosis: e,
        });
        eprintln!(
            "extreme: {}: {} at t = {:.3e}, {:.1} s, {} steps",
            case.name,
            r.status.tag(),
            r.t_reached,
            r.wall_seconds,
            r.stats.steps
        );
        results.push((*case, r));
        let text = format!("{header}{}", markdown(&results));
        std::fs::write(&report, &text)
            .map_err(|e| format!("cannot write {}: {e}", report.display()))?;
    }
    Ok(format!("{header}{}", markdown(&results)))
}
