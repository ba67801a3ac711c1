//! Scratch: BDF settings against step counts (not part of the public interface).
use levee::run::Setup;
use levee::scene::Scene;
use levee_solvers::{Bdf, BdfSettings, Integrator, NullObserver, Problem};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &args).unwrap();
    let setup = Setup::new(&scene).unwrap();
    let y0 = setup.y0();
    let base = BdfSettings {
        rtol: scene.solver.rtol,
        atol: scene.solver.atol,
        ..BdfSettings::default()
    };
    let j1 = BdfSettings {
        update_jacobian_after_steps: 1,
        update_rhs_jacobian_after_steps: 1,
        ..base
    };
    let variants: Vec<(&str, BdfSettings)> = vec![
        ("jac_every=1", j1),
        (
            "j1 tol=0.05",
            BdfSettings {
                newton_tolerance: 0.05,
                ..j1
            },
        ),
        (
            "j1 tol=0.5",
            BdfSettings {
                newton_tolerance: 0.5,
                ..j1
            },
        ),
        (
            "j1 iter=5",
            BdfSettings {
                max_newton_iterations: 5,
                ..j1
            },
        ),
        (
            "j1 pi=0.4",
            BdfSettings {
                pi_proportional: 0.4,
                ..j1
            },
        ),
        (
            "jac_every=3",
            BdfSettings {
                update_jacobian_after_steps: 3,
                update_rhs_jacobian_after_steps: 3,
                ..base
            },
        ),
        (
            "lu1 rhsjac2",
            BdfSettings {
                update_jacobian_after_steps: 1,
                update_rhs_jacobian_after_steps: 2,
                ..base
            },
        ),
    ];
    for (name, s) in variants {
        let out = Bdf::new(s).integrate(
            &Problem {
                system: &setup.model,
                y0: &y0,
                t0: 0.0,
                t_end: scene.t_end,
                output_times: &[],
            },
            &mut NullObserver,
        );
        let st = out.stats;
        println!(
            "{name:>16}: {} steps {} rej {} newton ({} fail) {} LU {} jac {:.2}s {}",
            st.steps,
            st.error_test_failures,
            st.newton_iterations,
            st.newton_failures,
            st.lu_factorisations,
            st.jacobian_evaluations,
            st.wall_seconds,
            out.status.tag()
        );
    }
}
