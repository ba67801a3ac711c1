//! Property-based fuzzing of the scene parser and validator. Whatever the text or the
//! overrides, loading a scene never panics; a scene that loads is valid, round-trips through
//! TOML, has a sane grid and output times, and builds its initial state without panicking.

use levee::run::Setup;
use levee::scene::{Scene, MAX_CELLS, MIN_CELLS};
use proptest::prelude::*;

/// Every key of the format, plus a few that do not exist.
const KEYS: &[(&str, &str)] = &[
    ("", "name"),
    ("", "t_end"),
    ("", "bogus"),
    ("physics", "mu_s"),
    ("physics", "alpha"),
    ("physics", "alpah"),
    ("bed", "thickness"),
    ("deposit", "shape"),
    ("deposit", "height"),
    ("deposit", "half_width"),
    ("deposit", "centre"),
    ("deposit", "profile"),
    ("domain", "half_width"),
    ("domain", "cells"),
    ("domain", "dx"),
    ("domain", "symmetric"),
    ("regularisation", "film"),
    ("regularisation", "delta"),
    ("solver", "method"),
    ("solver", "rtol"),
    ("solver", "atol"),
    ("solver", "rk4_factor"),
    ("solver", "max_steps"),
    ("output", "file"),
    ("output", "times"),
    ("output", "per_decade"),
    ("output", "t_min"),
    ("output", "trajectory"),
    ("output", "checkpoint_steps"),
    ("output", "checkpoint_seconds"),
    ("nosuch", "key"),
];

/// A TOML value literal of any type, biased towards the edge cases.
fn value() -> impl Strategy<Value = String> {
    let float = prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("0.0".to_string()),
        Just("-0.0".to_string()),
        Just("1e308".to_string()),
        Just("5e-324".to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        (-20.0..20.0f64).prop_map(|v| format!("{v:?}")),
        (1e-12..1.0f64).prop_map(|v| format!("{v:e}")),
    ];
    let int = prop_oneof![
        Just("0".to_string()),
        Just("8".to_string()),
        Just("9223372036854775807".to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        (0..5000i64).prop_map(|v| v.to_string()),
    ];
    let string = prop_oneof![
        Just("\"\"".to_string()),
        Just("\"triangle\"".to_string()),
        Just("\"quartic\"".to_string()),
        Just("\"rk4\"".to_string()),
        Just("\"bdf\"".to_string()),
        Just("\"/nonexistent.csv\"".to_string()),
        "[a-z0-9 ./_-]{0,12}".prop_map(|s| format!("{s:?}")),
    ];
    let scalar = prop_oneof![
        float,
        int,
        string,
        any::<bool>().prop_map(|b| b.to_string())
    ];
    prop_oneof![
        4 => scalar.clone(),
        1 => prop::collection::vec(scalar, 0..5).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => Just("{ a = 1 }".to_string()),
    ]
}

/// A scene text: a random selection of keys with random values, grouped into sections.
fn scene_text() -> impl Strategy<Value = String> {
    prop::collection::vec((0..KEYS.len(), value()), 0..10).prop_map(|pairs| {
        let mut top = String::new();
        let mut sections: Vec<(&str, String)> = Vec::new();
        let mut seen = std::collections::BTreeSet::new();
        for (k, v) in pairs {
            let (section, key) = KEYS[k];
            if !seen.insert((section, key)) {
                continue; // duplicate keys are a (tested) syntax error; keep most texts valid TOML
            }
            if section.is_empty() {
                top += &format!("{key} = {v}\n");
            } else {
                match sections.iter_mut().find(|(s, _)| *s == section) {
                    Some((_, body)) => *body += &format!("{key} = {v}\n"),
                    None => sections.push((section, format!("{key} = {v}\n"))),
                }
            }
        }
        for (s, body) in sections {
            top += &format!("[{s}]\n{body}");
        }
        top
    })
}

/// An override: a known or unknown key, `=`, and a value (or garbage).
fn override_spec() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (0..KEYS.len(), value()).prop_map(|(k, v)| {
            let (s, key) = KEYS[k];
            if s.is_empty() { format!("{key}={v}") } else { format!("{s}.{key}={v}") }
        }),
        1 => "[ -~]{0,20}",
    ]
}

/// What must hold of any scene that loads.
fn check_loaded(scene: &Scene) -> Result<(), TestCaseError> {
    prop_assert!(scene.validate().is_ok());
    let n = scene.cells();
    prop_assert!((MIN_CELLS..=MAX_CELLS).contains(&n), "cells {n}");
    prop_assert!(scene.dx().is_finite() && scene.dx() > 0.0);
    let times = scene.output_times();
    prop_assert_eq!(times.last().copied(), Some(scene.t_end));
    prop_assert!(times.windows(2).all(|w| w[0] < w[1]));
    prop_assert!(times.iter().all(|&t| t > 0.0 && t <= scene.t_end));
    let again = Scene::from_toml_str(&scene.to_toml(), &[]);
    prop_assert!(again.is_ok(), "to_toml does not reload: {:?}", again.err());
    prop_assert_eq!(&again.unwrap(), scene);
    if n <= 20_000 {
        // Building the model and the initial state must not panic either.
        match Setup::new(scene) {
            Ok(setup) => {
                // thicknesses of the solved cells (the moving mesh's state also holds nodes)
                let (x, h_u, h_l) = setup.cells_of(&setup.y0());
                prop_assert!(x.iter().all(|v| v.is_finite()));
                prop_assert!(h_u.iter().chain(&h_l).all(|v| v.is_finite() && *v >= 0.0));
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn structured_scenes_never_panic(text in scene_text()) {
        match Scene::from_toml_str(&text, &[]) {
            Ok(scene) => check_loaded(&scene)?,
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn overrides_never_panic(
        text in scene_text(),
        overrides in prop::collection::vec(override_spec(), 0..4),
    ) {
        match Scene::from_toml_str(&text, &overrides) {
            Ok(scene) => check_loaded(&scene)?,
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn arbitrary_text_never_panics(text in "[ -~\n\t\u{e9}\u{2603}]{0,200}") {
        if let Ok(scene) = Scene::from_toml_str(&text, &[]) {
            check_loaded(&scene)?;
        }
    }

    /// Mutations of the default scene text (a line dropped, a character changed).
    #[test]
    fn mutated_default_never_panics(
        drop_line in 0..120usize,
        pos in 0..6000usize,
        ch in "[ -~]",
    ) {
        let base = levee::scene::DEFAULT_SCENE_TOML;
        let mut text: String = base
            .lines()
            .enumerate()
            .filter(|(i, _)| *i != drop_line)
            .map(|(_, l)| format!("{l}\n"))
            .collect();
        let p = pos % text.len().max(1);
        if text.is_char_boundary(p) && text.is_char_boundary(p + 1) {
            text.replace_range(p..p + 1, &ch);
        }
        if let Ok(scene) = Scene::from_toml_str(&text, &[]) {
            check_loaded(&scene)?;
        }
    }
}
