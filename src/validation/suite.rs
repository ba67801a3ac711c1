//! The suite runner: the cases in report order, each run by its module in [`super::cases`].

use super::cases::{
    analytic_jacobian, bdf_vs_rk4, conservation, conservation_axisym, converged_alpha,
    density_conservation, density_flux, density_one, grid_convergence, huppert_similarity,
    regularisation_sensitivity, runs_in, stage1_shape, Case, Mode,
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

/// Run one case of [`SUITE`] in `mode`.
pub fn run_case(name: &str, mode: Mode) -> Result<Vec<CaseResult>, String> {
    if !runs_in(name, mode) && SUITE.contains(&name) {
        return Err(format!(
            "validation case `{name}` runs only in the full mode (levee validate --full)"
        ));
    }
    let case = Case::load(name, mode)?;
    match name {
        "huppert" | "huppert_axisym" | "huppert_density" => {
            Ok(vec![huppert_similarity::run(&case)?])
        }
        "stage1" => Ok(vec![stage1_shape::run(&case)?]),
        "conservation" => conservation::run(&case, &Case::load("symmetry", mode)?),
        "conservation_axisym" => Ok(vec![conservation_axisym::run(&case)?]),
        "jacobian" => Ok(vec![analytic_jacobian::run(&case)?]),
        "bdf_vs_rk4" => Ok(vec![bdf_vs_rk4::run(&case)?]),
        "grid" | "grid_density_light" | "grid_density_heavy" => {
            Ok(vec![grid_convergence::run(&case)?])
        }
        "density_flux" => Ok(vec![density_flux::run(&case)?]),
        "density_one" => Ok(vec![density_one::run(&case)?]),
        "density_conservation" => Ok(vec![density_conservation::run(&case)?]),
        "regularisation" => Ok(vec![regularisation_sensitivity::run(&case)?]),
        "converged_alpha" => Ok(vec![converged_alpha::run(&case)?]),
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
