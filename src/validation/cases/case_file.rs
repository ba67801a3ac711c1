//! Validation cases as data: a scene (overrides of the default scene), case parameters, and
//! the bounds each measured number must meet, per mode (`fast` for `cargo test`, `full` for
//! the committed report). The files live in `validation/cases/` and are embedded here.

use toml::{Table, Value};

/// The case files, embedded (name, text). A file without a `[fast]` table is full-only: it
/// runs with `levee validate --full` and never in `cargo test` (its runs take minutes).
pub const CASE_FILES: [(&str, &str); 17] = [
    (
        "huppert",
        include_str!("../../../validation/cases/huppert.toml"),
    ),
    (
        "huppert_axisym",
        include_str!("../../../validation/cases/huppert_axisym.toml"),
    ),
    (
        "stage1",
        include_str!("../../../validation/cases/stage1.toml"),
    ),
    (
        "conservation",
        include_str!("../../../validation/cases/conservation.toml"),
    ),
    (
        "conservation_axisym",
        include_str!("../../../validation/cases/conservation_axisym.toml"),
    ),
    (
        "symmetry",
        include_str!("../../../validation/cases/symmetry.toml"),
    ),
    (
        "jacobian",
        include_str!("../../../validation/cases/jacobian.toml"),
    ),
    (
        "bdf_vs_rk4",
        include_str!("../../../validation/cases/bdf_vs_rk4.toml"),
    ),
    ("grid", include_str!("../../../validation/cases/grid.toml")),
    (
        "regularisation",
        include_str!("../../../validation/cases/regularisation.toml"),
    ),
    (
        "converged_alpha",
        include_str!("../../../validation/cases/converged_alpha.toml"),
    ),
    (
        "density_flux",
        include_str!("../../../validation/cases/density_flux.toml"),
    ),
    (
        "density_one",
        include_str!("../../../validation/cases/density_one.toml"),
    ),
    (
        "density_conservation",
        include_str!("../../../validation/cases/density_conservation.toml"),
    ),
    (
        "huppert_density",
        include_str!("../../../validation/cases/huppert_density.toml"),
    ),
    (
        "grid_density_light",
        include_str!("../../../validation/cases/grid_density_light.toml"),
    ),
    (
        "grid_density_heavy",
        include_str!("../../../validation/cases/grid_density_heavy.toml"),
    ),
];

/// Fast subset (coarse, seconds) or the full suite (the committed report).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Fast,
    Full,
}

impl Mode {
    pub fn key(self) -> &'static str {
        match self {
            Mode::Fast => "fast",
            Mode::Full => "full",
        }
    }
}

/// Whether the embedded case `name` runs in `mode`: every case runs in the full mode, and in
/// the fast mode those whose file has a `[fast]` table.
pub fn runs_in(name: &str, mode: Mode) -> bool {
    mode == Mode::Full
        || CASE_FILES.iter().any(|(n, t)| {
            *n == name
                && t.parse::<Table>()
                    .is_ok_and(|t| t.get(Mode::Fast.key()).is_some_and(Value::is_table))
        })
}

/// The mesh a case runs on: the paper's uniform whole-domain grid, or the default mesh
/// (`domain.mesh = "auto"` with the scene's other defaults, `domain.mirror = "auto"`
/// included: what `levee run` solves; the moving mesh for every planar BDF case).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshChoice {
    Uniform,
    Default,
}

impl MeshChoice {
    /// The suffix of the default mesh's result, table and plot names (`huppert_moving`).
    pub const DEFAULT_SUFFIX: &'static str = "_moving";
}

/// A bound on one measured number.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bound {
    pub metric: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Bound {
    /// Whether `value` meets the bound (NaN never does).
    pub fn holds(&self, value: f64) -> bool {
        !value.is_nan()
            && self.min.is_none_or(|m| value >= m)
            && self.max.is_none_or(|m| value <= m)
    }
    pub fn describe(&self) -> String {
        match (self.min, self.max) {
            (Some(a), Some(b)) => format!("in [{a:e}, {b:e}]"),
            (Some(a), None) => format!(">= {a:e}"),
            (None, Some(b)) => format!("<= {b:e}"),
            (None, None) => "any".into(),
        }
    }
}

/// One case in one mode.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub title: String,
    /// Scene overrides (`section.key=value`) on the default scene: the common ones, then the
    /// mode's.
    pub set: Vec<String>,
    /// Case parameters: `[params]` overlaid by `[<mode>.params]`.
    pub params: Table,
    pub bounds: Vec<Bound>,
    /// The mesh it runs on (the uniform grid unless [`Case::on_default_mesh`]).
    pub mesh: MeshChoice,
    /// `[<mode>.moving_bounds]`: bounds that replace or add to `bounds` on the default mesh.
    pub moving_bounds: Vec<Bound>,
}

fn strings(v: Option<&Value>) -> Result<Vec<String>, String> {
    match v {
        None => Ok(vec![]),
        Some(Value::Array(a)) => a
            .iter()
            .map(|x| {
                x.as_str()
                    .map(str::to_string)
                    .ok_or("`set` entries must be strings".into())
            })
            .collect(),
        Some(_) => Err("`set` must be an array of strings".into()),
    }
}

impl Case {
    /// Parse a case file for `mode`.
    pub fn parse(text: &str, mode: Mode) -> Result<Case, String> {
        let t: Table = text.parse().map_err(|e| format!("{e}"))?;
        let name = t
            .get("name")
            .and_then(Value::as_str)
            .ok_or("case needs `name`")?
            .to_string();
        let title = t
            .get("title")
            .and_then(Value::as_str)
            .unwrap_or(&name)
            .to_string();
        let err = |e: String| format!("case {name}: {e}");
        let mut set = strings(t.get("set")).map_err(err)?;
        let mut params = t
            .get("params")
            .and_then(Value::as_table)
            .cloned()
            .unwrap_or_default();
        let mut bounds = vec![];
        let mut moving_bounds = vec![];
        if let Some(m) = t.get(mode.key()).and_then(Value::as_table) {
            set.extend(strings(m.get("set")).map_err(err)?);
            if let Some(p) = m.get("params").and_then(Value::as_table) {
                for (k, v) in p {
                    params.insert(k.clone(), v.clone());
                }
            }
            let read = |key: &str, into: &mut Vec<Bound>| {
                if let Some(b) = m.get(key).and_then(Value::as_table) {
                    for (metric, v) in b {
                        let get = |k: &str| v.get(k).and_then(as_f64);
                        into.push(Bound {
                            metric: metric.clone(),
                            min: get("min"),
                            max: get("max"),
                        });
                    }
                }
            };
            read("bounds", &mut bounds);
            read("moving_bounds", &mut moving_bounds);
        }
        Ok(Case {
            name,
            title,
            set,
            params,
            bounds,
            mesh: MeshChoice::Uniform,
            moving_bounds,
        })
    }

    /// The same case on the default mesh: the same bounds, except a metric that the case file
    /// bounds differently on the moving mesh (`[<mode>.moving_bounds]`, each with the reason).
    pub fn on_default_mesh(&self) -> Case {
        let mut bounds = self.bounds.clone();
        for b in &self.moving_bounds {
            match bounds.iter_mut().find(|a| a.metric == b.metric) {
                Some(a) => *a = b.clone(),
                None => bounds.push(b.clone()),
            }
        }
        Case {
            bounds,
            mesh: MeshChoice::Default,
            ..self.clone()
        }
    }

    /// The embedded case `name` in `mode`.
    pub fn load(name: &str, mode: Mode) -> Result<Case, String> {
        let text = CASE_FILES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or(format!("no case named {name}"))?;
        Case::parse(text, mode)
    }

    pub fn f64(&self, key: &str) -> Result<f64, String> {
        self.params
            .get(key)
            .and_then(as_f64)
            .ok_or(format!("case {}: params.{key} (number) missing", self.name))
    }

    pub fn f64s(&self, key: &str) -> Result<Vec<f64>, String> {
        self.params
            .get(key)
            .and_then(Value::as_array)
            .and_then(|a| a.iter().map(as_f64).collect::<Option<Vec<f64>>>())
            .ok_or(format!(
                "case {}: params.{key} (array of numbers) missing",
                self.name
            ))
    }

    /// An array of strings; a missing key is an error.
    pub fn strs(&self, key: &str) -> Result<Vec<String>, String> {
        self.params
            .get(key)
            .and_then(Value::as_array)
            .and_then(|a| {
                a.iter()
                    .map(|v| v.as_str().map(String::from))
                    .collect::<Option<Vec<String>>>()
            })
            .ok_or(format!(
                "case {}: params.{key} (array of strings) missing",
                self.name
            ))
    }

    pub fn str(&self, key: &str) -> Option<&str> {
        self.params.get(key).and_then(Value::as_str)
    }
}

fn as_f64(v: &Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_file_parses_in_its_modes_with_bounds() {
        for (name, text) in CASE_FILES {
            for mode in [Mode::Fast, Mode::Full] {
                if !runs_in(name, mode) {
                    continue;
                }
                let c = Case::parse(text, mode).unwrap();
                assert_eq!(c.name, name);
                assert!(!c.bounds.is_empty(), "{name} {mode:?} has no bounds");
            }
        }
    }

    #[test]
    fn a_case_without_fast_table_is_full_only() {
        assert!(runs_in("converged_alpha", Mode::Full));
        assert!(!runs_in("converged_alpha", Mode::Fast));
        assert!(runs_in("grid", Mode::Fast) && runs_in("grid", Mode::Full));
        assert!(!runs_in("no_such_case", Mode::Fast));
    }

    #[test]
    fn the_default_mesh_keeps_the_bounds_but_those_the_case_file_sets_for_it() {
        let c = Case::load("huppert", Mode::Fast).unwrap();
        let m = c.on_default_mesh();
        assert_eq!((c.mesh, m.mesh), (MeshChoice::Uniform, MeshChoice::Default));
        assert_eq!(c.bounds.len(), m.bounds.len());
        let bed = |c: &Case| {
            c.bounds
                .iter()
                .find(|b| b.metric == "bed_change_dx0.01")
                .and_then(|b| b.max)
        };
        assert_eq!((bed(&c), bed(&m)), (Some(1e-9), Some(1e-7)));
        for (a, b) in c.bounds.iter().zip(&m.bounds) {
            assert!(a == b || a.metric == "bed_change_dx0.01", "{a:?} {b:?}");
        }
    }

    #[test]
    fn bounds_reject_nan_and_out_of_range() {
        let b = Bound {
            metric: "e".into(),
            min: Some(1.0),
            max: Some(2.0),
        };
        assert!(b.holds(1.5));
        assert!(!b.holds(2.5) && !b.holds(0.5) && !b.holds(f64::NAN));
    }
}
