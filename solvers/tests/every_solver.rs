//! Every sample problem through every integrator.

use levee_solvers::samples::{Decay, Heat};
use levee_solvers::sdirk::{Sdirk, SdirkSettings};
use levee_solvers::{Bdf, BdfSettings, Integrator, Problem, Recorder, Rk4, Status};

fn max_err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn integrators(dt: f64) -> Vec<Box<dyn Integrator>> {
    let settings = BdfSettings {
        rtol: 1e-8,
        atol: 1e-10,
        ..BdfSettings::default()
    };
    let sdirk = SdirkSettings {
        rtol: 1e-8,
        atol: 1e-10,
        ..SdirkSettings::default()
    };
    vec![
        Box::new(Bdf::new(settings)),
        Box::new(Rk4::new(dt)),
        Box::new(Sdirk::tr_bdf2(sdirk)),
        Box::new(Sdirk::esdirk34(sdirk)),
    ]
}

#[test]
fn decay_matches_exact_solution_at_every_output() {
    let sys = Decay {
        lambda: vec![0.5, 1.0, 3.0],
    };
    let y0 = [1.0, 2.0, -1.0];
    let times = [0.1, 0.5, 1.0, 2.0];
    for integ in integrators(1e-3) {
        let mut rec = Recorder::default();
        let p = Problem {
            system: &sys,
            y0: &y0,
            t0: 0.0,
            t_end: 2.0,
            output_times: &times,
        };
        let out = integ.integrate(&p, &mut rec);
        assert_eq!(out.status, Status::Completed, "{}", integ.name());
        assert_eq!(rec.times, times, "{}", integ.name());
        assert_eq!(out.t, 2.0, "{} must hit t_end exactly", integ.name());
        for (t, y) in rec.times.iter().zip(&rec.states) {
            let e = max_err(y, &sys.exact(&y0, *t));
            assert!(e < 1e-6, "{} at t = {t}: error {e}", integ.name());
        }
    }
}

#[test]
fn heat_equation_conserves_mass_and_matches_modes() {
    let sys = Heat {
        n: 50,
        diffusivity: 1.0,
    };
    let y0 = sys.initial(1);
    let times = [0.01, 0.05];
    let dt = 0.25 / (50.0 * 50.0);
    for integ in integrators(dt) {
        let mut rec = Recorder::default();
        let p = Problem {
            system: &sys,
            y0: &y0,
            t0: 0.0,
            t_end: 0.05,
            output_times: &times,
        };
        let out = integ.integrate(&p, &mut rec);
        assert_eq!(out.status, Status::Completed, "{}", integ.name());
        let e = max_err(&out.y, &sys.exact(1, 0.05));
        assert!(e < 1e-5, "{}: error {e}", integ.name());
        let m0: f64 = y0.iter().sum();
        let m1: f64 = out.y.iter().sum();
        assert!(((m1 - m0) / m0).abs() < 1e-13, "{}: mass", integ.name());
    }
}

#[test]
fn bdf_is_cheap_on_stiff_decay() {
    // λ spans 1e0..1e6: explicit methods would need ~1e6 steps; BDF needs few hundred.
    let sys = Decay {
        lambda: vec![1.0, 1e3, 1e6],
    };
    let y0 = [1.0, 1.0, 1.0];
    let mut rec = Recorder::default();
    let p = Problem {
        system: &sys,
        y0: &y0,
        t0: 0.0,
        t_end: 10.0,
        output_times: &[10.0],
    };
    let out = Bdf::default().integrate(&p, &mut rec);
    assert_eq!(out.status, Status::Completed);
    assert!(out.stats.steps < 2000, "steps {}", out.stats.steps);
    assert!(out.stats.lu_factorisations > 0 && out.stats.jacobian_evaluations > 0);
    assert!((out.y[0] - (-10.0f64).exp()).abs() < 1e-6);
}

#[test]
fn step_budget_exhaustion_is_a_status_not_a_panic() {
    let sys = Decay { lambda: vec![1.0] };
    let p = Problem {
        system: &sys,
        y0: &[1.0],
        t0: 0.0,
        t_end: 100.0,
        output_times: &[],
    };
    let settings = BdfSettings {
        max_steps: 5,
        ..BdfSettings::default()
    };
    let out = Bdf::new(settings).integrate(&p, &mut Recorder::default());
    assert!(
        matches!(out.status, Status::TooManySteps { limit: 5, .. }),
        "{:?}",
        out.status
    );
    let info = out.status.info().unwrap();
    assert!(info.t > 0.0 && info.t < 100.0 && info.h > 0.0);
    let mut rk = Rk4::new(0.1);
    rk.max_steps = 3;
    let out = rk.integrate(&p, &mut Recorder::default());
    assert!(matches!(out.status, Status::TooManySteps { limit: 3, .. }));
}

#[test]
fn invalid_problems_are_rejected_before_stepping() {
    let sys = Decay { lambda: vec![1.0] };
    let bad = Problem {
        system: &sys,
        y0: &[1.0, 2.0],
        t0: 0.0,
        t_end: 1.0,
        output_times: &[],
    };
    for integ in integrators(0.1) {
        let out = integ.integrate(&bad, &mut Recorder::default());
        assert!(matches!(out.status, Status::InvalidProblem(_)));
    }
}

/// The banded and the general sparse LU give the same BDF solve (same steps, same answer).
#[test]
fn banded_and_sparse_lu_agree() {
    let sys = Heat {
        n: 64,
        diffusivity: 1.0,
    };
    let y0 = sys.initial(2);
    let p = Problem {
        system: &sys,
        y0: &y0,
        t0: 0.0,
        t_end: 0.02,
        output_times: &[],
    };
    let run = |kind| {
        Bdf::new(BdfSettings {
            linear_solver: kind,
            ..BdfSettings::default()
        })
        .integrate(&p, &mut Recorder::default())
    };
    let a = run(levee_solvers::LinearSolverKind::Banded);
    let b = run(levee_solvers::LinearSolverKind::SparseLu);
    assert!(a.status.is_completed() && b.status.is_completed());
    assert_eq!(a.stats.steps, b.stats.steps);
    let d = max_err(&a.y, &b.y);
    assert!(d < 1e-12, "banded vs sparse: {d:e}");
}

/// Stiff modes that switch on one after another: BDF's modified Newton diverges at each switch
/// and the step is cut again and again; with `newton_refresh` the full Newton solve takes the
/// switch in its stride. Both reach the exact held states.
#[test]
fn full_newton_solves_take_switching_stiff_modes_without_cutting_the_step() {
    use levee_solvers::samples::SwitchingRelaxation;
    let sys = SwitchingRelaxation {
        drive: (0..20).map(|i| 1.0 + 0.37 * i as f64).collect(),
        rate: 1e6,
        delta: 1e-10,
    };
    let y0 = vec![0.0; 20];
    let run = |refresh: Option<f64>| {
        let bdf = Bdf::new(BdfSettings {
            newton_refresh: refresh,
            ..BdfSettings::default()
        });
        let out = bdf.integrate(
            &Problem {
                system: &sys,
                y0: &y0,
                t0: 0.0,
                t_end: 3.0,
                output_times: &[],
            },
            &mut levee_solvers::NullObserver,
        );
        assert!(out.status.is_completed(), "{refresh:?}: {}", out.status);
        let e = max_err(&out.y, &sys.steady());
        assert!(e < 1e-6, "{refresh:?}: error {e:e}");
        out.stats
    };
    let (modified, full) = (run(None), run(Some(0.3)));
    eprintln!(
        "modified: {} steps, {} Newton failures; full: {} steps, {} failures, {} inner solves",
        modified.steps,
        modified.newton_failures,
        full.steps,
        full.newton_failures,
        full.inner_newton_solves
    );
    assert!(full.inner_newton_solves > 0);
    assert!(
        full.newton_failures * 3 <= modified.newton_failures && full.steps < modified.steps,
        "modified: {} steps, {} Newton failures; full: {} steps, {} failures",
        modified.steps,
        modified.newton_failures,
        full.steps,
        full.newton_failures
    );
}
