//! The diagnostics (volumes, levee front, yielded band), the domain-end warning, the
//! stage and physical attributes of a run file, and the plots.

use levee::analysis::diagnostics::{edge_warning, DiagnosticParams, Diagnostics, DIAGNOSTICS};
use levee::model::grid::{Geometry, Grid};
use levee::output::RunFile;
use levee::run::{run_scene, RunOptions};
use levee::scene::Scene;

fn params(mu_s: f64) -> DiagnosticParams {
    DiagnosticParams {
        centre: 0.0,
        film: 1e-5,
        deposit_volume: 1.0,
        mu_s,
        bed: 1.0,
    }
}

/// A pond between two crests of height 1.2 at x = ±2, liquid filling |x| < 2 up to
/// H = 1.3 (above the spill level 1.2), a film patch of 0.01 outside at 3 < |x| < 4.
fn pond(grid: &Grid) -> (Vec<f64>, Vec<f64>) {
    let h_l: Vec<f64> = grid
        .x
        .iter()
        .map(|&x: &f64| {
            1.0 + 0.2 * (1.0 - (x.abs() - 2.0).abs()).max(0.0)
                - 0.3 * (1.0 - x.abs() / 2.0).max(0.0)
        })
        .collect();
    let h_u: Vec<f64> = grid
        .x
        .iter()
        .zip(&h_l)
        .map(|(&x, &hl)| {
            let pond = if x.abs() < 2.0 {
                (1.3 - hl).max(0.0)
            } else {
                0.0
            };
            let film = if (3.0..4.0).contains(&x.abs()) {
                0.01
            } else {
                0.0
            };
            1e-5 + pond + film
        })
        .collect();
    (h_u, h_l)
}

#[test]
fn volumes_of_a_pond() {
    let grid = Grid::new(10.0, 4000);
    let (h_u, h_l) = pond(&grid);
    let d = Diagnostics::compute(&grid, &h_u, &h_l, &params(0.25));
    // exact integrals of the construction
    let n = grid.cells();
    let (mut inside, mut below) = (0.0, 0.0);
    for j in 0..n {
        let x: f64 = grid.x[j];
        if x.abs() <= 2.0 + 1e-9 {
            let liq = h_u[j] - 1e-5;
            inside += liq;
            below += (1.2 - h_l[j]).clamp(0.0, liq);
        }
    }
    inside *= grid.dx;
    below *= grid.dx;
    assert!((d.inside_crests - inside).abs() < 5e-3, "{d:?} vs {inside}");
    assert!((d.below_spill - below).abs() < 5e-3, "{d:?} vs {below}");
    assert!(d.below_spill < d.inside_crests - 0.1, "{d:?}");
    assert_eq!(d.trapped_fraction, d.below_spill);
    // film patches: 2 x 1 x 0.01
    assert!((d.outside_crests - 0.02).abs() < 1e-3, "{d:?}");
    assert!((d.crest_height - 1.2).abs() < 1e-3, "{d:?}");
    assert!((d.liquid_extent - 4.0).abs() < 0.01, "{d:?}");
    // h_l differs from 1 for |x| < 3
    assert!((d.x_c - 3.0).abs() < 0.01, "{d:?}");
    assert!((d.x_f - 2.0).abs() < 1e-12);
    assert!(Diagnostics::compute(&grid, &h_u, &h_l, &params(0.0))
        .x_f
        .is_nan());
    assert_eq!(d.values().len(), DIAGNOSTICS.len());
}

#[test]
fn yielded_band_is_steep_slope_below_liquid() {
    let grid = Grid::new(10.0, 2000);
    // liquid slab on |x| < 2 whose surface slopes at 0.5 for 1 < |x| < 2, flat inside
    let h_l = vec![1.0; grid.cells()];
    let h_u: Vec<f64> = grid
        .x
        .iter()
        .map(|&x: &f64| {
            1e-5 + if x.abs() < 2.0 {
                1.0 - 0.5 * (x.abs() - 1.0).max(0.0)
            } else {
                0.0
            }
        })
        .collect();
    let d = Diagnostics::compute(&grid, &h_u, &h_l, &params(0.25));
    assert!((d.yielded_length - 2.0).abs() < 0.03, "{d:?}");
    // steeper yield gradient: nothing yields
    let d = Diagnostics::compute(&grid, &h_u, &h_l, &params(0.6));
    assert_eq!(d.yielded_length, 0.0);
}

#[test]
fn edge_warning_fires_near_the_ends_only() {
    let p = params(0.25);
    let mut h_u = vec![1e-5; 100];
    let mut h_l = vec![1.0; 100];
    assert!(edge_warning(&h_u, &h_l, &p, Geometry::Planar).is_none());
    h_u[97] = 0.1;
    assert!(edge_warning(&h_u, &h_l, &p, Geometry::Planar)
        .unwrap()
        .contains("liquid"));
    h_u[97] = 1e-5;
    h_l[2] = 1.01;
    let w = edge_warning(&h_u, &h_l, &p, Geometry::Planar).unwrap();
    assert!(w.contains("granular") && !w.contains("liquid"), "{w}");
    h_l[2] = 1.0;
    h_u[50] = 5.0;
    h_l[50] = 0.5;
    assert!(edge_warning(&h_u, &h_l, &p, Geometry::Planar).is_none());
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("levee-diag-{}-{name}", std::process::id()))
}

/// A short stage-1 run writes every diagnostic with its units, the stage attributes and an
/// empty warnings attribute; the levee front moves out towards x_f (fig 3d); a small domain
/// triggers the warning; `levee plot` makes a PNG of it.
#[test]
fn run_file_has_diagnostics_warnings_and_plots() {
    let path = temp("run.h5");
    let ov: Vec<String> = [
        "t_end=0.1",
        "output.times=[0.01, 0.1]",
        "output.per_decade=5",
        "output.t_min=0.001",
        "domain.dx=0.02",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let scene = Scene::from_toml_str(levee::scene::DEFAULT_SCENE_TOML, &ov).unwrap();
    let opts = RunOptions {
        output: Some(path.clone()),
        force: true,
        ..RunOptions::default()
    };
    let s = run_scene(&scene, &opts).unwrap();
    assert!(s.status.is_completed());
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let run = RunFile::open(&path).unwrap();
    let names: Vec<&str> = run.diagnostics.iter().map(|(n, _)| n.as_str()).collect();
    let expected: Vec<&str> = DIAGNOSTICS.iter().map(|d| d.0).collect();
    assert_eq!(names, expected);
    let col = |n: &str| &run.diagnostics.iter().find(|(m, _)| m == n).unwrap().1;
    let x_c = col("x_c");
    // deposit edge at 1; the levee front moves out, not beyond x_f = 2 by much
    assert!(x_c[0] <= 1.0 && *x_c.last().unwrap() > 1.2, "{x_c:?}");
    assert!(*x_c.last().unwrap() < 2.6, "{x_c:?}");
    assert!((col("x_f")[0] - 2.0).abs() < 1e-3);
    assert!(run.solver.iter().any(|(k, _)| k == "stage_t_12"));
    let f = hdf5::File::open(&path).unwrap();
    let w: hdf5::types::VarLenUnicode = f.attr("warnings").unwrap().read_scalar().unwrap();
    assert_eq!(w.as_str(), "");
    let units: hdf5::types::VarLenUnicode = f
        .dataset("diagnostics/yielded_length")
        .unwrap()
        .attr("units")
        .unwrap()
        .read_scalar()
        .unwrap();
    assert_eq!(units.as_str(), "L");
    drop(f);

    let png = temp("run.png");
    levee::commands::plot::plot_run(&path, &[0.0, 0.1], &png).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000,
        "{}",
        bytes.len()
    );

    // The animation has one frame per output row, each showing the liquid.
    let gif_path = temp("run.gif");
    let rows = RunFile::open(&path).unwrap().times.len();
    let frames = levee::commands::animate::animate_run(&path, &gif_path, true).unwrap();
    assert_eq!(frames, rows);
    let mut opts_gif = gif::DecodeOptions::new();
    opts_gif.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = opts_gif
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    let mut decoded = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let blue = frame
            .buffer
            .chunks(4)
            .any(|p| (p[0] as i32 - 70).abs() < 25 && (p[1] as i32 - 120).abs() < 25 && p[2] > 170);
        assert!(blue, "frame {decoded} shows no liquid");
        decoded += 1;
    }
    assert_eq!(decoded, rows);
    let _ = std::fs::remove_file(&gif_path);

    // a domain too small for the deposit: warning in the summary and the file
    let mut small = scene.clone();
    small.domain.half_width = 1.2;
    small.domain.dx = Some(0.02);
    let s = run_scene(&small, &opts).unwrap();
    // (on the moving mesh, the default, the front also reaches the mesh's wall guard)
    assert!(
        s.warnings.iter().any(|w| w.contains("domain is too small")),
        "{:?}",
        s.warnings
    );
    assert!(s.report().contains("domain is too small"));
    let f = hdf5::File::open(&path).unwrap();
    let w: hdf5::types::VarLenUnicode = f.attr("warnings").unwrap().read_scalar().unwrap();
    assert!(w.as_str().contains("too small"), "{}", w.as_str());
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_file(&png);
}

/// §4: the shipped sulphide scene derives alpha ≈ 0.1 and T_g ≈ 0.6 ms, reports the
/// capillary entry thickness ≈ 0.64 m, and stores them with the times in seconds.
#[test]
fn sulphide_scene_dimensional_mode() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/sulphide.toml");
    let ov = vec!["t_end=0.01".to_string(), "output.times=[0.01]".to_string()];
    let scene = Scene::from_file(&file, &ov).unwrap();
    assert!(
        (scene.physics.alpha - 0.099).abs() < 1e-3,
        "{}",
        scene.physics.alpha
    );
    assert_eq!(scene.deposit.height, 0.5);
    let d = scene.physical.as_ref().unwrap().derive();
    assert!((d.t_g - 6.06e-4).abs() < 1e-6, "{d:?}");
    assert!((d.entry_thickness.unwrap() - 0.636).abs() < 0.005, "{d:?}");
    let path = temp("sulphide.h5");
    let s = run_scene(
        &scene,
        &RunOptions {
            output: Some(path.clone()),
            force: true,
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert!(s.report().contains("T_g = 6.0578e-4 s"), "{}", s.report());
    assert!(s.report().contains("capillary entry thickness"));
    let f = hdf5::File::open(&path).unwrap();
    let g = f.group("physical").unwrap();
    let t_g: f64 = g.attr("T_g_seconds").unwrap().read_scalar().unwrap();
    assert!((t_g - d.t_g).abs() < 1e-15);
    let secs = g.dataset("t_seconds").unwrap().read_raw::<f64>().unwrap();
    let t = f
        .dataset("diagnostics/t")
        .unwrap()
        .read_raw::<f64>()
        .unwrap();
    assert_eq!(secs.len(), t.len());
    assert!((secs.last().unwrap() - 0.01 * t_g).abs() < 1e-15);
    // a missing required physical parameter names the field
    let e = Scene::from_file(&file, &["physical.eta=-1".to_string()]).unwrap_err();
    assert!(e.to_string().contains("physical.eta"), "{e}");
    let _ = std::fs::remove_file(&path);
}

/// The figure scenes all load, and the fig 7 / 8a sweeps have the documented members.
#[test]
fn figure_scenes_load() {
    for (file, text) in levee::commands::figures::FIGURE_SCENES {
        let s = Scene::from_toml_str(text, &[]).unwrap_or_else(|e| panic!("{file}: {e}"));
        let on_disk = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("data/scenes/paper")
            .join(file);
        assert_eq!(Scene::from_file(&on_disk, &[]).unwrap(), s, "{file}");
        assert_eq!(s.name, file.trim_end_matches(".toml"));
    }
    let fig8a = Scene::from_toml_str(levee::commands::figures::FIGURE_SCENES[6].1, &[]).unwrap();
    let m = levee::commands::sweep::members(&fig8a);
    assert_eq!(m.len(), 36);
    assert!((fig8a.dx() - 0.02).abs() < 1e-12);
}
