//! The headline numbers of a suite run, the summary table at the top of `REPORT.md`.

use super::report::{fmt_num, CaseResult};

/// The headline numbers of a suite run, as a markdown table (missing ones are skipped).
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
            s += &format!("| {label} (`{m}`) | {} |\n", fmt_num(v));
        }
    }
    for (m, v) in get("regularisation", "max_") {
        s += &format!("| Regularisation sensitivity (`{m}`) | {} |\n", fmt_num(v));
    }
    s
}
