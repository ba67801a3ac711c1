//! Scratch: log every accepted step (t, h) of a scene to stdout as CSV.
use levee::run::{integrator, Setup};
use levee::scene::Scene;
use levee_solvers::{Observer, Problem, Statistics};
use std::ops::ControlFlow;

struct Log(u64);
impl Observer for Log {
    fn output(&mut self, _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn step(&mut self, t: f64, h: f64, _y: &[f64], s: &Statistics) -> ControlFlow<()> {
        self.0 += 1;
        println!(
            "{t:e},{h:e},{},{},{}",
            s.newton_failures, s.error_test_failures, s.lu_factorisations
        );
        ControlFlow::Continue(())
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &args).unwrap();
    let setup = Setup::new(&scene).unwrap();
    let y0 = setup.y0();
    let integ = integrator(&scene, setup.model.grid.dx);
    let out = integ.integrate(
        &Problem {
            system: &setup.model,
            y0: &y0,
            t0: 0.0,
            t_end: scene.t_end,
            output_times: &[],
        },
        &mut Log(0),
    );
    eprintln!("{:?} {:?}", out.status, out.stats);
}
