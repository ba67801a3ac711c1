//! `levee converge`: the work–precision study (error against wall time for each method,
//! `crate::validation::work_precision`) into `DIR/CONVERGE.md`, or with `--mesh-study` the
//! moving mesh against the uniform grid ([`super::mesh_study`]).

use super::mesh_study::{mesh_study_command, MeshStudy};
use super::{command_line, log_to_stderr};
use crate::scene::MeshKind;
use crate::scene::Scene;
use crate::validation::scene_with;
use crate::validation::work_precision::{default_studies, run_study, StudyConfig};
use crate::validation::{cases, report, saved};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); default: the built-in scene.
    scene: Option<PathBuf>,
    /// Override a scene key (repeatable).
    #[arg(short = 's', long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Methods, comma-separated: bdf,rk4,tr-bdf2,esdirk34.
    #[arg(long, value_delimiter = ',')]
    methods: Option<Vec<String>>,
    /// Tolerances (rtol; atol = rtol/100) of the implicit methods, comma-separated.
    #[arg(long, value_delimiter = ',')]
    tolerances: Option<Vec<f64>>,
    /// RK4 step factors (dt = factor dx^2 / alpha), comma-separated.
    #[arg(long, value_delimiter = ',')]
    rk4_factors: Option<Vec<f64>>,
    /// Timing repeats (best of N).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Output directory.
    #[arg(long, default_value = "converge-out")]
    out: PathBuf,
    /// Run only the study with this label (repeatable); the report still
    /// includes every study an earlier run kept in DIR/results/.
    #[arg(long = "only", value_name = "LABEL")]
    only: Vec<String>,
    /// Skip the studies already kept in DIR/results/ (resume a stopped study).
    #[arg(long)]
    resume: bool,
    /// Instead of the method study: the moving mesh against the uniform grid at each of
    /// `--cells`, both against the converged `--reference` run file (DIR/MESH_STUDY.md).
    #[arg(long, requires = "reference")]
    mesh_study: bool,
    /// Reference run file of the mesh study (a uniform fine-grid run of the same scene).
    #[arg(long)]
    reference: Option<PathBuf>,
    /// Cell counts of the mesh study, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "250,500,1000,2000")]
    cells: Vec<usize>,
    /// Meshes of the mesh study, comma-separated: uniform,moving.
    #[arg(long, value_delimiter = ',', default_value = "uniform,moving")]
    meshes: Vec<String>,
    /// Comparison times of the mesh study (output times of the reference), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "16,1000,100000")]
    times: Vec<f64>,
}

/// `levee converge`: exit 2 for bad arguments or a bad scene, 1 if a study failed.
pub fn cli(a: Args) -> ExitCode {
    if a.mesh_study {
        return mesh_study_cli(a);
    }
    let studies = match studies_from_args(
        a.scene.as_deref(),
        &a.set,
        a.methods,
        a.tolerances,
        a.rk4_factors,
        a.repeats,
    ) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("levee converge: {e}");
            return ExitCode::from(2);
        }
    };
    let cmd = command_line();
    match converge_command(
        &studies,
        &a.out,
        &cmd,
        &a.only,
        a.resume,
        &mut log_to_stderr,
    ) {
        Ok(_) => {
            eprintln!("wrote {}", a.out.join("CONVERGE.md").display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("levee converge: {e}");
            ExitCode::from(1)
        }
    }
}

/// `levee converge --mesh-study`.
fn mesh_study_cli(a: Args) -> ExitCode {
    let mut kinds = Vec::new();
    for m in &a.meshes {
        kinds.push(match m.as_str() {
            "uniform" => MeshKind::Uniform,
            "moving" => MeshKind::Moving,
            other => {
                eprintln!("levee converge: --meshes: unknown mesh {other:?} (uniform or moving)");
                return ExitCode::from(2);
            }
        });
    }
    let scene = match Scene::load(a.scene.as_deref(), &a.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("levee converge: {e}");
            return ExitCode::from(2);
        }
    };
    let cmd = command_line();
    let study = MeshStudy {
        scene,
        cells: a.cells,
        meshes: kinds,
        reference: a.reference.expect("clap requires --reference"),
        times: a.times,
    };
    match mesh_study_command(&study, &a.out, &cmd, &mut log_to_stderr) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("levee converge --mesh-study: {e}");
            ExitCode::from(1)
        }
    }
}

/// Run the work–precision studies labelled in `only` (all
/// when empty; with `resume`, not those already kept), keeping each study's results in
/// `out/results/<label>.toml` as it finishes, and write `out/CONVERGE.md` (+ CSV, PNG) from
/// every study kept there.
pub fn converge_command(
    studies: &[StudyConfig],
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
            let result = run_study(s, log)?;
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

/// Studies for `levee converge`: the default study when no scene and no overrides are given,
/// else one study on the scene (the default scene with `set` if `scene` is `None`). `None`
/// options keep the defaults of [`StudyConfig::new`].
pub fn studies_from_args(
    scene: Option<&std::path::Path>,
    set: &[String],
    methods: Option<Vec<String>>,
    tolerances: Option<Vec<f64>>,
    rk4_factors: Option<Vec<f64>>,
    repeats: usize,
) -> Result<Vec<StudyConfig>, String> {
    let mut studies = if scene.is_none() && set.is_empty() {
        default_studies()?
    } else {
        // without a file, the validation's default scene (the uniform grid, the whole
        // domain): the studies compare the model's own states, those of the whole uniform
        // grid only
        let sc = match scene {
            Some(_) => Scene::load(scene, set).map_err(|e| e.to_string())?,
            None => scene_with(set)?,
        };
        let label = format!("{}_dx{}_t{}", sc.name, sc.dx(), sc.t_end);
        vec![StudyConfig::new(&label, sc)]
    };
    for s in &mut studies {
        if let Some(m) = &methods {
            for name in m {
                if !["bdf", "rk4", "tr-bdf2", "esdirk34"].contains(&name.as_str()) {
                    return Err(format!(
                        "unknown method `{name}` (bdf, rk4, tr-bdf2, esdirk34)"
                    ));
                }
            }
            // the long implicit-only study never runs RK4 beyond its extrapolation probe
            s.methods = m.clone();
        }
        if let Some(t) = &tolerances {
            s.tolerances = t.clone();
            s.sdirk_tolerances = t.clone();
        }
        if let Some(f) = &rk4_factors {
            s.rk4_factors = f.clone();
        }
        s.repeats = repeats.max(1);
    }
    Ok(studies)
}
