//! The table of scene keys: for every key its section, name, default, allowed range and doc
//! line, in one place. From it come the defaults of [`Scene::default`], the documented default
//! scene that `levee scene` prints ([`documented_default`]), the list of known keys that
//! overrides are checked against, the hints of type errors, and the range checks of
//! [`Scene::validate`] (rules between keys are the named checks of `validate.rs`).
//!
//! To add a key: add the field to its section's struct in `types.rs`, one [`Key`] row here
//! (the `get` accessor reads the field back for the range check) and the field's line in the
//! section's `Default` impl at the end of this file (`key_default("section.name")`).

use super::dimensional::Physical;
use super::sweep::Sweep;
use super::types::*;
use std::path::Path;

/// A resolved value, as the range checks see it.
pub enum Value<'a> {
    Num(f64),
    Int(usize),
    Bool(bool),
    Text(&'a str),
    Path(&'a Path),
    Nums(&'a [f64]),
    /// An optional key (or section) that is not set.
    Unset,
    /// Checked by serde (enums) or by a named check only.
    Other,
}

/// The allowed values of a key. `rule()` is the text of messages and of the printed scene.
pub enum Range {
    /// A finite number > 0 (each element, for arrays).
    Positive,
    /// A finite number >= 0 (each element, for arrays).
    NonNegative,
    /// A finite number.
    Finite,
    /// A finite number in the open interval.
    Open(f64, f64),
    /// A finite number in the closed interval.
    Closed(f64, f64),
    /// A finite number in `(a, b]`.
    LeftOpen(f64, f64),
    /// An integer >= n.
    IntAtLeast(usize),
    /// An integer in `[lo, hi]`.
    IntIn(usize, usize),
    Bool,
    /// One of these strings (checked by serde).
    OneOf(&'static [&'static str]),
    /// A run name.
    Name,
    /// A non-empty path.
    NonEmptyPath,
    /// Only this text: the key is checked by a named rule in `validate.rs`.
    Rule(&'static str),
}

impl Range {
    /// "a finite number > 0", … — what the value must be.
    pub fn rule(&self) -> String {
        match self {
            Range::Positive => "a finite number > 0".into(),
            Range::NonNegative => "a finite number >= 0".into(),
            Range::Finite => "a finite number".into(),
            Range::Open(a, b) => format!("a finite number in ({a}, {b})"),
            Range::Closed(a, b) => format!("a finite number in [{a}, {b}]"),
            Range::LeftOpen(a, b) => format!("a finite number in ({a}, {b}]"),
            Range::IntAtLeast(n) => format!("an integer >= {n}"),
            Range::IntIn(a, b) => format!("an integer in [{a}, {b}]"),
            Range::Bool => "true or false".into(),
            Range::OneOf(v) if v.len() == 2 => format!("\"{}\" or \"{}\"", v[0], v[1]),
            Range::OneOf(v) => format!("one of \"{}\"", v.join("\", \"")),
            Range::Name => "a non-empty string of the characters A-Z a-z 0-9 _ . -".into(),
            Range::NonEmptyPath => "a non-empty path".into(),
            Range::Rule(r) => r.to_string(),
        }
    }

    fn number_ok(&self, v: f64) -> bool {
        v.is_finite()
            && match *self {
                Range::Positive => v > 0.0,
                Range::NonNegative => v >= 0.0,
                Range::Open(a, b) => v > a && v < b,
                Range::Closed(a, b) => v >= a && v <= b,
                Range::LeftOpen(a, b) => v > a && v <= b,
                _ => true,
            }
    }

    /// `Err((index, shown value))` of the first value out of range.
    fn check(&self, v: &Value<'_>) -> Result<(), (Option<usize>, String)> {
        let bad = |i: Option<usize>, shown: String| Err((i, shown));
        match (self, v) {
            (Range::Positive | Range::NonNegative | Range::Finite, Value::Num(x))
            | (Range::Open(..) | Range::Closed(..) | Range::LeftOpen(..), Value::Num(x))
                if !self.number_ok(*x) =>
            {
                bad(None, x.to_string())
            }
            (_, Value::Nums(xs)) => match xs.iter().position(|&x| !self.number_ok(x)) {
                Some(i) => bad(Some(i), xs[i].to_string()),
                None => Ok(()),
            },
            (Range::IntAtLeast(n), Value::Int(k)) if k < n => bad(None, k.to_string()),
            (Range::IntIn(a, b), Value::Int(k)) if k < a || k > b => bad(None, k.to_string()),
            (Range::Name, Value::Text(s)) => {
                let ok = !s.is_empty()
                    && s.chars()
                        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-'));
                if ok {
                    Ok(())
                } else {
                    bad(None, format!("{s:?}"))
                }
            }
            (Range::NonEmptyPath, Value::Path(p)) if p.as_os_str().is_empty() => {
                bad(None, "\"\"".into())
            }
            _ => Ok(()),
        }
    }
}

/// One scene key.
pub struct Key {
    /// `""` for the top level.
    pub section: &'static str,
    pub name: &'static str,
    /// The default as a TOML value; `None` if unset by default.
    pub default: Option<&'static str>,
    /// For a key unset by default: an example value, printed commented out.
    pub example: &'static str,
    pub range: Range,
    /// Appended to the rule (e.g. a condition on another key).
    pub note: &'static str,
    /// One or two sentences for `levee scene` and the type-error hints.
    pub doc: &'static str,
    /// Reads the resolved value back from a scene.
    pub get: fn(&Scene) -> Value<'_>,
}

impl Key {
    /// `section.name` (or `name` at the top level).
    pub fn field(&self) -> String {
        if self.section.is_empty() {
            self.name.to_string()
        } else {
            format!("{}.{}", self.section, self.name)
        }
    }

    /// The rule with its note: "a finite number > 0", ….
    pub fn rule(&self) -> String {
        self.range.rule() + self.note
    }
}

/// The sections in order, with the doc line `levee scene` prints and whether they are optional
/// (absent from the default scene).
pub const SECTIONS: &[(&str, &str, bool)] = &[
    ("physics", "The dimensionless parameters of the model (paper §2, and the density ratio of docs/theory/density-ratio.md).", false),
    ("bed", "The granular bed.", false),
    ("deposit", "The initial viscous deposit on top of the bed.", false),
    ("domain", "The domain [-half_width, half_width] and its grid of N cells, dx = 2 half_width / N. Give `cells` or `dx`: setting only `cells` drops the default dx; if both are given they must agree.", false),
    ("regularisation", "The two regularisations of Appendix A.", false),
    ("solver", "Time integration.", false),
    ("output", "The output file and the times at which the state is saved: the union of `times`, the log-spaced series t_min 10^(k / per_decade), k = 0, 1, ..., up to t_end, and t_end itself.", false),
    ("physical", "Dimensional mode (SI units): derives physics.alpha (eq. 2.13) and T_g (eq. 2.10), both with the bed's excess density, physics.density_ratio from the two excess densities and, if given in metres, the deposit size (bed.thickness = 1). delta_rho, eta, b, m and bed_thickness are required. Example: data/scenes/sulphide.toml.", true),
    ("sweep", "Used by `levee sweep` (ignored by `levee run`): every combination of the listed values is a member. Example: data/scenes/paper/fig8a.toml.", true),
];

macro_rules! key {
    ($sec:literal, $name:literal, $default:expr, $range:expr, $doc:literal, $get:expr) => {
        key!($sec, $name, $default, "", $range, "", $doc, $get)
    };
    ($sec:literal, $name:literal, $default:expr, $example:literal, $range:expr, $note:literal,
     $doc:literal, $get:expr) => {
        Key {
            section: $sec,
            name: $name,
            default: $default,
            example: $example,
            range: $range,
            note: $note,
            doc: $doc,
            get: $get,
        }
    };
}

fn phys(s: &Scene, f: fn(&Physical) -> Option<f64>) -> Value<'_> {
    s.physical
        .as_ref()
        .and_then(f)
        .map_or(Value::Unset, Value::Num)
}

fn sweep(s: &Scene, f: fn(&Sweep) -> &[f64]) -> Value<'_> {
    s.sweep.as_ref().map_or(Value::Unset, |w| Value::Nums(f(w)))
}

/// Every key of a scene, in the order `levee scene` prints them.
#[rustfmt::skip]
pub const KEYS: &[Key] = &[
    key!("", "name", Some("\"figure2\""), Range::Name,
        "Name of the run; the default output file is \"<name>.h5\".", |s| Value::Text(&s.name)),
    key!("", "t_end", Some("1e5"), Range::Positive,
        "Final (dimensionless) time of the simulation.", |s| Value::Num(s.t_end)),
    key!("physics", "mu_s", Some("0.25"), Range::NonNegative,
        "Yield gradient: the bed flows only where the free-surface slope |dH/dx| exceeds mu_s (eqs. 2.4, 2.7).",
        |s| Value::Num(s.physics.mu_s)),
    key!("physics", "alpha", Some("1.0"), Range::Positive,
        "Viscosity ratio alpha = b sqrt(m L drho g) / eta (eq. 2.13): the granular \"viscosity\" relative to that of the liquid.",
        |s| Value::Num(s.physics.alpha)),
    key!("physics", "density_ratio", Some("1.0"), Range::Positive,
        "Density ratio r = drho_liquid / drho_bed of the two layers' excess densities (docs/theory/density-ratio.md); 1 is the paper's model. For r > 1 the model is ill posed wherever the bed yields under the liquid: the run reports it (diagnostic illposed_length).",
        |s| Value::Num(s.physics.density_ratio)),
    key!("bed", "thickness", Some("1.0"), Range::Positive,
        "Initial thickness of the flat granular bed (the length scale L).",
        |s| Value::Num(s.bed.thickness)),
    key!("deposit", "shape", Some("\"triangle\""), Range::OneOf(&["triangle", "quartic", "parabola"]),
        "Analytic shape of the deposit: \"triangle\" (fig 2), \"quartic\" (fig 7d) or \"parabola\"; ignored when `profile` is given.",
        |_| Value::Other),
    key!("deposit", "height", Some("1.0"), Range::Positive, "Maximum thickness of the deposit.",
        |s| Value::Num(s.deposit.height)),
    key!("deposit", "half_width", Some("1.0"), "", Range::Positive,
        " with |deposit.centre| + deposit.half_width < domain.half_width",
        "Half-width: the deposit occupies [centre - half_width, centre + half_width].",
        |s| Value::Num(s.deposit.half_width)),
    key!("deposit", "centre", Some("0.0"), Range::Finite, "Position of the centre of the deposit.",
        |s| Value::Num(s.deposit.centre)),
    key!("deposit", "profile", None, "\"deposit.csv\"",
        Range::Rule("the path of a readable CSV file of rows `x, h_u`"), "",
        "CSV file of the initial deposit thickness against x; overrides shape, height, half_width and centre. A relative path is resolved against the scene file's directory.",
        |_| Value::Other),
    key!("domain", "geometry", Some("\"planar\""), Range::OneOf(&["planar", "axisymmetric"]),
        "\"planar\" (the model on a line, x in [-X, X]) or \"axisymmetric\" (the same model on a radius, r in [0, X], with a symmetry condition on the axis: the deposit is a solid of revolution about r = 0, triangle a cone, quartic a quartic of revolution, with deposit.centre = 0; volumes are 2 pi int h r dr, dx = X / N, and symmetric and mirror do not apply).",
        |_| Value::Other),
    key!("domain", "half_width", Some("10.0"), Range::Positive,
        "Half-width X of the domain [-X, X] (its radius when axisymmetric); zero-gradient ends.",
        |s| Value::Num(s.domain.half_width)),
    key!("domain", "cells", None, "5000", Range::IntIn(super::MIN_CELLS, super::MAX_CELLS),
        ", even when domain.symmetric = true", "Number of grid cells N.",
        |s| s.domain.cells.map_or(Value::Unset, Value::Int)),
    key!("domain", "dx", Some("0.0105042"), "", Range::Positive,
        " giving 2 * domain.half_width / dx cells in [8, 10000000] (domain.half_width / dx when axisymmetric)",
        "Grid spacing: 0.0105042 (N = 1904 on the default domain, divisible by 8 for output.error_estimate) is, of the grids tried with the default limiter and moving mesh (N = 1600, 1800, 1900, 1904, 2000), the coarsest whose trapped fraction at t = 1e5 is within 1e-3 of the converged 0.5698, in no more time than N = 2000 took with the classic minmod (BENCHMARKS.md, \"Accuracy per second\"); the paper's own grid is data/scenes/figure2-paper.toml.",
        |s| s.domain.dx.map_or(Value::Unset, Value::Num)),
    key!("domain", "symmetric", Some("true"), Range::Bool,
        "Grid symmetric about x = 0 while avoiding it (needs an even N).", |_| Value::Other),
    key!("domain", "mirror", Some("\"auto\""), Range::Rule("true, false or \"auto\""),
        "Solve only x > 0 with a mirror condition at x = 0: half the unknowns, the same results up to round-off; files still hold the whole domain. \"auto\": whenever the scene is symmetric (planar, symmetric = true, deposit.centre = 0, no deposit.profile); true: always (an error if the scene is not symmetric); false: never.",
        |_| Value::Other),
    key!("domain", "mesh", Some("\"auto\""), Range::OneOf(&["auto", "uniform", "moving"]),
        "\"moving\": the cells on nodes that follow the liquid fronts (conservative ALE; outputs remapped onto the uniform grid of the same N); \"uniform\": the paper's fixed grid; \"auto\": moving for a planar scene advanced by BDF, else uniform (axisymmetric; RK4, the paper's reference, on the paper's grid).",
        |_| Value::Other),
    key!("domain", "mesh_relax", Some("0.1"), Range::Positive,
        "Moving mesh: relaxation time of the slowest mode of the nodes towards their equidistributed positions, times alpha^(-2/3) when alpha > 1 (the mesh has to keep up with a faster front). Figure 2 at N = 2500: 1e-3 / 1e-2 / 0.1 / 0.3 take 22 159 / 16 834 / 8 857 / 8 975 steps at the same accuracy; 1 is too slow for the mesh to follow the front (validation/converge/MESH_STUDY.md).",
        |s| Value::Num(s.domain.mesh_relax)),
    key!("domain", "mesh_liquid_fraction", Some("0.8"), Range::Open(0.0, 1.0),
        "Moving mesh: fraction of the cells between the fronts; the rest grade outwards over the film. Figure 2 at N = 2000: 0.6 / 0.7 / 0.8 / 0.9 give L1/V at t = 1e5 of 4.6e-3 / 3.3e-3 / 2.9e-3 / 1.7e-3 but at t = 16 of 1.6e-3 / 1.2e-3 / 1.3e-3 / 3.2e-3 (the film zone then too coarse for the early front; validation/converge/MESH_STUDY.md).",
        |s| Value::Num(s.domain.mesh_liquid_fraction)),
    key!("domain", "mesh_match", Some("1.0"), Range::Positive,
        "Moving mesh: first film cell over last liquid cell at the start.",
        |s| Value::Num(s.domain.mesh_match)),
    key!("domain", "mesh_relax_stretch", Some("4"), Range::IntIn(0, 8),
        "Moving mesh: a relaxing node whose cells have stretched to s times their initial mean width relaxes s^p times slower (p this key; 0: never slowed). The fastest mesh modes relax at a rate ~ n^2 / mesh_relax, whose round-off outgrows Newton's tolerance (~ 1/N) late in a fine run: figure 2 at N = 8000 takes 14 107 steps (5 534 Newton failures) at p = 0 and 8 523 (1 663) at p = 4 with the same results (BENCHMARKS.md, \"Why the steps triple from N = 4000 to 8000\").",
        |s| Value::Int(s.domain.mesh_relax_stretch)),
    key!("regularisation", "film", Some("1e-5"), Range::NonNegative,
        "Thin viscous film coating the whole bed in addition to the deposit, keeping gradients finite at its edge.",
        |s| Value::Num(s.regularisation.film)),
    key!("regularisation", "delta", Some("1e-9"), Range::Positive,
        "Constant under the square root of the smoothed yield function (A1): max(0, s) ~ (s + sqrt(s^2 + delta)) / 2.",
        |s| Value::Num(s.regularisation.delta)),
    key!("regularisation", "local_speed", Some("\"per-layer\""), Range::OneOf(&["per-layer", "spectral"]),
        "Local speed of the Kurganov-Tadmor numerical viscosity at each face: \"per-layer\" (the diagonal of the flux Jacobian, one speed per layer) or \"spectral\" (its spectral radius, one speed for both layers).",
        |_| Value::Other),
    key!("regularisation", "limiter_theta", Some("1.5"), Range::Closed(1.0, 2.0),
        "theta of the Kurganov-Tadmor generalised minmod limiter, minmod(theta a, (a + b)/2, theta b) of the one-sided slopes a, b: 1 is the classic minmod (the most dissipative), 2 the least; 1.5 halves the trapped fraction's error at the same cost (docs/results.md, \"The limiter\").",
        |s| Value::Num(s.regularisation.limiter_theta)),
    key!("solver", "method", Some("\"bdf\""), Range::OneOf(&["bdf", "rk4"]),
        "\"bdf\" (adaptive implicit BDF) or \"rk4\" (fixed-step explicit Runge-Kutta, as in the paper).",
        |_| Value::Other),
    key!("solver", "rtol", Some("1e-6"), Range::Open(0.0, 1.0), "Relative error tolerance (bdf).",
        |s| Value::Num(s.solver.rtol)),
    key!("solver", "atol", Some("1e-8"), Range::Positive, "Absolute error tolerance (bdf).",
        |s| Value::Num(s.solver.atol)),
    key!("solver", "rk4_factor", Some("0.25"), Range::Positive,
        "RK4 step: dt = rk4_factor dx^2 / alpha (paper: 0.25).", |s| Value::Num(s.solver.rk4_factor)),
    key!("solver", "max_steps", Some("10000000"), Range::IntAtLeast(1),
        "Maximum number of time steps before the run is abandoned.",
        |s| Value::Int(s.solver.max_steps)),
    key!("solver", "newton", Some("\"auto\""), Range::OneOf(&["auto", "modified", "full"]),
        "BDF's Newton iteration: \"modified\" (diffsol's: the matrix of the step's start) or \"full\" (an update far above the tolerance is replaced by a Newton solve with the matrix refreshed at every iterate, so that a face starting to yield within a step does not cut it); \"auto\": full on the moving mesh, modified on the uniform grid.",
        |_| Value::Other),
    key!("solver", "pivot_threshold", Some("1e-3"), Range::LeftOpen(0.0, 1.0),
        "BDF's banded LU keeps the diagonal as the pivot while it is at least this fraction of the largest entry below it in its column (1: LAPACK's partial pivoting). Partial pivoting interchanged rows in 81 % of the columns of figure 2's Newton matrices, doubling the factorisation's work; 1e-3 (UMFPACK's value for its diagonal-preferring strategy) in 3 %.",
        |s| Value::Num(s.solver.pivot_threshold)),
    key!("output", "file", None, "\"figure2.h5\"", Range::NonEmptyPath, "",
        "Output HDF5 file; default \"<name>.h5\" in the current directory.",
        |s| s.output.file.as_deref().map_or(Value::Unset, Value::Path)),
    key!("output", "times", Some("[0.01, 0.1, 1.0, 4.0, 16.0, 50.0, 64.0, 1000.0, 5000.0, 1e5]"),
        Range::Rule("an array of finite numbers in (0, t_end], strictly increasing"),
        "Explicit output times; the default, the paper's figure times (figures 2-6), stops at t_end by itself (so changing t_end alone works).", |_| Value::Other),
    key!("output", "per_decade", Some("10"), "", Range::IntAtLeast(0),
        ", at most 1000000 output times in all",
        "Log-spaced output times per decade, from t_min; 0 disables the series.",
        |s| Value::Int(s.output.per_decade)),
    key!("output", "t_min", Some("0.01"), Range::Positive, "Start of the log-spaced series.",
        |s| Value::Num(s.output.t_min)),
    key!("output", "trajectory", Some("true"), Range::Bool,
        "Store the profiles h_u, h_l at every output time (/trajectory); false: only the diagnostics and the final state.", |_| Value::Other),
    key!("output", "checkpoint_steps", Some("500"), Range::IntAtLeast(0),
        "Checkpoint the full solver state (the /checkpoint group, overwritten in place; `levee resume FILE.h5` continues from it) at least every this many accepted steps; 0: only by time.",
        |s| Value::Int(s.output.checkpoint_steps)),
    key!("output", "checkpoint_seconds", Some("30.0"), Range::Positive,
        "... and at least every this many seconds of wall time.",
        |s| Value::Num(s.output.checkpoint_seconds)),
    key!("output", "error_estimate", Some("false"), "", Range::Bool,
        " (needs domain.cells divisible by 4, by 8 when domain.symmetric = true, and N / 4 >= 8)",
        "Every run's own error bar: after the run, the same scene on N / 2 and N / 4 cells (the same mesh kind; about a third of the run's cost) gives, at every output time, each diagnostic's Richardson extrapolation, observed order and GCI (group /diagnostics_extrapolated, and the summary line); where the three grids are not in the asymptotic range they are NaN and the summary says so.",
        |_| Value::Other),
    key!("physical", "delta_rho", None, "1000.0", Range::Positive, "",
        "Excess density of the bed over the ambient (grain density times solid fraction, kg/m^3), and of the liquid too unless delta_rho_liquid is given; required.", |s| phys(s, |p| p.delta_rho)),
    key!("physical", "delta_rho_liquid", None, "1000.0", Range::Positive, "",
        "Excess density of the liquid over the ambient (kg/m^3); default delta_rho. Replaces physics.density_ratio by delta_rho_liquid / delta_rho.", |s| phys(s, |p| p.delta_rho_liquid)),
    key!("physical", "g", None, "9.81", Range::Positive, "", "Gravity (m/s^2); default 9.81.",
        |s| phys(s, |p| p.g)),
    key!("physical", "eta", None, "20.0", Range::Positive, "",
        "Liquid dynamic viscosity (Pa s); required.", |s| phys(s, |p| p.eta)),
    key!("physical", "b", None, "1.0", Range::Positive, "",
        "Constant b of the linearised mu(I) law (2.4); required.", |s| phys(s, |p| p.b)),
    key!("physical", "m", None, "4e-4", Range::Positive, "",
        "Grain mass per unit length (kg/m); required.", |s| phys(s, |p| p.m)),
    key!("physical", "bed_thickness", None, "1.0", Range::Positive, "",
        "Initial bed thickness L (m), the length scale; required.", |s| phys(s, |p| p.bed_thickness)),
    key!("physical", "deposit_height", None, "0.5", Range::Positive, "",
        "Deposit maximum thickness (m); replaces deposit.height.", |s| phys(s, |p| p.deposit_height)),
    key!("physical", "deposit_half_width", None, "2.0", Range::Positive, "",
        "Deposit half-width (m); replaces deposit.half_width.", |s| phys(s, |p| p.deposit_half_width)),
    key!("physical", "gamma", None, "0.3", Range::Positive, "",
        "Interfacial tension (N/m): with contact_angle and grain_diameter, the capillary entry thickness 2 gamma |cos theta| / (a drho g), a = d/6, is reported.",
        |s| phys(s, |p| p.gamma)),
    key!("physical", "contact_angle", None, "150.0", Range::Closed(0.0, 180.0), " degrees",
        "Contact angle of the liquid on the grains (degrees).", |s| phys(s, |p| p.contact_angle)),
    key!("physical", "grain_diameter", None, "5e-4", Range::Positive, "",
        "Grain diameter d (m).", |s| phys(s, |p| p.grain_diameter)),
    key!("sweep", "mu_s", None, "[0.1, 0.2]", Range::NonNegative, " (each value)", "Values of physics.mu_s.",
        |s| sweep(s, |w| &w.mu_s)),
    key!("sweep", "alpha", None, "[1.0, 10.0]", Range::Positive, " (each value)", "Values of physics.alpha.",
        |s| sweep(s, |w| &w.alpha)),
    key!("sweep", "shape", None, "[\"triangle\", \"quartic\"]",
        Range::Rule("an array of \"triangle\", \"quartic\", \"parabola\""), "",
        "Deposit shapes.", |_| Value::Other),
    key!("sweep", "dx", None, "[0.02, 0.01, 0.005]", Range::Positive, " (each value)",
        "Grid spacings domain.dx; with several, levee sweep also writes richardson.csv (per point, the Richardson estimate of the trapped fraction and its error bar).",
        |s| sweep(s, |w| &w.dx)),
    key!("sweep", "equal_volume", None, "true", Range::Bool, "",
        "Keep the base deposit's volume when the shape changes (by scaling the height); default true.",
        |_| Value::Other),
];

/// The key `section.name` (`name` at the top level).
pub fn key(section: &str, name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.section == section && k.name == name)
}

/// The keys of a section (`""`: the top level), or `None` for an unknown section.
pub fn section_keys(section: &str) -> Option<Vec<&'static str>> {
    let known = section.is_empty() || SECTIONS.iter().any(|(s, _, _)| *s == section);
    known.then(|| {
        KEYS.iter()
            .filter(|k| k.section == section)
            .map(|k| k.name)
            .collect()
    })
}

/// The section names, comma-separated.
pub fn section_names() -> String {
    SECTIONS.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
}

/// The default of `section.name` from [`KEYS`], as a value of the field's type.
///
/// Panics if the key or its default is missing: a programming error caught by every test.
pub fn key_default<T: serde::de::DeserializeOwned>(field: &str) -> T {
    let (section, name) = field.split_once('.').unwrap_or(("", field));
    let text = key(section, name)
        .and_then(|k| k.default)
        .unwrap_or_else(|| panic!("no default for scene key {field}"));
    let value: toml::Value = text
        .parse()
        .unwrap_or_else(|e| panic!("default of {field}: {e}"));
    T::deserialize(value).unwrap_or_else(|e| panic!("default of {field}: {e}"))
}

/// Range check of every key of a scene (or of one section): the first value out of range, as
/// `(field, shown value, reason)`.
pub fn check_ranges(scene: &Scene, section: Option<&str>) -> Result<(), (String, String, String)> {
    for k in KEYS
        .iter()
        .filter(|k| section.is_none_or(|s| s == k.section))
    {
        if let Err((index, shown)) = k.range.check(&(k.get)(scene)) {
            let field = match index {
                Some(i) => format!("{}[{i}]", k.field()),
                None => k.field(),
            };
            return Err((field, shown, format!("must be {}", k.rule())));
        }
    }
    Ok(())
}

fn wrap_comment(text: &str, out: &mut String) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() + 1 + word.len() > 90 && line.len() > 1 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

const HEADER: &str = "levee scene: the run of figure 2 of Hinton & Slim (2023), a triangular \
    viscous deposit on a granular bed with mu_s = 0.25 and alpha = 1, integrated to t = 1e5. \
    This is the built-in default scene (`levee scene` prints it from the table of keys in \
    src/scene/keys.rs). Every key is optional: a scene names only what it changes, and any key \
    can be set on the command line as `section.key=value` (or `key=value` at the top level). \
    Unknown sections or keys are errors; integers are accepted for float keys. Everything is \
    dimensionless: lengths are scaled by the initial bed thickness L, times by the granular \
    shearing time scale T_g (eq. 2.10).";

/// The default scene as TOML with every key documented (`levee scene`); equal to
/// `data/scenes/figure2.toml` ([`super::DEFAULT_SCENE_TOML`]).
pub fn documented_default() -> String {
    let mut out = String::new();
    wrap_comment(HEADER, &mut out);
    let keys_of = |section: &str, optional: bool, out: &mut String| {
        for k in KEYS.iter().filter(|k| k.section == section) {
            out.push('\n');
            wrap_comment(&format!("{} Must be {}.", k.doc, k.rule()), out);
            match (k.default, optional) {
                (Some(d), false) => out.push_str(&format!("{} = {d}\n", k.name)),
                (_, _) => out.push_str(&format!(
                    "# {} = {}\n",
                    k.name,
                    k.default.unwrap_or(k.example)
                )),
            }
        }
    };
    keys_of("", false, &mut out);
    for &(section, doc, optional) in SECTIONS {
        out.push('\n');
        if optional {
            wrap_comment(
                &format!("Optional section, absent by default. {doc}"),
                &mut out,
            );
            out.push_str(&format!("# [{section}]\n"));
        } else {
            out.push_str(&format!("[{section}]\n"));
            wrap_comment(doc, &mut out);
        }
        keys_of(section, optional, &mut out);
    }
    out
}

// The defaults of the section structs, read from the table (serde fills missing keys from them).

impl Default for Scene {
    fn default() -> Self {
        Scene {
            name: key_default("name"),
            t_end: key_default("t_end"),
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
            mu_s: key_default("physics.mu_s"),
            alpha: key_default("physics.alpha"),
            density_ratio: key_default("physics.density_ratio"),
        }
    }
}

impl Default for Bed {
    fn default() -> Self {
        Bed {
            thickness: key_default("bed.thickness"),
        }
    }
}

impl Default for Deposit {
    fn default() -> Self {
        Deposit {
            shape: key_default("deposit.shape"),
            height: key_default("deposit.height"),
            half_width: key_default("deposit.half_width"),
            centre: key_default("deposit.centre"),
            profile: None,
        }
    }
}

impl Default for Domain {
    fn default() -> Self {
        Domain {
            geometry: key_default("domain.geometry"),
            half_width: key_default("domain.half_width"),
            cells: None,
            dx: Some(key_default("domain.dx")),
            symmetric: key_default("domain.symmetric"),
            mirror: key_default("domain.mirror"),
            mesh: key_default("domain.mesh"),
            mesh_relax: key_default("domain.mesh_relax"),
            mesh_liquid_fraction: key_default("domain.mesh_liquid_fraction"),
            mesh_match: key_default("domain.mesh_match"),
            mesh_relax_stretch: key_default("domain.mesh_relax_stretch"),
        }
    }
}

impl Default for Regularisation {
    fn default() -> Self {
        Regularisation {
            film: key_default("regularisation.film"),
            delta: key_default("regularisation.delta"),
            local_speed: key_default("regularisation.local_speed"),
            limiter_theta: key_default("regularisation.limiter_theta"),
        }
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            method: key_default("solver.method"),
            rtol: key_default("solver.rtol"),
            atol: key_default("solver.atol"),
            rk4_factor: key_default("solver.rk4_factor"),
            max_steps: key_default("solver.max_steps"),
            newton: key_default("solver.newton"),
            pivot_threshold: key_default("solver.pivot_threshold"),
        }
    }
}

impl Default for Output {
    fn default() -> Self {
        Output {
            file: None,
            times: key_default("output.times"),
            per_decade: key_default("output.per_decade"),
            t_min: key_default("output.t_min"),
            trajectory: key_default("output.trajectory"),
            checkpoint_steps: key_default("output.checkpoint_steps"),
            checkpoint_seconds: key_default("output.checkpoint_seconds"),
            error_estimate: key_default("output.error_estimate"),
        }
    }
}
