//! Steps per decade of time for a scene (diagnosing where a run's steps go).
//! `cargo run --release --example step_log -- SCENE.toml [--set k=v]...`
mod common;

use levee::run::Setup;
use levee_solvers::{Observer, Statistics};
use std::ops::ControlFlow;

struct Log(Vec<(f64, f64, u64)>, Vec<(f64, Vec<f64>)>, f64);
impl Observer for Log {
    fn output(&mut self, _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn step(&mut self, t: f64, h: f64, y: &[f64], s: &Statistics) -> ControlFlow<()> {
        self.0.push((t, h, s.newton_failures));
        if s.steps.is_multiple_of(500) {
            eprintln!(
                "step {} t {t:.3e} h {h:.2e} Newton failures {}",
                s.steps, s.newton_failures
            );
        }
        if t >= self.2 {
            self.1.push((t, y.to_vec()));
            self.2 = t * 10f64.sqrt();
        }
        ControlFlow::Continue(())
    }
}

fn main() {
    let scene = common::scene_from_args();
    let setup = Setup::new(&scene).unwrap();
    let mut log = Log(Vec::new(), Vec::new(), 1e-6);
    let out = setup.integrate(&scene, &[], &mut log);
    println!(
        "{} steps, {:.2} s, status {}",
        out.stats.steps, out.stats.wall_seconds, out.status
    );
    for (t, y) in &log.1 {
        if let Some(x) = setup.mesh_nodes(y) {
            let k = *setup
                .discretisation
                .moving()
                .unwrap()
                .knots()
                .last()
                .unwrap();
            let full = setup.expand(y);
            let (hu, _) = levee::model::UniformModel::unpack(&full);
            let ext = hu.iter().rposition(|&h| h > 1e-3).unwrap_or(0);
            let g = &setup.grid;
            println!("t {t:.2e}: knot x = {:.4}, widths behind/ahead {:.4} {:.4}, min width {:.2e}, h_u > 1e-3 up to x = {:.3}",
                x[k], x[k] - x[k - 1], x[k + 1] - x[k],
                x.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min), g.x[ext]);
        }
    }
    let mut lo = 1e-8;
    while lo < scene.t_end {
        let hi = lo * 10.0;
        let sel: Vec<_> = log
            .0
            .iter()
            .filter(|(t, _, _)| *t > lo && *t <= hi)
            .collect();
        if !sel.is_empty() {
            let nf = sel.last().unwrap().2 - sel.first().unwrap().2;
            println!(
                "t in ({lo:.0e}, {hi:.0e}]: {:6} steps, Newton failures {nf:5}, median h/t {:.2e}",
                sel.len(),
                {
                    let mut r: Vec<f64> = sel.iter().map(|(t, h, _)| h / t).collect();
                    r.sort_by(f64::total_cmp);
                    r[r.len() / 2]
                }
            );
        }
        lo = hi;
    }
}
