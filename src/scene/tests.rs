//! Unit tests of scene loading, overrides, the key table and validation.

use super::keys::KEYS;
use super::*;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn ov(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

fn with(overrides: &[&str]) -> Result<Scene, SceneError> {
    Scene::from_toml_str("", &ov(overrides))
}

/// Asserts that the overrides are rejected with a message naming `field`.
fn rejects(overrides: &[&str], field: &str) {
    match with(overrides) {
        Ok(s) => panic!("{overrides:?} accepted: {s:?}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(field),
                "{overrides:?}: {msg:?} lacks {field:?}"
            );
        }
    }
}

#[test]
fn default_toml_equals_default() {
    let parsed: Scene = toml::from_str(DEFAULT_SCENE_TOML).expect("default scene parses");
    assert_eq!(parsed, Scene::default());
    assert_eq!(Scene::default_scene(), Scene::default());
    Scene::default().validate().expect("default scene is valid");
    assert_eq!(Scene::default().cells(), 1904);
    assert!((Scene::default().dx() - 20.0 / 1904.0).abs() < 1e-15);
    // the default can estimate its own error (N divisible by 8 on a symmetric scene)
    let mut with_estimate = Scene::default();
    with_estimate.output.error_estimate = true;
    with_estimate
        .validate()
        .expect("the default scene takes output.error_estimate");
    assert_eq!(Scene::default().output_file(), PathBuf::from("figure2.h5"));
}

#[test]
fn empty_scene_is_default() {
    assert_eq!(with(&[]).unwrap(), Scene::default());
}

#[test]
fn paper_scene_parses() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/figure2-paper.toml");
    let s = Scene::from_file(&path, &[]).expect("figure2-paper.toml");
    let mut expected = Scene {
        name: "figure2-paper".into(),
        ..Scene::default()
    };
    expected.domain.dx = Some(0.004);
    expected.domain.mesh = MeshKind::Uniform;
    // the paper's classic minmod
    expected.regularisation.limiter_theta = 1.0;
    assert_eq!(s, expected);
    assert_eq!(s.cells(), 5000);
}

#[test]
fn to_toml_round_trips() {
    let mut s = Scene::default();
    assert_eq!(Scene::from_toml_str(&s.to_toml(), &[]).unwrap(), s);
    s.name = "x-1".into();
    s.t_end = 123.5;
    s.physics.alpha = 10.0;
    s.deposit.shape = Shape::Quartic;
    s.deposit.centre = -0.5;
    s.domain = Domain {
        geometry: crate::model::grid::Geometry::Planar,
        half_width: 5.0,
        cells: Some(1000),
        dx: None,
        symmetric: false,
        mirror: Mirror::Off,
        mesh: MeshKind::Moving,
        mesh_relax: 2e-3,
        mesh_liquid_fraction: 0.5,
        mesh_match: 1.5,
        mesh_relax_stretch: 0,
    };
    s.solver.method = Method::Rk4;
    s.output.file = Some(PathBuf::from("out/run.h5"));
    s.output.times = vec![0.5, 1.0, 100.0];
    s.output.per_decade = 0;
    s.output.trajectory = false;
    let text = s.to_toml();
    assert_eq!(Scene::from_toml_str(&text, &[]).unwrap(), s, "{text}");
    s.domain.dx = Some(0.01);
    let text = s.to_toml();
    assert_eq!(Scene::from_toml_str(&text, &[]).unwrap(), s, "{text}");
}

#[test]
fn known_keys_match_struct_fields() {
    let mut s = Scene::default();
    s.domain.cells = Some(5000);
    s.deposit.profile = Some("p.csv".into());
    s.output.file = Some("o.h5".into());
    let one = Some(1.0);
    s.physical = Some(crate::scene::dimensional::Physical {
        delta_rho: one,
        delta_rho_liquid: one,
        g: one,
        eta: one,
        b: one,
        m: one,
        bed_thickness: one,
        deposit_height: one,
        deposit_half_width: one,
        gamma: one,
        contact_angle: one,
        grain_diameter: one,
    });
    s.sweep = Some(crate::scene::sweep::Sweep::default());
    let table: toml::Table = toml::from_str(&s.to_toml()).unwrap();
    let mut from_serde = BTreeSet::new();
    for (k, v) in &table {
        match v.as_table() {
            Some(t) => from_serde.extend(t.keys().map(|kk| (k.clone(), kk.clone()))),
            None => {
                from_serde.insert((String::new(), k.clone()));
            }
        }
    }
    let listed: BTreeSet<(String, String)> = KEYS
        .iter()
        .map(|k| (k.section.to_string(), k.name.to_string()))
        .collect();
    assert_eq!(from_serde, listed);
}

#[test]
fn integers_accepted_for_floats() {
    let s = Scene::from_toml_str(
        "t_end = 100\n[physics]\nalpha = 10\nmu_s = 0\n[output]\ntimes = [1, 2.5, 3]\n",
        &[],
    )
    .unwrap();
    assert_eq!(s.t_end, 100.0);
    assert_eq!(s.physics.alpha, 10.0);
    assert_eq!(s.physics.mu_s, 0.0);
    assert_eq!(s.output.times, vec![1.0, 2.5, 3.0]);
    let s = with(&["t_end=100", "physics.alpha=10", "output.times=[1,2,3]"]).unwrap();
    assert_eq!(s.t_end, 100.0);
    assert_eq!(s.physics.alpha, 10.0);
    assert_eq!(s.output.times, vec![1.0, 2.0, 3.0]);
    let s = with(&["domain.dx = 0.01"]).unwrap();
    assert_eq!(s.cells(), 2000);
}

#[test]
fn overrides() {
    let s = with(&["deposit.shape=quartic"]).unwrap();
    assert_eq!(s.deposit.shape, Shape::Quartic);
    let s = with(&[
        "deposit.shape=\"parabola\"",
        "solver.method=rk4",
        "name=abc",
    ])
    .unwrap();
    assert_eq!(s.deposit.shape, Shape::Parabola);
    assert_eq!(s.solver.method, Method::Rk4);
    assert_eq!(s.name, "abc");
    assert_eq!(s.output_file(), PathBuf::from("abc.h5"));
    let s = with(&["regularisation.local_speed=spectral"]).unwrap();
    assert_eq!(s.regularisation.local_speed, LocalSpeed::Spectral);
    let s = with(&["output.trajectory=false", "solver.max_steps=5"]).unwrap();
    assert!(!s.output.trajectory);
    assert_eq!(s.solver.max_steps, 5);
    // Later overrides win.
    let s = with(&["physics.alpha=2", "physics.alpha=3"]).unwrap();
    assert_eq!(s.physics.alpha, 3.0);
    // Overrides beat the text.
    let s = Scene::from_toml_str("[physics]\nalpha = 5\n", &ov(&["physics.alpha=7"])).unwrap();
    assert_eq!(s.physics.alpha, 7.0);
}

#[test]
fn override_errors() {
    rejects(&["physics.alpah=1"], "physics.alpah");
    rejects(&["phyiscs.alpha=1"], "phyiscs");
    rejects(&["bogus=1"], "bogus");
    rejects(&["physics=1"], "physics");
    rejects(&["physics.alpha"], "physics.alpha");
    rejects(&["=3"], "=3");
    rejects(&["a.b.c=3"], "a.b.c");
    rejects(&["physics.alpha=abc"], "physics.alpha=abc");
    rejects(&["deposit.shape=circle"], "circle");
    rejects(&["regularisation.local_speed=diagonal"], "\"spectral\"");
    rejects(&["domain.cells=-4"], "domain.cells=-4");
    rejects(&["domain.cells=100.5"], "domain.cells");
    // The culprit is named even after valid overrides.
    match with(&["physics.alpha=2", "solver.rtol=x"]) {
        Err(SceneError::Override { spec, .. }) => assert_eq!(spec, "solver.rtol=x"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn toml_errors_name_origin_key_and_line() {
    let e = Scene::from_toml_str("[physics]\nalpha = \"x\"\n", &[]).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("<scene>:"), "{msg}");
    assert!(msg.contains("line 2"), "{msg}");
    let e = Scene::from_toml_str("[physics]\nalpah = 1\n", &[]).unwrap_err();
    assert!(e.to_string().contains("alpah"), "{e}");
    let e = Scene::from_toml_str("[nope]\n", &[]).unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
    let e = Scene::from_toml_str("t_end = = 3", &[]).unwrap_err();
    assert!(matches!(e, SceneError::Toml { .. }), "{e}");
    // A file error is reported as such even with overrides.
    let e = Scene::from_toml_str("[physics]\nalpha = \"x\"\n", &ov(&["t_end=5"])).unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
    let e = Scene::from_toml_str("[domain]\nfoo = 1\n", &[]).unwrap_err();
    assert!(e.to_string().contains("foo"), "{e}");
}

#[test]
fn validation_rules() {
    rejects(&["name=\"\""], "name");
    rejects(&["name=\"a b\""], "name");
    rejects(&["name=\"a/b\""], "name");
    rejects(&["t_end=0"], "t_end");
    rejects(&["t_end=nan"], "t_end");
    rejects(&["t_end=inf", "output.per_decade=0"], "t_end");
    rejects(&["physics.mu_s=-0.1"], "physics.mu_s");
    rejects(&["physics.mu_s=nan"], "physics.mu_s");
    rejects(&["physics.alpha=0"], "physics.alpha");
    rejects(&["physics.alpha=inf"], "physics.alpha");
    rejects(&["bed.thickness=0"], "bed.thickness");
    rejects(&["deposit.height=-1"], "deposit.height");
    rejects(&["deposit.half_width=0"], "deposit.half_width");
    rejects(&["deposit.centre=nan"], "deposit.centre");
    rejects(&["deposit.half_width=10"], "deposit.half_width");
    rejects(&["deposit.centre=9.5"], "deposit.half_width");
    rejects(&["domain.half_width=1"], "deposit.half_width");
    rejects(&["domain.half_width=-1"], "domain.half_width");
    rejects(&["domain.cells=6"], "domain.cells");
    rejects(&["domain.cells=5001"], "domain.cells");
    rejects(&["domain.cells=20000000"], "domain.cells");
    rejects(&["domain.dx=0"], "domain.dx");
    rejects(&["domain.dx=5"], "domain.dx");
    rejects(&["domain.dx=1e-7"], "domain.dx");
    rejects(&["domain.cells=4000", "domain.dx=0.008"], "domain.dx");
    rejects(&["regularisation.film=-1e-5"], "regularisation.film");
    rejects(&["regularisation.delta=0"], "regularisation.delta");
    rejects(&["solver.rtol=0"], "solver.rtol");
    rejects(&["solver.rtol=1"], "solver.rtol");
    rejects(&["solver.atol=0"], "solver.atol");
    rejects(&["solver.rk4_factor=-1"], "solver.rk4_factor");
    rejects(&["solver.max_steps=0"], "solver.max_steps");
    rejects(&["solver.pivot_threshold=0"], "solver.pivot_threshold");
    rejects(&["solver.pivot_threshold=1.5"], "solver.pivot_threshold");
    assert_eq!(
        with(&["solver.pivot_threshold=1"])
            .unwrap()
            .solver
            .pivot_threshold,
        1.0
    );
    rejects(&["solver.newton=\"exact\""], "solver.newton");
    rejects(&["output.times=[1, 0.5]"], "output.times[1]");
    rejects(&["output.times=[1, 1]"], "output.times[1]");
    rejects(&["output.times=[0]"], "output.times[0]");
    rejects(&["output.times=[1, nan]"], "output.times[1]");
    rejects(&["t_end=100", "output.times=[1, 200]"], "output.times[1]");
    rejects(&["output.t_min=0"], "output.t_min");
    rejects(&["output.per_decade=1000000"], "output.per_decade");
    rejects(&["output.file=\"\""], "output.file");
    rejects(
        &["deposit.profile=/nonexistent/profile.csv"],
        "deposit.profile",
    );
    rejects(
        &["deposit.profile=/nonexistent/profile.csv"],
        "/nonexistent/profile.csv",
    );

    // Messages carry the value and the range.
    let msg = with(&["physics.alpha=-1"]).unwrap_err().to_string();
    assert_eq!(msg, "physics.alpha = -1: must be a finite number > 0");

    // A programmatic scene without any grid size is rejected.
    let mut s = Scene::default();
    s.domain.dx = None;
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("domain.cells"));

    // Odd cells are fine without symmetry.
    let s = with(&["domain.cells=5001", "domain.symmetric=false"]).unwrap();
    assert_eq!(s.cells(), 5001);
}

#[test]
fn mirror_auto_true_false() {
    let m = |o: &[&str]| with(o).unwrap().domain.mirror;
    assert_eq!(Scene::default().domain.mirror, Mirror::Auto);
    assert_eq!(m(&["domain.mirror=\"auto\""]), Mirror::Auto);
    assert_eq!(m(&["domain.mirror=true"]), Mirror::On);
    assert_eq!(m(&["domain.mirror=false"]), Mirror::Off);
    rejects(&["domain.mirror=\"yes\""], "domain.mirror");
    rejects(&["domain.mirror=1"], "domain.mirror");
    // auto resolves per scene; true on an unsymmetric scene is an error, auto is not
    let half = |o: &[&str]| with(o).unwrap().solves_half_domain();
    assert!(half(&[]));
    assert!(!half(&["deposit.centre=0.5"]));
    assert!(!half(&["domain.symmetric=false", "domain.cells=999"]));
    assert!(!half(&["domain.geometry=\"axisymmetric\""]));
    assert!(!half(&["domain.mirror=false"]));
    rejects(
        &["domain.mirror=true", "deposit.centre=0.5"],
        "domain.mirror",
    );
    rejects(
        &["domain.mirror=true", "domain.geometry=\"axisymmetric\""],
        "domain.mirror",
    );
}

#[test]
fn odd_cell_count_from_dx() {
    // 20 / 0.0035 = 5714.29 -> 5714 cells (even): accepted, dx adjusted.
    let s = with(&["domain.dx=0.0035"]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.cells(), 5714);
    assert!((s.dx() - 20.0 / 5714.0).abs() < 1e-15);
    // 20 / 0.006 = 3333.3 -> 3333 cells (odd): rejected when symmetric.
    rejects(&["domain.dx=0.006"], "domain.dx");
    assert_eq!(
        with(&["domain.dx=0.006", "domain.symmetric=false"])
            .unwrap()
            .cells(),
        3333
    );
}

#[test]
fn cells_only_scene_gives_that_n() {
    let s = Scene::from_toml_str("[domain]\ncells = 1000\n", &[]).unwrap();
    assert_eq!(s.domain.cells, Some(1000));
    assert_eq!(s.domain.dx, None);
    assert_eq!(s.cells(), 1000);
    assert!((s.dx() - 0.02).abs() < 1e-15);
    // Overriding cells on a file that sets dx replaces dx ...
    let s = Scene::from_toml_str(DEFAULT_SCENE_TOML, &ov(&["domain.cells=2000"])).unwrap();
    assert_eq!(s.cells(), 2000);
    // ... and overriding dx on a file that sets cells replaces cells.
    let s = Scene::from_toml_str("[domain]\ncells = 1000\n", &ov(&["domain.dx=0.01"])).unwrap();
    assert_eq!(s.cells(), 2000);
    // Consistent cells and dx are accepted.
    let s = Scene::from_toml_str("[domain]\ncells = 5000\ndx = 0.004\n", &[]).unwrap();
    assert_eq!(s.cells(), 5000);
    // Inconsistent ones are not.
    let e = Scene::from_toml_str("[domain]\ncells = 1000\ndx = 0.004\n", &[]).unwrap_err();
    assert!(e.to_string().contains("domain.dx"), "{e}");
}

#[test]
fn output_times_merge() {
    let s = Scene::default();
    let times = s.output_times();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    assert!(times.windows(2).all(|w| w[1] - w[0] > REL_TOL * w[1].abs()));
    assert_eq!(times.last().copied(), Some(s.t_end));
    assert!(times.iter().all(|&t| t > 0.0 && t <= s.t_end));
    for t in &s.output.times {
        assert!(times.contains(t), "{t} missing from {times:?}");
    }
    // 71 decade points 0.01 .. 1e5 plus 4, 16, 50, 64, 5000.
    assert_eq!(times.len(), 71 + 5, "{times:?}");
    assert_eq!(times[0], 0.01);

    let s = with(&["output.per_decade=0", "output.times=[]", "t_end=3"]).unwrap();
    assert_eq!(s.output_times(), vec![3.0]);
    let s = with(&["output.per_decade=1", "output.times=[0.5]", "t_end=3"]).unwrap();
    assert_eq!(s.output_times(), vec![0.01, 0.1, 0.5, 1.0, 3.0]);
    // t_min beyond t_end: empty series.
    let s = with(&["output.t_min=10", "output.times=[]", "t_end=3"]).unwrap();
    assert_eq!(s.output_times(), vec![3.0]);
    // Unvalidated nonsense does not panic or loop.
    let mut s = Scene {
        t_end: f64::INFINITY,
        ..Scene::default()
    };
    s.output.t_min = f64::NAN;
    let _ = s.output_times();
    s.output.t_min = 1.0;
    s.output.per_decade = usize::MAX;
    s.t_end = 1.0 + 1e-12;
    assert!(s.output_times().len() <= MAX_LOG_OUTPUT_TIMES + 2);
}

#[test]
fn from_file_resolves_profile_and_reports_origin() {
    let dir = std::env::temp_dir().join(format!("levee-scene-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("p.csv"), "x,h\n0,1\n1,0\n").unwrap();
    let scene_path = dir.join("s.toml");
    std::fs::write(&scene_path, "[deposit]\nprofile = \"p.csv\"\n").unwrap();
    let s = Scene::from_file(&scene_path, &[]).unwrap();
    assert_eq!(s.deposit.profile, Some(dir.join("p.csv")));
    // A profile from an override is relative to the current directory.
    let e = Scene::from_file(&scene_path, &ov(&["deposit.profile=p.csv"])).unwrap_err();
    assert!(e.to_string().contains("deposit.profile"), "{e}");
    // Missing profile.
    std::fs::write(&scene_path, "[deposit]\nprofile = \"q.csv\"\n").unwrap();
    let e = Scene::from_file(&scene_path, &[]).unwrap_err();
    assert!(e.to_string().contains("deposit.profile"), "{e}");
    assert!(e.to_string().contains("q.csv"), "{e}");
    // Syntax errors name the file.
    std::fs::write(&scene_path, "t_end = \n").unwrap();
    let e = Scene::from_file(&scene_path, &[]).unwrap_err();
    assert!(
        e.to_string().starts_with(&scene_path.display().to_string()),
        "{e}"
    );
    // Missing file.
    let e = Scene::from_file(&dir.join("missing.toml"), &[]).unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }), "{e}");
    assert!(e.to_string().contains("missing.toml"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_panics_on_garbage() {
    let inputs = [
        "",
        "[",
        "name = 3",
        "t_end = -1e400",
        "[domain]\ncells = 99999999999999999999",
        "[domain]\ncells = 8\nsymmetric = \"yes\"",
        "[output]\ntimes = \"1,2\"",
        "[output]\ntimes = [1, \"a\"]",
        "physics = 1",
        "[[physics]]",
        "deposit.shape = 1",
    ];
    for text in inputs {
        let _ = Scene::from_toml_str(text, &[]);
        let _ = Scene::from_toml_str(text, &ov(&["physics.alpha=2"]));
    }
    let _ = Scene::from_toml_str("physics = 1", &ov(&["physics.alpha=2"])).unwrap_err();
}

#[test]
fn documented_default_is_the_default_scene_file() {
    // `levee scene > data/scenes/figure2.toml` regenerates the file from the key table.
    assert_eq!(documented_default(), DEFAULT_SCENE_TOML);
}

#[test]
fn table_ranges_cover_optional_sections() {
    rejects(&["sweep.mu_s=[0.1, -1]"], "sweep.mu_s[1]");
    rejects(&["sweep.alpha=[0]"], "sweep.alpha[0]");
    let physical = [
        "physical.delta_rho=1000",
        "physical.eta=20",
        "physical.b=1",
        "physical.m=4e-4",
        "physical.bed_thickness=1",
    ];
    let mut bad = physical.to_vec();
    bad.push("physical.contact_angle=200");
    rejects(&bad, "physical.contact_angle");
    rejects(&physical[1..], "physical.delta_rho");
    // an out-of-range value is reported as itself, not as the alpha derived from it
    let mut bad = physical.to_vec();
    bad.push("physical.eta=-1");
    rejects(&bad, "physical.eta");
    assert!(with(&physical).is_ok());
}

#[test]
fn default_output_times_follow_t_end() {
    // The default figure times are clipped at t_end: by override, left out, or as written in
    // the default scene.
    let s = with(&["t_end=5000"]).unwrap();
    assert_eq!(
        s.output.times,
        [0.01, 0.1, 1.0, 4.0, 16.0, 50.0, 64.0, 1000.0, 5000.0]
    );
    assert_eq!(s.output_times().last().copied(), Some(5000.0));
    let d = Scene::from_toml_str(DEFAULT_SCENE_TOML, &ov(&["t_end=5000"])).unwrap();
    assert_eq!(d.output.times, s.output.times);
    let s = Scene::from_toml_str("t_end = 3\n", &[]).unwrap();
    assert_eq!(s.output.times, [0.01, 0.1, 1.0]);
    let s = Scene::from_toml_str("t_end = 3\n[output]\nper_decade = 0\n", &[]).unwrap();
    assert_eq!(s.output_times(), [0.01, 0.1, 1.0, 3.0]);
    // A time the scene gives past t_end stays an error naming both numbers.
    let e = with(&["t_end=5000", "output.times=[1, 6000]"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("output.times[1]") && e.contains("6000"), "{e}");
    assert!(e.contains("t_end = 5000"), "{e}");
    let e = Scene::from_toml_str("t_end = 10\n[output]\ntimes = [20]\n", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("20") && e.contains("t_end = 10"), "{e}");
    // The resolved scene stores the clipped times and reads back the same.
    let s = with(&["t_end=50"]).unwrap();
    assert_eq!(Scene::from_toml_str(&s.to_toml(), &[]).unwrap(), s);
}

/// `solver.newton = "auto"` takes full Newton solves on the moving mesh only (on the uniform grid
/// they cost more time than they save, ARCHITECTURE.md "Design notes"); an explicit choice is kept.
#[test]
fn auto_newton_is_full_on_the_moving_mesh_only() {
    let scene = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scene::from_toml_str("", &sets).unwrap()
    };
    assert_eq!(scene(&[]).newton(), NewtonKind::Full);
    assert_eq!(
        scene(&["domain.mesh=\"uniform\""]).newton(),
        NewtonKind::Modified
    );
    assert_eq!(
        scene(&["domain.mesh=\"uniform\"", "solver.newton=\"full\""]).newton(),
        NewtonKind::Full
    );
    assert_eq!(
        scene(&["solver.newton=\"modified\""]).newton(),
        NewtonKind::Modified
    );
}

#[test]
fn stored_scene_without_the_limiter_key_is_the_classic_minmod() {
    let old = Scene::default()
        .to_toml()
        .replace("limiter_theta = 1.5\n", "");
    assert!(!old.contains("limiter_theta"));
    assert_eq!(
        Scene::from_stored(&old, &[])
            .unwrap()
            .regularisation
            .limiter_theta,
        1.0
    );
    let now = Scene::default().to_toml();
    assert_eq!(Scene::from_stored(&now, &[]).unwrap(), Scene::default());
}
