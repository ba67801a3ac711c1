//! The fast subset of the validation suite (coarse grids): fails if any measured error
//! crosses its bound in `validation/cases/*.toml` (`[fast.bounds]`).

use levee::validation::cases::{runs_in, MeshChoice, Mode, CASE_FILES};
use levee::validation::report::write_report;
use levee::validation::suite::{run_suite, ON_BOTH_MESHES};

#[test]
fn fast_validation_suite_meets_every_bound() {
    let mut log = |s: &str| eprintln!("{s}");
    let results = run_suite(Mode::Fast, &mut log).expect("every case runs");
    // every case file of the fast mode produced a result with every bound checked, and the
    // full-only ones (minutes of runs) did not run
    for (name, _) in CASE_FILES {
        if !runs_in(name, Mode::Fast) {
            assert!(
                results.iter().all(|r| r.name != name),
                "{name} ran in the fast mode"
            );
            continue;
        }
        let r = results
            .iter()
            .find(|r| r.name == name)
            .unwrap_or_else(|| panic!("no result for case {name}"));
        assert!(!r.checks().is_empty(), "{name}: no checks");
    }
    // ... and on the default mesh too, with the same bounds checked there
    for name in ON_BOTH_MESHES.iter().chain(&["symmetry"]) {
        let on_default = format!("{name}{}", MeshChoice::DEFAULT_SUFFIX);
        let r = results
            .iter()
            .find(|r| r.name == on_default)
            .unwrap_or_else(|| panic!("no result for case {name} on the default mesh"));
        let uniform = results.iter().find(|r| r.name == *name).unwrap();
        assert!(r.checks().len() >= uniform.checks().len(), "{on_default}");
    }
    let dir = std::env::temp_dir().join(format!("levee-validation-fast-{}", std::process::id()));
    let md = write_report(&dir, "REPORT.md", "fast", "", &results, &[]).expect("report written");
    assert!(md.contains("Huppert") && md.contains("Grid convergence"));
    assert!(md.contains("default mesh (moving)"));
    assert!(dir.join("huppert_moving.csv").exists());
    assert!(dir.join("huppert.csv").exists() && dir.join("report_metrics.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
    for r in &results {
        for (m, v) in &r.metrics {
            eprintln!("{}: {m} = {v:e}", r.name);
        }
    }
    let failures: Vec<String> = results.iter().flat_map(|r| r.failures()).collect();
    for r in results.iter().filter(|r| !r.failures().is_empty()) {
        eprintln!("{}", r.markdown());
    }
    assert!(
        failures.is_empty(),
        "bounds crossed:\n{}",
        failures.join("\n")
    );
}
