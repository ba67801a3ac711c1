//! A loose error tolerance must not make the solve dearer than the default one.
//!
//! Before Newton iterates were converged to a fraction of the yield switch (`switch_scale`),
//! rtol = 1e-3 took 15 times the steps of rtol = 1e-6 (Newton failures on every few steps:
//! iterates only as accurate as rtol scattered the surface slope across the √δ transition).

use levee::run::solve_in_memory;
use levee::validation::scene_with;

fn steps(rtol: f64) -> (u64, u64) {
    let set = [
        "domain.dx=0.04".to_string(),
        "t_end=100".into(),
        "output.times=[]".into(),
        format!("solver.rtol={rtol}"),
        format!("solver.atol={}", rtol / 100.0),
    ];
    let scene = scene_with(&set).unwrap();
    let (_, outcome, _) = solve_in_memory(&scene).unwrap();
    assert!(outcome.status.is_completed(), "{:?}", outcome.status);
    (outcome.stats.steps, outcome.stats.newton_failures)
}

#[test]
fn loose_tolerance_takes_fewer_steps_than_the_default() {
    let (loose, loose_nf) = steps(1e-3);
    let (default, default_nf) = steps(1e-6);
    eprintln!("rtol 1e-3: {loose} steps ({loose_nf} Newton failures); rtol 1e-6: {default} ({default_nf})");
    assert!(
        loose <= default,
        "rtol 1e-3: {loose} steps, rtol 1e-6: {default}"
    );
    assert!(
        loose_nf <= default_nf + loose / 2,
        "{loose_nf} Newton failures in {loose} steps"
    );
}
