//! The run description ("scene"): what to simulate and how.
//!
//! A scene is a TOML document with the top-level keys `name` and `t_end` and
//! the sections `[physics]`, `[bed]`, `[deposit]`, `[domain]`,
//! `[regularisation]`, `[solver]` and `[output]`. Every key is optional: a
//! scene names only what it changes relative to the built-in default, which
//! is the run of figure 2 of Hinton & Slim (2023) and is listed, with
//! comments, in `data/scenes/figure2.toml` ([`DEFAULT_SCENE_TOML`]).
//! Unknown sections or keys are errors.
//!
//! The doc comments on the fields below are the reference documentation of
//! the format: meaning, default and allowed range of every key. All lengths
//! are scaled by the initial granular bed thickness `L` and times by the
//! granular shearing time scale `T_g` (paper, eq. 2.10). Float keys accept
//! TOML integers (`t_end = 100`).
//!
//! Scenes are loaded with [`Scene::from_file`] or [`Scene::from_toml_str`],
//! both of which take command-line overrides of the form `section.key=value`
//! (or `key=value` for the top-level keys), apply them, and then validate the
//! result ([`Scene::validate`]).

pub mod dimensional;
pub mod sweep;

use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Deserializer, Serialize};

use crate::model::initial::{InitialDeposit, Mound, Profile};

/// The built-in default scene (the paper's figure 2), embedded from
/// `data/scenes/figure2.toml`. Parsing it gives [`Scene::default()`].
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../data/scenes/figure2.toml");

/// Smallest allowed number of grid cells.
pub const MIN_CELLS: usize = 8;
/// Largest allowed number of grid cells.
pub const MAX_CELLS: usize = 10_000_000;
/// Largest number of log-spaced output times `output.per_decade` may produce.
pub const MAX_LOG_OUTPUT_TIMES: usize = 1_000_000;

/// Default grid spacing (paper, Appendix A).
const DEFAULT_DX: f64 = 0.008;
/// Relative tolerance used to merge output times and to compare `dx` with
/// `2 X / cells`.
const REL_TOL: f64 = 1e-9;

// ---------------------------------------------------------------------------
// Scene description
// ---------------------------------------------------------------------------

/// A complete run description. See the module documentation for the format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Name of the run, used for the default output file `<name>.h5`.
    /// Default `"figure2"`. Non-empty; only the characters `A-Z a-z 0-9 _ . -`.
    pub name: String,
    /// Final (dimensionless) time of the simulation. Default `1e5`.
    /// Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub t_end: f64,
    /// `[physics]`: the two dimensionless parameters of the model.
    pub physics: Physics,
    /// `[bed]`: the granular bed.
    pub bed: Bed,
    /// `[deposit]`: the initial viscous deposit.
    pub deposit: Deposit,
    /// `[domain]`: the computational domain and grid.
    pub domain: Domain,
    /// `[regularisation]`: the two numerical regularisations of Appendix A.
    pub regularisation: Regularisation,
    /// `[solver]`: time integration.
    pub solver: SolverSettings,
    /// `[output]`: what is written, and when.
    pub output: Output,
    /// `[physical]`: optional physical parameters in SI units (dimensional mode); when
    /// present, `physics.alpha` (and the deposit size, if given in metres) are derived from
    /// them. See [`crate::scene::dimensional`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub physical: Option<crate::scene::dimensional::Physical>,
    /// `[sweep]`: optional parameter sweep run by `levee sweep`; ignored by `levee run`.
    /// See [`crate::scene::sweep`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<crate::scene::sweep::Sweep>,
}

/// `[physics]`: the dimensionless parameters `mu_s` and `alpha` (paper §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// Yield gradient `mu_s`: the granular bed flows only where the
    /// free-surface slope `|dH/dx|` exceeds it (eqs. 2.4, 2.7).
    /// Default `0.25`. Finite, >= 0.
    #[serde(deserialize_with = "de_f64")]
    pub mu_s: f64,
    /// Viscosity ratio `alpha = b sqrt(m L Δρ g) / η` (eq. 2.13), the granular
    /// "viscosity" relative to that of the liquid. Default `1.0`. Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub alpha: f64,
}

/// `[bed]`: the granular layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Bed {
    /// Initial thickness of the (flat) granular bed, `h_l(x, 0)`.
    /// Default `1.0` (the length scale of the problem). Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub thickness: f64,
}

pub use crate::model::initial::Shape;

/// `[deposit]`: the initial viscous deposit on top of the bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Deposit {
    /// Analytic shape: `"triangle"`, `"quartic"` or `"parabola"`.
    /// Default `"triangle"`. Ignored when `profile` is given.
    pub shape: Shape,
    /// Maximum thickness of the deposit. Default `1.0`. Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub height: f64,
    /// Half-width of the deposit: it occupies `[centre - half_width,
    /// centre + half_width]`. Default `1.0`. Finite, > 0, and (unless a
    /// `profile` is given) `|centre| + half_width < domain.half_width`.
    #[serde(deserialize_with = "de_f64")]
    pub half_width: f64,
    /// Position of the centre of the deposit. Default `0.0`. Finite.
    #[serde(deserialize_with = "de_f64")]
    pub centre: f64,
    /// Optional CSV file giving the initial deposit thickness as a function
    /// of `x`; when given it overrides `shape`, `height`, `half_width` and
    /// `centre`. A relative path is resolved against the directory of the
    /// scene file (or, when set by a command-line override, the current
    /// directory). Default: none. Must exist and be readable.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<PathBuf>,
}

/// `[domain]`: the computational domain `[-half_width, half_width]` and its
/// uniform grid of `N` cells of width `dx = 2 half_width / N`.
///
/// Give the grid by `cells` or by `dx`. A scene that sets only `cells` gets
/// exactly that many cells (the default `dx` is then dropped); one that sets
/// only `dx` gets `N = round(2 half_width / dx)`; if both are given they must
/// agree. Likewise a command-line override of one of them replaces the other.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "DomainToml")]
pub struct Domain {
    /// Half-width `X` of the domain `[-X, X]`; zero-gradient boundary
    /// conditions are applied at both ends. Default `10.0`. Finite, > 0.
    pub half_width: f64,
    /// Number of grid cells `N`. Default: none (derived from `dx`).
    /// In [8, 10000000]; even when `symmetric = true`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cells: Option<usize>,
    /// Grid spacing. Default `0.008` (`N = 2500` for `half_width = 10`): the
    /// finest grid on which the default scene reaches t = 1e5 in about a minute;
    /// the paper's 0.004 (Appendix A) is `data/scenes/figure2-paper.toml`. Finite, > 0; if `cells` is also given,
    /// `|2 half_width / cells - dx| <= 1e-9 dx`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dx: Option<f64>,
    /// Whether the grid must be symmetric about `x = 0` while avoiding it
    /// (no grid point at `x = 0`; paper, Appendix A). Requires an even
    /// number of cells. Default `true`.
    pub symmetric: bool,
    /// Solve only `x > 0` with a mirror (zero-flux) condition at `x = 0`, for
    /// deposits symmetric about 0: half the unknowns, same results. Output
    /// files still hold the whole domain. Default `false`. Needs
    /// `symmetric = true`, `deposit.centre = 0` and no `deposit.profile`.
    pub mirror: bool,
}

/// `[regularisation]`: the two regularisations of Appendix A.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Regularisation {
    /// Thickness of the thin viscous precursor film coating the whole bed in
    /// addition to the deposit, so that gradients stay finite at the edge of
    /// the deposit. Default `1e-5`. Finite, >= 0.
    #[serde(deserialize_with = "de_f64")]
    pub film: f64,
    /// Constant under the square root of the smoothed yield function (A1),
    /// `max(0, s) ≈ (s + sqrt(s^2 + delta)) / 2`. Default `1e-9`. Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub delta: f64,
}

/// Time-integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// `"bdf"`: adaptive implicit BDF with error control by `rtol`/`atol`.
    #[default]
    Bdf,
    /// `"rk4"`: classical explicit fourth-order Runge–Kutta with fixed step
    /// `dt = rk4_factor dx^2 / alpha`, as in the paper.
    Rk4,
}

/// `[solver]`: time integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Integration method: `"bdf"` or `"rk4"`. Default `"bdf"`.
    pub method: Method,
    /// Relative error tolerance (BDF). Default `1e-6`. In (0, 1).
    #[serde(deserialize_with = "de_f64")]
    pub rtol: f64,
    /// Absolute error tolerance (BDF). Default `1e-8`. Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub atol: f64,
    /// RK4 step factor: `dt = rk4_factor dx^2 / alpha` (paper: 0.25).
    /// Default `0.25`. Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub rk4_factor: f64,
    /// Maximum number of time steps before the run is abandoned.
    /// Default `10000000`. >= 1.
    pub max_steps: usize,
}

/// `[output]`: the output file and the times at which the state is saved.
///
/// The state is saved at the union of `times`, the log-spaced series
/// `t_min 10^(k / per_decade)` (k = 0, 1, ...) up to `t_end`, and `t_end`
/// itself; see [`Scene::output_times`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Output HDF5 file. Default: `"<name>.h5"` in the current directory.
    /// Non-empty if given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Explicit output times. Default: the times shown in the paper's figures
    /// 2–6, `[0.01, 0.1, 1, 4, 16, 50, 64, 1000, 5000, 1e5]`. Each finite,
    /// in (0, t_end], strictly increasing.
    #[serde(deserialize_with = "de_f64_vec")]
    pub times: Vec<f64>,
    /// Number of log-spaced output times per decade, starting at `t_min`;
    /// `0` disables the series. Default `10`. At most 1000000 times in all.
    pub per_decade: usize,
    /// First time of the log-spaced series. Default `0.01`. Finite, > 0
    /// (if `t_min > t_end` the series is empty).
    #[serde(deserialize_with = "de_f64")]
    pub t_min: f64,
    /// Whether to also record the trajectory of scalar diagnostics at every
    /// solver step (not only at the output times). Default `true`.
    pub trajectory: bool,
    /// Write a checkpoint of the full solver state (state, time, step size and
    /// statistics: the `/checkpoint` group of the output file, overwritten in
    /// place) at least every this many accepted steps; `0` leaves only
    /// `checkpoint_seconds`. `levee resume FILE` restarts from it. Default
    /// `500`. An integer >= 0.
    pub checkpoint_steps: usize,
    /// ... and at least every this many seconds of wall time. Default `30`.
    /// Finite, > 0.
    #[serde(deserialize_with = "de_f64")]
    pub checkpoint_seconds: f64,
}

// ---------------------------------------------------------------------------
// Defaults
// ---------------------------------------------------------------------------

impl Default for Scene {
    fn default() -> Self {
        Scene {
            name: "figure2".to_string(),
            t_end: 1e5,
            physics: Physics::default(),
            bed: Bed::default(),
            deposit: Deposit::default(),
            domain: Domain::default(),
            regularisation: Regularisation::default(),
            solver: SolverSettings::default(),
            output: Output::default(),
            physical: None,
            sweep: None,
        }
    }
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            mu_s: 0.25,
            alpha: 1.0,
        }
    }
}

impl Default for Bed {
    fn default() -> Self {
        Bed { thickness: 1.0 }
    }
}

impl Deposit {
    /// The analytic deposit (`shape`, `height`, `half_width`, `centre`), ignoring `profile`.
    pub fn mound(&self) -> Mound {
        Mound {
            shape: self.shape,
            height: self.height,
            half_width: self.half_width,
            centre: self.centre,
        }
    }

    /// The deposit as the model's initial-state parameter: the `profile` file read and parsed
    /// if given, else the analytic mound. Errors name `deposit.profile`.
    pub fn initial(&self) -> Result<InitialDeposit, String> {
        let Some(path) = &self.profile else {
            return Ok(InitialDeposit::Mound(self.mound()));
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("deposit.profile = {:?}: cannot read: {e}", path))?;
        Profile::parse(&text)
            .map(InitialDeposit::Profile)
            .map_err(|e| format!("deposit.profile = {:?}: {e}", path))
    }
}

impl Default for Deposit {
    fn default() -> Self {
        Deposit {
            shape: Shape::Triangle,
            height: 1.0,
            half_width: 1.0,
            centre: 0.0,
            profile: None,
        }
    }
}

impl Default for Domain {
    fn default() -> Self {
        Domain {
            half_width: 10.0,
            cells: None,
            dx: Some(DEFAULT_DX),
            symmetric: true,
            mirror: false,
        }
    }
}

impl Default for Regularisation {
    fn default() -> Self {
        Regularisation {
            film: 1e-5,
            delta: 1e-9,
        }
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            method: Method::Bdf,
            rtol: 1e-6,
            atol: 1e-8,
            rk4_factor: 0.25,
            max_steps: 10_000_000,
        }
    }
}

impl Default for Output {
    fn default() -> Self {
        Output {
            file: None,
            times: vec![0.01, 0.1, 1.0, 4.0, 16.0, 50.0, 64.0, 1000.0, 5000.0, 1e5],
            per_decade: 10,
            t_min: 0.01,
            trajectory: true,
            checkpoint_steps: 500,
            checkpoint_seconds: 30.0,
        }
    }
}

// ---------------------------------------------------------------------------
// Deserialisation helpers
// ---------------------------------------------------------------------------

/// The on-disk form of `[domain]`: records which of `cells` / `dx` were
/// given, so that a scene giving only `cells` is not contradicted by the
/// default `dx`.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
struct DomainToml {
    half_width: Option<Num>,
    cells: Option<usize>,
    dx: Option<Num>,
    symmetric: Option<bool>,
    mirror: Option<bool>,
}

impl From<DomainToml> for Domain {
    fn from(raw: DomainToml) -> Self {
        let default = Domain::default();
        let dx = match (raw.cells, raw.dx) {
            (_, Some(dx)) => Some(dx.0),
            (Some(_), None) => None,
            (None, None) => default.dx,
        };
        Domain {
            half_width: raw.half_width.map_or(default.half_width, |n| n.0),
            cells: raw.cells,
            dx,
            symmetric: raw.symmetric.unwrap_or(default.symmetric),
            mirror: raw.mirror.unwrap_or(default.mirror),
        }
    }
}

/// A float that also accepts TOML integers.
#[derive(Debug, Clone, Copy)]
struct Num(f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NumVisitor;
        impl serde::de::Visitor<'_> for NumVisitor {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num(v))
            }
            fn visit_f32<E: serde::de::Error>(self, v: f32) -> Result<Num, E> {
                Ok(Num(f64::from(v)))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
        }
        deserializer.deserialize_any(NumVisitor)
    }
}

fn de_f64<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Num::deserialize(deserializer).map(|n| n.0)
}

fn de_f64_vec<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
    Vec::<Num>::deserialize(deserializer).map(|v| v.into_iter().map(|n| n.0).collect())
}

/// Every key a scene may contain: `(section, keys)`, with `""` for the top
/// level. Used to reject overrides naming unknown keys.
const KNOWN_KEYS: &[(&str, &[&str])] = &[
    ("", &["name", "t_end"]),
    ("physics", &["mu_s", "alpha"]),
    ("bed", &["thickness"]),
    (
        "deposit",
        &["shape", "height", "half_width", "centre", "profile"],
    ),
    (
        "domain",
        &["half_width", "cells", "dx", "symmetric", "mirror"],
    ),
    ("regularisation", &["film", "delta"]),
    (
        "solver",
        &["method", "rtol", "atol", "rk4_factor", "max_steps"],
    ),
    (
        "output",
        &[
            "file",
            "times",
            "per_decade",
            "t_min",
            "trajectory",
            "checkpoint_steps",
            "checkpoint_seconds",
        ],
    ),
    ("physical", crate::scene::dimensional::PHYSICAL_KEYS),
    ("sweep", crate::scene::sweep::SWEEP_KEYS),
];

fn section_keys(section: &str) -> Option<&'static [&'static str]> {
    KNOWN_KEYS
        .iter()
        .find(|(s, _)| *s == section)
        .map(|(_, keys)| *keys)
}

fn section_names() -> String {
    KNOWN_KEYS
        .iter()
        .filter(|(s, _)| !s.is_empty())
        .map(|(s, _)| *s)
        .collect::<Vec<_>>()
        .join(", ")
}

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// Everything that can go wrong loading a scene. `Display` gives the whole
/// user-facing message.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("cannot read scene file {}: {error}", path.display())]
    Io {
        /// The scene file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
    /// TOML syntax error, type error or unknown key in the scene text; the
    /// message (from the `toml` crate) names the key and line.
    #[error("{origin}: {message}")]
    Toml {
        /// The file name, or `<scene>` for text not read from a file.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A command-line override is malformed, names an unknown key or gives a
    /// value of the wrong type.
    #[error("override `{spec}`: {reason}")]
    Override {
        /// The override as given.
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A value is out of its allowed range.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Full dotted path of the offending key, e.g. `physics.alpha`.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// The allowed range or the rule broken.
        reason: String,
    },
}

fn invalid(field: &str, value: impl fmt::Display, reason: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        field: field.to_string(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

fn check_positive(field: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a finite number > 0"))
    }
}

fn check_non_negative(field: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a finite number >= 0"))
    }
}

fn check_finite(field: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a finite number"))
    }
}

fn check_readable(field: &str, path: &Path) -> Result<(), SceneError> {
    let shown = format!("{:?}", path.display().to_string());
    match std::fs::metadata(path) {
        Err(e) => Err(invalid(field, shown, format!("cannot read file: {e}"))),
        Ok(m) if !m.is_file() => Err(invalid(field, shown, "is not a regular file")),
        Ok(_) => match std::fs::File::open(path) {
            Ok(_) => Ok(()),
            Err(e) => Err(invalid(field, shown, format!("cannot read file: {e}"))),
        },
    }
}

// ---------------------------------------------------------------------------
// Overrides
// ---------------------------------------------------------------------------

/// A parsed `section.key=value` override.
struct Override<'a> {
    spec: &'a str,
    section: &'a str,
    key: &'a str,
    value: toml::Value,
}

fn override_error(spec: &str, reason: impl Into<String>) -> SceneError {
    SceneError::Override {
        spec: spec.to_string(),
        reason: reason.into(),
    }
}

/// The allowed values of each key, for the messages of type errors (range
/// errors carry their own): `(section, key, rule)`, `""` for the top level.
const KEY_RULES: &[(&str, &str, &str)] = &[
    (
        "",
        "name",
        "a non-empty string of the characters A-Z a-z 0-9 _ . -",
    ),
    ("", "t_end", "a finite number > 0"),
    ("physics", "mu_s", "a finite number >= 0"),
    ("physics", "alpha", "a finite number > 0"),
    ("bed", "thickness", "a finite number > 0"),
    (
        "deposit",
        "shape",
        "one of \"triangle\", \"quartic\", \"parabola\"",
    ),
    ("deposit", "height", "a finite number > 0"),
    ("deposit", "half_width", "a finite number > 0"),
    ("deposit", "centre", "a finite number"),
    (
        "deposit",
        "profile",
        "the path of a readable CSV file of rows `x, h_u`",
    ),
    ("domain", "half_width", "a finite number > 0"),
    (
        "domain",
        "cells",
        "an integer in [8, 10000000], even when domain.symmetric = true",
    ),
    (
        "domain",
        "dx",
        "a finite number > 0 giving 2 * domain.half_width / dx cells in [8, 10000000]",
    ),
    ("domain", "symmetric", "true or false"),
    ("domain", "mirror", "true or false"),
    ("regularisation", "film", "a finite number >= 0"),
    ("regularisation", "delta", "a finite number > 0"),
    ("solver", "method", "\"bdf\" or \"rk4\""),
    ("solver", "rtol", "a finite number in (0, 1)"),
    ("solver", "atol", "a finite number > 0"),
    ("solver", "rk4_factor", "a finite number > 0"),
    ("solver", "max_steps", "an integer >= 1"),
    ("output", "file", "a non-empty path"),
    (
        "output",
        "times",
        "an array of finite numbers in (0, t_end], strictly increasing",
    ),
    ("output", "per_decade", "an integer >= 0"),
    ("output", "t_min", "a finite number > 0"),
    ("output", "trajectory", "true or false"),
    ("output", "checkpoint_steps", "an integer >= 0"),
    ("output", "checkpoint_seconds", "a finite number > 0"),
];

/// `"\n(<field> must be <rule>)"` for a key of [`KEY_RULES`], or for a section
/// (`key` empty) the list of its keys.
fn rule_hint(section: &str, key: &str) -> Option<String> {
    if key.is_empty() || (section.is_empty() && section_keys(key).is_some()) {
        let name = if key.is_empty() { section } else { key };
        let keys = section_keys(name)?;
        return Some(format!(
            "\n({name} must be a table [{name}] with the keys {})",
            keys.join(", ")
        ));
    }
    let (_, _, rule) = KEY_RULES
        .iter()
        .find(|(s, k, _)| *s == section && *k == key)?;
    let field = if section.is_empty() {
        key.to_string()
    } else {
        format!("{section}.{key}")
    };
    Some(format!("\n({field} must be {rule})"))
}

/// The `(section, key)` assigned on the line holding byte `pos` of a TOML text
/// (or on the nearest line above with an `=`, for multi-line arrays); `key` is
/// empty for a table header. A heuristic for error messages only.
fn key_at(text: &str, pos: usize) -> Option<(String, String)> {
    let pos = pos.min(text.len());
    let line_no = text.get(..pos)?.matches('\n').count();
    let lines: Vec<&str> = text.lines().collect();
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[').then(|| {
            l.trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .trim_matches('"')
                .to_string()
        })
    };
    let here = lines.get(line_no)?;
    if let Some(h) = header(here) {
        return Some((h, String::new()));
    }
    let assign = (0..=line_no)
        .rev()
        .find(|&i| header(lines[i]).is_none() && lines[i].contains('='))?;
    let section = (0..assign)
        .rev()
        .find_map(|i| header(lines[i]))
        .unwrap_or_default();
    let key = lines[assign].split('=').next()?.trim().trim_matches('"');
    match key.split_once('.') {
        Some((s, k)) if section.is_empty() => Some((s.trim().into(), k.trim().into())),
        _ => Some((section, key.to_string())),
    }
}

/// A multi-line deserialiser message joined into one line.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn parse_override(spec: &str) -> Result<Override<'_>, SceneError> {
    let Some((path, raw_value)) = spec.split_once('=') else {
        return Err(override_error(
            spec,
            "expected `section.key=value` (or `key=value` for a top-level key)",
        ));
    };
    let path = path.trim();
    let raw_value = raw_value.trim();
    let (section, key) = match path.split_once('.') {
        Some((s, k)) => (s.trim(), k.trim()),
        None => ("", path),
    };
    if key.is_empty() || key.contains('.') || (path.contains('.') && section.is_empty()) {
        return Err(override_error(
            spec,
            format!("`{path}` is not of the form `section.key` or `key`"),
        ));
    }
    let Some(keys) = section_keys(section) else {
        return Err(override_error(
            spec,
            format!(
                "unknown section `{section}` (known sections: {})",
                section_names()
            ),
        ));
    };
    if !keys.contains(&key) {
        let reason = if section.is_empty() {
            if section_keys(key).is_some() {
                format!("`{key}` is a section: use `{key}.<key>=value`")
            } else {
                format!(
                    "unknown key `{key}` (top-level keys: {}; sections: {})",
                    keys.join(", "),
                    section_names()
                )
            }
        } else {
            format!(
                "unknown key `{section}.{key}` (keys of [{section}]: {})",
                keys.join(", ")
            )
        };
        return Err(override_error(spec, reason));
    }
    // A TOML value if it parses as one, otherwise the raw text as a string.
    let value = raw_value
        .parse::<toml::Value>()
        .unwrap_or_else(|_| toml::Value::String(raw_value.to_string()));
    Ok(Override {
        spec,
        section,
        key,
        value,
    })
}

/// Applies one override to the scene table. `grid_overridden` says which of
/// `domain.cells` / `domain.dx` are set by some override: setting only one of
/// them removes the other from the table.
fn apply_override(
    table: &mut toml::Table,
    ov: &Override<'_>,
    grid_overridden: (bool, bool),
) -> Result<(), SceneError> {
    if ov.section.is_empty() {
        table.insert(ov.key.to_string(), ov.value.clone());
        return Ok(());
    }
    let entry = table
        .entry(ov.section.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(section) = entry.as_table_mut() else {
        return Err(override_error(
            ov.spec,
            format!("`{}` in the scene is not a table", ov.section),
        ));
    };
    section.insert(ov.key.to_string(), ov.value.clone());
    if ov.section == "domain" {
        let (cells_set, dx_set) = grid_overridden;
        if ov.key == "cells" && !dx_set {
            section.remove("dx");
        } else if ov.key == "dx" && !cells_set {
            section.remove("cells");
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Loading
// ---------------------------------------------------------------------------

impl Scene {
    /// The built-in default scene, parsed from [`DEFAULT_SCENE_TOML`]
    /// (equal to [`Scene::default()`]).
    pub fn default_scene() -> Scene {
        Self::from_toml_str(DEFAULT_SCENE_TOML, &[]).unwrap_or_default()
    }

    /// Parses a scene from TOML text, applies `overrides` (`section.key=value`
    /// or `key=value`) and validates the result. A relative `deposit.profile`
    /// is taken relative to the current directory.
    pub fn from_toml_str(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let (mut scene, _) = Self::parse(text, "<scene>", overrides)?;
        scene.apply_physical();
        scene.validate()?;
        Ok(scene)
    }

    /// Reads a scene file, applies `overrides` and validates the result. A
    /// relative `deposit.profile` given in the file is resolved against the
    /// file's directory (one given by an override stays relative to the
    /// current directory).
    pub fn from_file(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|error| SceneError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        let origin = path.display().to_string();
        let (mut scene, profile_overridden) = Self::parse(&text, &origin, overrides)?;
        if !profile_overridden {
            if let Some(profile) = &scene.deposit.profile {
                if profile.is_relative() {
                    let base = path.parent().unwrap_or_else(|| Path::new(""));
                    scene.deposit.profile = Some(base.join(profile));
                }
            }
        }
        scene.apply_physical();
        scene.validate()?;
        Ok(scene)
    }

    /// Dimensional mode: replace `physics.alpha` (and the deposit size given in metres, with
    /// `bed.thickness = 1`) by the values derived from `[physical]`, if present and valid.
    pub fn apply_physical(&mut self) {
        let Some(p) = &self.physical else { return };
        if p.check().is_err() {
            return; // reported by validate()
        }
        let d = p.derive();
        self.physics.alpha = d.alpha;
        self.bed.thickness = 1.0;
        if let Some(h) = p.deposit_height {
            self.deposit.height = h / d.length;
        }
        if let Some(w) = p.deposit_half_width {
            self.deposit.half_width = w / d.length;
        }
    }

    /// Parse + overrides + deserialise, without validation. Also returns
    /// whether `deposit.profile` was set by an override.
    fn parse(text: &str, origin: &str, overrides: &[String]) -> Result<(Scene, bool), SceneError> {
        let toml_error = |e: toml::de::Error| SceneError::Toml {
            origin: origin.to_string(),
            message: format!(
                "{}{}",
                e.to_string().trim_end(),
                e.span()
                    .and_then(|span| key_at(text, span.start))
                    .and_then(|(section, key)| rule_hint(&section, &key))
                    .unwrap_or_default()
            ),
        };
        let parsed = overrides
            .iter()
            .map(|s| parse_override(s))
            .collect::<Result<Vec<_>, _>>()?;
        if parsed.is_empty() {
            // Deserialise straight from the text so errors carry line numbers.
            return toml::from_str::<Scene>(text)
                .map(|s| (s, false))
                .map_err(toml_error);
        }
        let base: toml::Table = text.parse().map_err(toml_error)?;
        let overridden: BTreeSet<(&str, &str)> =
            parsed.iter().map(|o| (o.section, o.key)).collect();
        let grid = (
            overridden.contains(&("domain", "cells")),
            overridden.contains(&("domain", "dx")),
        );
        let profile_overridden = overridden.contains(&("deposit", "profile"));

        let mut table = base.clone();
        for ov in &parsed {
            apply_override(&mut table, ov, grid)?;
        }
        match Scene::deserialize(table) {
            Ok(scene) => Ok((scene, profile_overridden)),
            Err(all_err) => {
                // Find the culprit: the file itself (reported with its line
                // numbers), or the first override after which it fails.
                toml::from_str::<Scene>(text).map_err(toml_error)?;
                let mut table = base;
                for ov in &parsed {
                    apply_override(&mut table, ov, grid)?;
                    if let Err(e) = Scene::deserialize(table.clone()) {
                        let hint = rule_hint(ov.section, ov.key).unwrap_or_default();
                        return Err(override_error(
                            ov.spec,
                            format!("{}{}", one_line(&e.to_string()), hint.replace('\n', " ")),
                        ));
                    }
                }
                // Unreachable in practice; report the combined error.
                Err(override_error(
                    &overrides.join(" "),
                    one_line(&all_err.to_string()),
                ))
            }
        }
    }

    /// The full resolved scene as TOML (every key with its value; unset
    /// optional keys are omitted). Round-trips through [`Scene::from_toml_str`].
    pub fn to_toml(&self) -> String {
        // Paths that are not UTF-8 cannot be written to TOML: write them lossily.
        let mut scene = self.clone();
        let lossy = |p: &mut Option<PathBuf>| {
            if let Some(path) = p {
                *path = PathBuf::from(path.to_string_lossy().into_owned());
            }
        };
        lossy(&mut scene.deposit.profile);
        lossy(&mut scene.output.file);
        match toml::to_string(&scene) {
            Ok(s) => s,
            Err(e) => format!("# cannot serialise scene: {e}\n"),
        }
    }

    // -----------------------------------------------------------------------
    // Validation
    // -----------------------------------------------------------------------

    /// Checks every value against its allowed range (see the field docs),
    /// and that `deposit.profile`, if given, is a readable file. Returns the
    /// first problem found.
    pub fn validate(&self) -> Result<(), SceneError> {
        // name
        let name_ok = !self.name.is_empty()
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-'));
        if !name_ok {
            return Err(invalid(
                "name",
                format!("{:?}", self.name),
                "must be non-empty and contain only the characters A-Z a-z 0-9 _ . -",
            ));
        }
        check_positive("t_end", self.t_end)?;

        // physics, bed
        check_non_negative("physics.mu_s", self.physics.mu_s)?;
        let optional = [
            self.physical.as_ref().map(|p| p.check()),
            self.sweep.as_ref().map(|s| s.check()),
        ];
        if let Some(Err((field, value, reason))) =
            optional.into_iter().flatten().find(|r| r.is_err())
        {
            return Err(invalid(&field, value, reason));
        }
        check_positive("physics.alpha", self.physics.alpha)?;
        check_positive("bed.thickness", self.bed.thickness)?;

        // domain
        let d = &self.domain;
        check_positive("domain.half_width", d.half_width)?;
        if let Some(dx) = d.dx {
            check_positive("domain.dx", dx)?;
        }
        let even_note = if d.symmetric {
            " and even (domain.symmetric = true)"
        } else {
            ""
        };
        match (d.cells, d.dx) {
            (None, None) => {
                return Err(invalid(
                    "domain.cells",
                    "(unset)",
                    "one of domain.cells or domain.dx must be given",
                ))
            }
            (Some(n), dx) => {
                if !(MIN_CELLS..=MAX_CELLS).contains(&n) || (d.symmetric && n % 2 != 0) {
                    return Err(invalid(
                        "domain.cells",
                        n,
                        format!("must be an integer in [{MIN_CELLS}, {MAX_CELLS}]{even_note}"),
                    ));
                }
                if let Some(dx) = dx {
                    let implied = 2.0 * d.half_width / n as f64;
                    if (implied - dx).abs() > REL_TOL * dx {
                        return Err(invalid(
                            "domain.dx",
                            dx,
                            format!(
                                "disagrees with domain.cells = {n}, which gives dx = 2 * \
                                 domain.half_width / domain.cells = {implied}; give only one \
                                 of domain.cells and domain.dx, or consistent values"
                            ),
                        ));
                    }
                }
            }
            (None, Some(dx)) => {
                let n = (2.0 * d.half_width / dx).round();
                let in_range = n >= MIN_CELLS as f64 && n <= MAX_CELLS as f64;
                if !in_range || (d.symmetric && n % 2.0 != 0.0) {
                    return Err(invalid(
                        "domain.dx",
                        dx,
                        format!(
                            "gives round(2 * domain.half_width / domain.dx) = {n} cells, which \
                             must be in [{MIN_CELLS}, {MAX_CELLS}]{even_note}"
                        ),
                    ));
                }
            }
        }

        if self.domain.mirror
            && (!self.domain.symmetric
                || self.deposit.centre != 0.0
                || self.deposit.profile.is_some())
        {
            return Err(SceneError::Invalid {
                field: "domain.mirror".into(),
                value: "true".into(),
                reason: "needs a deposit symmetric about x = 0: domain.symmetric = true, \
                         deposit.centre = 0 and no deposit.profile"
                    .into(),
            });
        }

        // deposit
        let dep = &self.deposit;
        check_positive("deposit.height", dep.height)?;
        check_positive("deposit.half_width", dep.half_width)?;
        check_finite("deposit.centre", dep.centre)?;
        match &dep.profile {
            Some(path) => {
                check_readable("deposit.profile", path)?;
                self.check_profile(path)?;
            }
            None => {
                if dep.centre.abs() + dep.half_width >= d.half_width {
                    return Err(invalid(
                        "deposit.half_width",
                        dep.half_width,
                        format!(
                            "the deposit [{}, {}] (deposit.centre = {}) must lie strictly \
                             inside the domain ({}, {}): need |deposit.centre| + \
                             deposit.half_width < domain.half_width = {}",
                            dep.centre - dep.half_width,
                            dep.centre + dep.half_width,
                            dep.centre,
                            -d.half_width,
                            d.half_width,
                            d.half_width
                        ),
                    ));
                }
                // The deposit must cover at least one cell centre, or it has no
                // volume on the grid.
                let n = self.cells();
                let dx = 2.0 * d.half_width / n as f64;
                let j = ((dep.centre + d.half_width) / dx).floor();
                let nearest = [j - 1.0, j, j + 1.0]
                    .iter()
                    .filter(|&&k| k >= 0.0 && k < n as f64)
                    .map(|&k| (-d.half_width + (k + 0.5) * dx - dep.centre).abs())
                    .fold(f64::INFINITY, f64::min);
                if !(nearest < dep.half_width) {
                    return Err(invalid(
                        "deposit.half_width",
                        dep.half_width,
                        format!(
                            "the deposit covers no cell centre of the grid (dx = {dx}), so it \
                             has no volume: need deposit.half_width > {nearest}, the distance \
                             from deposit.centre to the nearest cell centre (or a finer grid)"
                        ),
                    ));
                }
            }
        }

        // regularisation
        check_non_negative("regularisation.film", self.regularisation.film)?;
        check_positive("regularisation.delta", self.regularisation.delta)?;

        // solver
        let s = &self.solver;
        if !(s.rtol.is_finite() && s.rtol > 0.0 && s.rtol < 1.0) {
            return Err(invalid(
                "solver.rtol",
                s.rtol,
                "must be a finite number in (0, 1)",
            ));
        }
        check_positive("solver.atol", s.atol)?;
        check_positive("solver.rk4_factor", s.rk4_factor)?;
        if s.max_steps < 1 {
            return Err(invalid("solver.max_steps", s.max_steps, "must be >= 1"));
        }

        // output
        let o = &self.output;
        if let Some(file) = &o.file {
            if file.as_os_str().is_empty() {
                return Err(invalid("output.file", "\"\"", "must be a non-empty path"));
            }
        }
        for (i, &t) in o.times.iter().enumerate() {
            let field = format!("output.times[{i}]");
            if !(t.is_finite() && t > 0.0 && t <= self.t_end) {
                return Err(invalid(
                    &field,
                    t,
                    format!("must be a finite number in (0, t_end = {}]", self.t_end),
                ));
            }
            if i > 0 && t <= o.times[i - 1] {
                return Err(invalid(
                    &field,
                    t,
                    format!(
                        "output.times must be strictly increasing, but output.times[{}] = {}",
                        i - 1,
                        o.times[i - 1]
                    ),
                ));
            }
        }
        check_positive("output.t_min", o.t_min)?;
        check_positive("output.checkpoint_seconds", o.checkpoint_seconds)?;
        if o.per_decade > 0 && o.t_min <= self.t_end {
            let count = o.per_decade as f64 * (self.t_end / o.t_min).log10() + 1.0;
            if count > MAX_LOG_OUTPUT_TIMES as f64 {
                return Err(invalid(
                    "output.per_decade",
                    o.per_decade,
                    format!(
                        "gives about {count:.0} log-spaced output times between output.t_min \
                         and t_end; at most {MAX_LOG_OUTPUT_TIMES} are allowed"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A deposit profile must parse and put some liquid on the grid.
    fn check_profile(&self, path: &Path) -> Result<(), SceneError> {
        let shown = format!("{:?}", path.display().to_string());
        let fail = |reason: String| Err(invalid("deposit.profile", &shown, reason));
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => return fail(format!("cannot read file: {e}")),
        };
        let profile = match Profile::parse(&text) {
            Ok(p) => p,
            Err(e) => {
                return fail(format!(
                    "{e} (must be a CSV file of rows `x, h_u`, x strictly increasing, h_u \
                     finite and >= 0)"
                ))
            }
        };
        let n = self.cells();
        let x_half = self.domain.half_width;
        let dx = 2.0 * x_half / n as f64;
        let any = (0..n).any(|j| profile.eval(-x_half + (j as f64 + 0.5) * dx) > 0.0);
        if !any {
            return fail(format!(
                "the profile is zero at every cell centre of the domain ({}, {}): the deposit \
                 must have a positive thickness somewhere inside the domain",
                -x_half, x_half
            ));
        }
        Ok(())
    }

    // -----------------------------------------------------------------------
    // Derived quantities
    // -----------------------------------------------------------------------

    /// Resolved number of grid cells: `domain.cells` if given, otherwise
    /// `round(2 X / dx)` (with the default `dx` if neither is set).
    pub fn cells(&self) -> usize {
        match (self.domain.cells, self.domain.dx) {
            (Some(n), _) => n,
            (None, dx) => {
                let dx = dx.unwrap_or(DEFAULT_DX);
                // Saturating float-to-int cast: never panics.
                (2.0 * self.domain.half_width / dx).round() as usize
            }
        }
    }

    /// Resolved grid spacing `2 X / N`.
    pub fn dx(&self) -> f64 {
        2.0 * self.domain.half_width / self.cells() as f64
    }

    /// The times at which the state is saved: the union of `output.times`,
    /// the log-spaced series `t_min 10^(k / per_decade)` up to `t_end`
    /// (none if `per_decade = 0`) and `t_end` itself, restricted to
    /// (0, t_end], sorted, with times closer than a relative 1e-9 merged
    /// (preferring `t_end`, then the explicit times, to series values).
    pub fn output_times(&self) -> Vec<f64> {
        let t_end = self.t_end;
        // (time, priority): higher priority wins when times merge.
        let mut all: Vec<(f64, u8)> = Vec::new();
        if t_end.is_finite() && t_end > 0.0 {
            all.push((t_end, 2));
        }
        all.extend(self.output.times.iter().map(|&t| (t, 1)));
        let o = &self.output;
        if o.per_decade > 0 && o.t_min.is_finite() && o.t_min > 0.0 {
            let limit = t_end * (1.0 + REL_TOL);
            for k in 0..=MAX_LOG_OUTPUT_TIMES {
                let t = o.t_min * 10f64.powf(k as f64 / o.per_decade as f64);
                // Also stops on NaN.
                if !(t <= limit) {
                    break;
                }
                all.push((t, 0));
            }
        }
        all.retain(|&(t, _)| t.is_finite() && t > 0.0 && t <= t_end * (1.0 + REL_TOL));
        all.sort_by(|a, b| a.0.total_cmp(&b.0));

        let mut merged: Vec<(f64, u8)> = Vec::with_capacity(all.len());
        for (t, p) in all {
            match merged.last_mut() {
                Some(last) if t - last.0 <= REL_TOL * t.abs().max(last.0.abs()) => {
                    if p > last.1 {
                        *last = (t, p);
                    }
                }
                _ => merged.push((t, p)),
            }
        }
        merged
            .into_iter()
            .map(|(t, _)| t)
            .filter(|&t| t <= t_end)
            .collect()
    }

    /// The output file: `output.file`, or `<name>.h5`.
    pub fn output_file(&self) -> PathBuf {
        match &self.output.file {
            Some(f) => f.clone(),
            None => PathBuf::from(format!("{}.h5", self.name)),
        }
    }
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(Scene::default().cells(), 2500);
        assert!((Scene::default().dx() - 0.008).abs() < 1e-15);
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
            half_width: 5.0,
            cells: Some(1000),
            dx: None,
            symmetric: false,
            mirror: false,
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
        let listed: BTreeSet<(String, String)> = KNOWN_KEYS
            .iter()
            .flat_map(|(s, ks)| ks.iter().map(|k| (s.to_string(), k.to_string())))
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
        rejects(&["output.times=[1, 0.5]"], "output.times[1]");
        rejects(&["output.times=[1, 1]"], "output.times[1]");
        rejects(&["output.times=[0]"], "output.times[0]");
        rejects(&["output.times=[1, nan]"], "output.times[1]");
        rejects(&["t_end=100"], "output.times[7]");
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
}
