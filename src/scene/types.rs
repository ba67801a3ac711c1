//! The scene's types: one struct per section, with serde's parsing (unknown keys are errors,
//! float keys accept integers) and the quantities derived from a scene (cells, dx, output
//! times). Keys, defaults, ranges and docs are in the table of [`super::keys`].

use std::fmt;
use std::path::PathBuf;

use serde::{Deserialize, Deserializer, Serialize};

use crate::model::grid::{Geometry, Grid};
pub use crate::model::initial::Shape;
use crate::model::initial::{InitialDeposit, Mound, Profile};
pub use crate::model::physics::flux::LocalSpeed;

/// Smallest allowed number of grid cells.
pub const MIN_CELLS: usize = 8;
/// Largest allowed number of grid cells.
pub const MAX_CELLS: usize = 10_000_000;
/// Largest number of log-spaced output times `output.per_decade` may produce.
pub const MAX_LOG_OUTPUT_TIMES: usize = 1_000_000;

/// Relative tolerance used to merge output times and to compare `dx` with
/// `2 X / cells`.
pub(super) const REL_TOL: f64 = 1e-9;

/// A complete run description. Keys, defaults and ranges: [`super::keys::KEYS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Name of the run, used for the default output file `<name>.h5`.
    pub name: String,
    /// Final (dimensionless) time of the simulation.
    #[serde(deserialize_with = "de_f64")]
    pub t_end: f64,
    /// `[physics]`: the two dimensionless parameters.
    pub physics: Physics,
    /// `[bed]`: the granular bed.
    pub bed: Bed,
    /// `[deposit]`: the initial viscous deposit.
    pub deposit: Deposit,
    /// `[domain]`: the domain and its grid.
    pub domain: Domain,
    /// `[regularisation]`: the regularisations of Appendix A.
    pub regularisation: Regularisation,
    /// `[solver]`: time integration.
    pub solver: SolverSettings,
    /// `[output]`: what is written, and when.
    pub output: Output,
    /// `[physical]`: optional SI parameters (dimensional mode, [`crate::scene::dimensional`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub physical: Option<crate::scene::dimensional::Physical>,
    /// `[sweep]`: optional sweep for `levee sweep` ([`crate::scene::sweep`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<crate::scene::sweep::Sweep>,
}

/// `[physics]`: the dimensionless parameters `mu_s` and `alpha` (paper §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// Yield gradient `mu_s` (eqs. 2.4, 2.7).
    #[serde(deserialize_with = "de_f64")]
    pub mu_s: f64,
    /// Viscosity ratio `alpha = b sqrt(m L Δρ g) / η` (eq. 2.13), with the bed's `Δρ_l`.
    #[serde(deserialize_with = "de_f64")]
    pub alpha: f64,
    /// Density ratio `r = Δρ_u / Δρ_l` of the liquid's excess density to the bed's
    /// (docs/theory/density-ratio.md); 1 is the paper's model.
    #[serde(deserialize_with = "de_f64")]
    pub density_ratio: f64,
}

/// `[bed]`: the granular layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Bed {
    /// Initial thickness of the (flat) granular bed, `h_l(x, 0)`.
    #[serde(deserialize_with = "de_f64")]
    pub thickness: f64,
}

/// `[deposit]`: the initial viscous deposit on top of the bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Deposit {
    /// Analytic shape (ignored when `profile` is given).
    pub shape: Shape,
    /// Maximum thickness of the deposit.
    #[serde(deserialize_with = "de_f64")]
    pub height: f64,
    /// Half-width of the deposit.
    #[serde(deserialize_with = "de_f64")]
    pub half_width: f64,
    /// Position of the centre of the deposit.
    #[serde(deserialize_with = "de_f64")]
    pub centre: f64,
    /// Optional CSV file of the deposit thickness against `x`; overrides the analytic shape.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<PathBuf>,
}

/// `[domain]`: the computational domain `[-half_width, half_width]` and its
/// uniform grid of `N` cells of width `dx = 2 half_width / N`; or, with
/// `geometry = "axisymmetric"`, the radius `[0, half_width]` and `N` annuli of
/// width `dx = half_width / N`.
///
/// Give the grid by `cells` or by `dx`. A scene that sets only `cells` gets
/// exactly that many cells (the default `dx` is then dropped); one that sets
/// only `dx` gets `N = round(2 half_width / dx)`; if both are given they must
/// agree. Likewise a command-line override of one of them replaces the other.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "DomainToml")]
pub struct Domain {
    /// `Planar` (the model on a line) or `Axisymmetric` (on a radius, symmetry on the axis).
    pub geometry: Geometry,
    /// Half-width `X` of the domain `[-X, X]` (zero-gradient ends); the radius on annuli.
    pub half_width: f64,
    /// Number of grid cells `N`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cells: Option<usize>,
    /// Grid spacing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dx: Option<f64>,
    /// Grid symmetric about `x = 0` with no point at `x = 0` (Appendix A).
    pub symmetric: bool,
    /// Whether to solve only `x > 0` with a mirror (zero-flux) condition at `x = 0`:
    /// `Auto` does so whenever the scene is symmetric ([`Scene::solves_half_domain`]).
    pub mirror: Mirror,
    /// `"uniform"` (the paper's fixed grid) or `"moving"` (nodes follow the liquid fronts).
    pub mesh: MeshKind,
    /// Relaxation time of the moving mesh's nodes.
    pub mesh_relax: f64,
    /// Fraction of the moving mesh's cells between the fronts.
    pub mesh_liquid_fraction: f64,
    /// First film cell over last liquid cell of the initial moving mesh.
    pub mesh_match: f64,
    /// Power of a relaxing node's stretch that slows it (0: never slowed).
    pub mesh_relax_stretch: usize,
}

/// `domain.mirror`: `"auto"` (default: the half-domain whenever deposit and grid are symmetric
/// about `x = 0`), `true` (the half-domain, an error if the scene is not symmetric) or `false`
/// (always the whole domain).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mirror {
    /// `"auto"`.
    #[default]
    Auto,
    /// `true`.
    On,
    /// `false`.
    Off,
}

impl Serialize for Mirror {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Mirror::Auto => s.serialize_str("auto"),
            Mirror::On => s.serialize_bool(true),
            Mirror::Off => s.serialize_bool(false),
        }
    }
}

impl<'de> Deserialize<'de> for Mirror {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl serde::de::Visitor<'_> for Visit {
            type Value = Mirror;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("true, false or \"auto\"")
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Mirror, E> {
                Ok(if v { Mirror::On } else { Mirror::Off })
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Mirror, E> {
                match v {
                    "auto" => Ok(Mirror::Auto),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(Visit)
    }
}

/// The mesh the model is solved on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MeshKind {
    /// `"auto"`: the moving mesh wherever it applies (a planar scene advanced by BDF), else
    /// the uniform grid (axisymmetric scenes; RK4, the paper's reference on its own grid).
    #[default]
    Auto,
    /// `"uniform"`: the fixed grid of Appendix A.
    Uniform,
    /// `"moving"`: conservative ALE finite volumes on nodes that follow the liquid fronts.
    Moving,
}

/// `[regularisation]`: the two regularisations of Appendix A.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Regularisation {
    /// Thickness of the precursor film coating the whole bed.
    #[serde(deserialize_with = "de_f64")]
    pub film: f64,
    /// Constant under the square root of the smoothed yield function (A1).
    #[serde(deserialize_with = "de_f64")]
    pub delta: f64,
    /// Local speed of the Kurganov–Tadmor numerical viscosity at each face: per layer (the
    /// diagonal of the flux Jacobian) or its spectral radius (one speed for both layers).
    pub local_speed: LocalSpeed,
    /// θ of the generalised minmod limiter (1 ≤ θ ≤ 2): how far a smooth extremum such as a
    /// levee crest is clipped (1 the most).
    #[serde(deserialize_with = "de_f64")]
    pub limiter_theta: f64,
}

/// Time-integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// `"bdf"`: adaptive implicit BDF with error control by `rtol`/`atol`.
    #[default]
    Bdf,
    /// `"rk4"`: classical RK4 with fixed step `dt = rk4_factor dx^2 / alpha`.
    Rk4,
}

/// `[solver]`: time integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Integration method.
    pub method: Method,
    /// Relative error tolerance (BDF).
    #[serde(deserialize_with = "de_f64")]
    pub rtol: f64,
    /// Absolute error tolerance (BDF).
    #[serde(deserialize_with = "de_f64")]
    pub atol: f64,
    /// RK4 step factor: `dt = rk4_factor dx^2 / alpha`.
    #[serde(deserialize_with = "de_f64")]
    pub rk4_factor: f64,
    /// Maximum number of time steps before the run is abandoned.
    pub max_steps: usize,
    /// How BDF's Newton iteration treats a large update (BDF only).
    pub newton: NewtonKind,
    /// Threshold pivoting of BDF's banded LU, in (0, 1].
    #[serde(deserialize_with = "de_f64")]
    pub pivot_threshold: f64,
}

/// How BDF's Newton iteration treats an update far larger than the error tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum NewtonKind {
    /// `"auto"`: `"full"` on the moving mesh, `"modified"` on the uniform grid (where the
    /// refreshes cost more time than the steps they save).
    #[default]
    Auto,
    /// `"modified"`: diffsol's modified Newton alone (the matrix of the step's start).
    Modified,
    /// `"full"`: such an update is replaced by a full Newton solve, the matrix refreshed at
    /// every inner iterate, so that a face that starts to yield within the step does not make
    /// the iteration diverge and the step be cut.
    Full,
}

/// `[output]`: the output file and the times at which the state is saved.
///
/// The state is saved at the union of `times`, the log-spaced series
/// `t_min 10^(k / per_decade)` (k = 0, 1, ...) up to `t_end`, and `t_end`
/// itself; see [`Scene::output_times`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Output HDF5 file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Explicit output times.
    #[serde(deserialize_with = "de_f64_vec")]
    pub times: Vec<f64>,
    /// Log-spaced output times per decade from `t_min` (`0`: none).
    pub per_decade: usize,
    /// First time of the log-spaced series.
    #[serde(deserialize_with = "de_f64")]
    pub t_min: f64,
    /// Store the profiles at every output time (`/trajectory`); else only the diagnostics
    /// and the final state.
    pub trajectory: bool,
    /// Checkpoint at least every this many accepted steps (`0`: only by time).
    pub checkpoint_steps: usize,
    /// ... and at least every this many seconds of wall time.
    #[serde(deserialize_with = "de_f64")]
    pub checkpoint_seconds: f64,
    /// Also run the scene on N/2 and N/4 cells and write the Richardson-extrapolated
    /// diagnostics with their observed order and GCI (`/diagnostics_extrapolated`).
    pub error_estimate: bool,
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

/// The on-disk form of `[domain]`: records which of `cells` / `dx` were
/// given, so that a scene giving only `cells` is not contradicted by the
/// default `dx`.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
struct DomainToml {
    geometry: Option<Geometry>,
    half_width: Option<Num>,
    cells: Option<usize>,
    dx: Option<Num>,
    symmetric: Option<bool>,
    mirror: Option<Mirror>,
    mesh: Option<MeshKind>,
    mesh_relax: Option<Num>,
    mesh_liquid_fraction: Option<Num>,
    mesh_match: Option<Num>,
    mesh_relax_stretch: Option<usize>,
}

impl Domain {
    /// Length covered by the grid: `2X` on a line, `X` on a radius.
    pub fn span(&self) -> f64 {
        match self.geometry {
            Geometry::Planar => 2.0 * self.half_width,
            Geometry::Axisymmetric => self.half_width,
        }
    }

    /// Position of the first face: `−X`, or the axis `0`.
    pub fn start(&self) -> f64 {
        match self.geometry {
            Geometry::Planar => -self.half_width,
            Geometry::Axisymmetric => 0.0,
        }
    }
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
            geometry: raw.geometry.unwrap_or(default.geometry),
            half_width: raw.half_width.map_or(default.half_width, |n| n.0),
            cells: raw.cells,
            dx,
            symmetric: raw.symmetric.unwrap_or(default.symmetric),
            mirror: raw.mirror.unwrap_or(default.mirror),
            mesh: raw.mesh.unwrap_or(default.mesh),
            mesh_relax: raw.mesh_relax.map_or(default.mesh_relax, |n| n.0),
            mesh_liquid_fraction: raw
                .mesh_liquid_fraction
                .map_or(default.mesh_liquid_fraction, |n| n.0),
            mesh_match: raw.mesh_match.map_or(default.mesh_match, |n| n.0),
            mesh_relax_stretch: raw.mesh_relax_stretch.unwrap_or(default.mesh_relax_stretch),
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

impl Scene {
    /// Resolved number of grid cells: `domain.cells` if given, otherwise
    /// `round(2 X / dx)` (`round(X / dx)` when axisymmetric; with the default
    /// `dx` if neither is set).
    pub fn cells(&self) -> usize {
        match (self.domain.cells, self.domain.dx) {
            (Some(n), _) => n,
            (None, dx) => {
                let dx = dx.or(Domain::default().dx).unwrap_or(f64::NAN);
                // Saturating float-to-int cast: never panics.
                (self.domain.span() / dx).round() as usize
            }
        }
    }

    /// Resolved grid spacing `2 X / N` (`X / N` when axisymmetric).
    pub fn dx(&self) -> f64 {
        self.domain.span() / self.cells() as f64
    }

    /// Deposit and grid symmetric about `x = 0`: a planar symmetric grid and an analytic
    /// deposit centred at 0 (a profile file is not inspected).
    pub fn is_symmetric(&self) -> bool {
        self.domain.geometry == Geometry::Planar
            && self.domain.symmetric
            && self.deposit.centre == 0.0
            && self.deposit.profile.is_none()
    }

    /// Whether the run solves only `x > 0` with a mirror condition at `x = 0`
    /// (`domain.mirror`, resolved: `"auto"` does whenever [`Self::is_symmetric`]).
    pub fn solves_half_domain(&self) -> bool {
        match self.domain.mirror {
            Mirror::On => true,
            Mirror::Off => false,
            Mirror::Auto => self.is_symmetric(),
        }
    }

    /// The mesh the run is solved on (`domain.mesh`, resolved: `"auto"` is the moving mesh
    /// for a planar scene advanced by BDF, the uniform grid otherwise); never `Auto`.
    pub fn mesh(&self) -> MeshKind {
        match self.domain.mesh {
            MeshKind::Auto
                if self.domain.geometry == Geometry::Planar
                    && self.solver.method == Method::Bdf =>
            {
                MeshKind::Moving
            }
            MeshKind::Auto => MeshKind::Uniform,
            m => m,
        }
    }

    /// The Newton iteration the scene is solved with (`solver.newton` resolved).
    pub fn newton(&self) -> NewtonKind {
        match self.solver.newton {
            NewtonKind::Auto if self.mesh() == MeshKind::Moving => NewtonKind::Full,
            NewtonKind::Auto => NewtonKind::Modified,
            n => n,
        }
    }

    /// The whole-domain grid of the scene, in its geometry.
    pub fn grid(&self) -> Grid {
        Grid::of(self.domain.geometry, self.domain.half_width, self.cells())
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
