//! The headline numbers of a suite run, the summary table at the top of `REPORT.md`: each on
//! the uniform grid and on the default mesh side by side.

use super::cases::MeshChoice;
use super::report::{fmt_num, CaseResult};
use super::suite::ON_BOTH_MESHES;

/// Why a case has no default-mesh column (see [`ON_BOTH_MESHES`]).
fn uniform_only(case: &str) -> &'static str {
    match case {
        "huppert_axisym" | "conservation_axisym" => {
            "uniform grid only (the axisymmetric model runs on it only)"
        }
        "jacobian" => "not in the suite (the moving mesh's Jacobian: tests/moving_mesh.rs)",
        "bdf_vs_rk4" => "uniform grid only (RK4 runs on it only)",
        _ => "not run",
    }
}

/// The headline numbers of a suite run, as a markdown table with a column per mesh (rows
/// missing on both are skipped; a value missing on one mesh is "—").
pub fn summary_table(results: &[CaseResult]) -> String {
    let get = |case: &str, pre: &str| -> Vec<(String, f64)> {
        results
            .iter()
            .filter(|r| r.name == case)
            .flat_map(|r| r.metrics.iter())
            .filter(|(m, _)| m.starts_with(pre))
            .cloned()
            .collect()
    };
    let mut s = String::from(
        "## Summary\n\n| quantity | uniform grid | default mesh (moving) |\n|---|---|---|\n",
    );
    let cell = |v: Option<f64>| v.map_or("—".to_string(), fmt_num);
    let mut row = |case: &str, pre: &str, label: &str| {
        let uniform = get(case, pre);
        let both = ON_BOTH_MESHES.contains(&case) || case == "symmetry";
        let moving = if both {
            get(&format!("{case}{}", MeshChoice::DEFAULT_SUFFIX), pre)
        } else {
            vec![]
        };
        let mut names: Vec<&String> = uniform.iter().map(|(m, _)| m).collect();
        for (m, _) in &moving {
            if !names.contains(&m) {
                names.push(m);
            }
        }
        let find = |v: &[(String, f64)], m: &str| v.iter().find(|(n, _)| n == m).map(|p| p.1);
        for m in names {
            let other = if both {
                cell(find(&moving, m))
            } else {
                uniform_only(case).to_string()
            };
            s += &format!(
                "| {label} (`{m}`) | {} | {other} |\n",
                cell(find(&uniform, m))
            );
        }
    };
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
        row(case, pre, label);
    }
    row("regularisation", "max_", "Regularisation sensitivity");
    s
}
