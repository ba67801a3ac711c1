//! Solver levers (ARCHITECTURE.md, "Design notes"): the same scene through BDF variants, printing steps,
//! rejections, Newton iterations and failures, LU count, Jacobians and wall time.
//!
//! `cargo run --release --example levers -- [SECTION.KEY=VALUE ...]` (scene overrides of the
//! built-in scene, e.g. `domain.dx=0.02 'output.times=[]'`). Set `LIMITER=van_albada|none` to
//! replace the scene's generalised minmod (`regularisation.limiter_theta`).

use levee::model::physics::flux::Limiter;
use levee::run::Setup;
use levee::scene::Scene;
use levee_solvers::{Bdf, BdfSettings, Integrator, LinearSolverKind, NullObserver, Problem};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = match Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &args) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let mut setup = Setup::new(&scene).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    setup.discretisation.flux_mut().limiter = match std::env::var("LIMITER").as_deref() {
        Ok("van_albada") => Limiter::VanAlbada,
        Ok("none") => Limiter::None,
        _ => setup.discretisation.flux_mut().limiter,
    };
    let y0 = setup.y0();
    let base = BdfSettings {
        rtol: scene.solver.rtol,
        atol: scene.solver.atol,
        ..BdfSettings::default()
    };
    let variants: Vec<(&str, BdfSettings)> = vec![
        ("levee default", base),
        (
            "diffsol refresh (20/50)",
            BdfSettings {
                update_jacobian_after_steps: 20,
                update_rhs_jacobian_after_steps: 50,
                ..base
            },
        ),
        (
            "sparse LU",
            BdfSettings {
                linear_solver: LinearSolverKind::SparseLu,
                ..base
            },
        ),
        (
            "Newton tol 0.05",
            BdfSettings {
                newton_tolerance: 0.05,
                ..base
            },
        ),
        (
            "PI control 0.4",
            BdfSettings {
                pi_proportional: 0.4,
                ..base
            },
        ),
    ];
    for (name, s) in variants {
        let out = Bdf::new(s).integrate(
            &Problem {
                system: setup.system(),
                y0: &y0,
                t0: 0.0,
                t_end: scene.t_end,
                output_times: &[],
            },
            &mut NullObserver,
        );
        let st = out.stats;
        println!(
            "{name:>24}: {} steps, {} rejected, {} Newton ({} failures), {} LU, {} Jacobians, {:.2} s, {}",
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
