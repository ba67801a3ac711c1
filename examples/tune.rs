//! Scratch: BDF settings against step counts (not part of the public interface).
use levee::run::Setup;
use levee::scene::Scene;
use levee_solvers::{Bdf, BdfSettings, Integrator, NullObserver, Problem};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &args).unwrap();
    let mut setup = Setup::new(&scene).unwrap();
    if let Ok(l) = std::env::var("LIMITER") {
        use levee::physics::flux::Limiter;
        setup.model.flux.limiter = match l.as_str() {
            "va" => Limiter::VanAlbada,
            "none" => Limiter::None,
            _ => Limiter::Minmod,
        };
    }
    let y0 = setup.y0();
    let base = BdfSettings {
        rtol: scene.solver.rtol,
        atol: scene.solver.atol,
        ..BdfSettings::default()
    };
    let variants: Vec<(&str, BdfSettings)> = vec![("default", base)];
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
