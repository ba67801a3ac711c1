//! The suite runner: the cases in report order, each run by its module in [`super::cases`].

use super::cases::{
    analytic_jacobian, bdf_vs_rk4, conservation, conservation_axisym, converged_alpha,
    density_conservation, density_flux, density_one, grid_convergence, huppert_similarity,
    regularisation_sensitivity, runs_in, stage1_shape, Case, MeshChoice, Mode,
};
use super::report::CaseResult;

/// The suite's runs in report order, by case name (`conservation` also reports `symmetry`;
/// `converged_alpha` runs only in the full mode, see [`runs_in`]).
pub const SUITE: [&str; 16] = [
    "huppert",
    "huppert_axisym",
    "stage1",
    "conservation",
    "conservation_axisym",
    "jacobian",
    "bdf_vs_rk4",
    "grid",
    "regularisation",
    "converged_alpha",
    "density_flux",
    "density_one",
    "density_conservation",
    "huppert_density",
    "grid_density_light",
    "grid_density_heavy",
];

/// The cases that run on the default mesh as well as on the uniform grid: every planar BDF
/// case, since `domain.mesh = "auto"` is the moving mesh there and that is what `levee run`
/// solves. Not the axisymmetric ones (the axisymmetric model runs on the uniform grid only),
/// `jacobian` (the uniform grid's Jacobian; the moving mesh's is checked against double-double
/// differences by `tests/moving_mesh.rs`), `bdf_vs_rk4` (RK4 runs on the uniform grid, and the
/// case compares the two integrators on one semi-discretisation) and `converged_alpha`
/// (already a sequence of moving meshes and one of uniform grids).
pub const ON_BOTH_MESHES: [&str; 5] = [
    "huppert",
    "stage1",
    "conservation",
    "grid",
    "regularisation",
];

/// Run one case of [`SUITE`] in `mode`: on the uniform grid, and for [`ON_BOTH_MESHES`] then on
/// the default mesh, those results named with [`MeshChoice::DEFAULT_SUFFIX`].
pub fn run_case(name: &str, mode: Mode) -> Result<Vec<CaseResult>, String> {
    if !runs_in(name, mode) && SUITE.contains(&name) {
        return Err(format!(
            "validation case `{name}` runs only in the full mode (levee validate --full)"
        ));
    }
    let case = Case::load(name, mode)?;
    let mut out = run_on(name, &case, mode)?;
    if ON_BOTH_MESHES.contains(&name) {
        let moving = run_on(name, &case.on_default_mesh(), mode)?;
        out.extend(moving.into_iter().map(on_default_mesh));
    }
    Ok(out)
}

/// A result of the default mesh, renamed so that its tables, plots and checks stand beside the
/// uniform grid's.
fn on_default_mesh(mut r: CaseResult) -> CaseResult {
    let suffix = MeshChoice::DEFAULT_SUFFIX;
    r.name += suffix;
    r.title += " — default mesh (moving)";
    for t in &mut r.tables {
        t.name += suffix;
    }
    for p in &mut r.plots {
        p.file = match p.file.strip_suffix(".png") {
            Some(stem) => format!("{stem}{suffix}.png"),
            None => format!("{}{suffix}", p.file),
        };
    }
    r.notes.insert(
        0,
        "On the default mesh: `domain.mesh = \"auto\"` (the moving mesh; the nodes follow the \
         liquid fronts) with `domain.mirror = \"auto\"` unless the case sets it, solved with the \
         scene's integrator; every state measured is its conservative remap onto the uniform \
         grid of the same N, what the run file holds. The bounds are the uniform grid's unless \
         the case file sets `moving_bounds`."
            .into(),
    );
    r
}

/// Run `case` (on its mesh).
fn run_on(name: &str, case: &Case, mode: Mode) -> Result<Vec<CaseResult>, String> {
    let sym = |c: &Case| -> Result<Case, String> {
        let s = Case::load("symmetry", mode)?;
        Ok(match c.mesh {
            MeshChoice::Uniform => s,
            MeshChoice::Default => s.on_default_mesh(),
        })
    };
    match name {
        "huppert" | "huppert_axisym" | "huppert_density" => {
            Ok(vec![huppert_similarity::run(case)?])
        }
        "stage1" => Ok(vec![stage1_shape::run(case)?]),
        "conservation" => conservation::run(case, &sym(case)?),
        "conservation_axisym" => Ok(vec![conservation_axisym::run(case)?]),
        "jacobian" => Ok(vec![analytic_jacobian::run(case)?]),
        "bdf_vs_rk4" => Ok(vec![bdf_vs_rk4::run(case)?]),
        "grid" | "grid_density_light" | "grid_density_heavy" => {
            Ok(vec![grid_convergence::run(case)?])
        }
        "regularisation" => Ok(vec![regularisation_sensitivity::run(case)?]),
        "converged_alpha" => Ok(vec![converged_alpha::run(case)?]),
        "density_flux" => Ok(vec![density_flux::run(case)?]),
        "density_one" => Ok(vec![density_one::run(case)?]),
        "density_conservation" => Ok(vec![density_conservation::run(case)?]),
        other => Err(format!(
            "no validation case `{other}` (cases: {})",
            SUITE.join(", ")
        )),
    }
}

/// [`run_case`] with progress and every metric on `log`; returns the results and wall seconds.
pub fn run_case_logged(
    name: &str,
    mode: Mode,
    log: &mut dyn FnMut(&str),
) -> Result<(Vec<CaseResult>, f64), String> {
    log(&format!("case {name} ..."));
    let clock = std::time::Instant::now();
    let results = run_case(name, mode)?;
    let seconds = clock.elapsed().as_secs_f64();
    log(&format!("case {name}: {seconds:.1} s"));
    for res in &results {
        for (m, v) in &res.metrics {
            log(&format!("  {}: {m} = {v:e}", res.name));
        }
    }
    Ok((results, seconds))
}

/// Every case of `mode`, in order. A case that cannot run becomes an error.
pub fn run_suite(mode: Mode, log: &mut dyn FnMut(&str)) -> Result<Vec<CaseResult>, String> {
    let mut out = vec![];
    for name in SUITE.into_iter().filter(|n| runs_in(n, mode)) {
        out.extend(run_case_logged(name, mode, log)?.0);
    }
    Ok(out)
}
