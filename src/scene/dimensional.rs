//! Dimensional mode: a scene's optional `[physical]` section gives the physical parameters
//! (SI units) from which levee derives the dimensionless ones.
//!
//! * `α = b √(m L Δρ g) / η` (paper eq. 2.13) replaces `physics.alpha`;
//! * `T_g = 3 b √m / √(Δρ g L)` (eq. 2.10) converts times to seconds;
//! * both use the bed's excess density `Δρ = delta_rho` (docs/theory/density-ratio.md §3:
//!   the bed's stresses set the time scale), and `r = delta_rho_liquid / delta_rho`
//!   replaces `physics.density_ratio` (1 when `delta_rho_liquid` is not given, the paper's
//!   single density);
//! * `deposit_height` and `deposit_half_width` (metres), when given, replace
//!   `deposit.height` and `deposit.half_width` (divided by `L`), and `bed.thickness` is 1;
//! * with `gamma`, `contact_angle` and `grain_diameter`, the capillary entry thickness
//!   `H_c = 2 γ |cos θ| / (a Δρ_u g)` (the liquid's weight pushes it into the pores) with pore-throat radius `a = d / 6` (a third of the grain
//!   radius, §4) is reported against the deposit height: liquid thicker than `H_c` would
//!   percolate into the bed, which the model excludes.
//!
//! `μ_s` stays in `[physics]` (it is dimensionless). The derived values are stored in the run
//! file as attributes of the group `/physical`, with the output times in seconds as the
//! dataset `/physical/t_seconds`.

use serde::{Deserialize, Deserializer, Serialize};
use std::path::Path;

/// Either TOML number type, as f64.
fn de_opt_f64<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Num {
        F(f64),
        I(i64),
    }
    Ok(Option::<Num>::deserialize(d)?.map(|n| match n {
        Num::F(v) => v,
        Num::I(v) => v as f64,
    }))
}

/// `[physical]`: physical parameters in SI units. `delta_rho`, `eta`, `b`, `m` and
/// `bed_thickness` are required when the section is present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Physical {
    /// Excess density of the bed over the ambient, Δρ_l (kg m⁻³), and of the liquid too
    /// unless `delta_rho_liquid` is given. > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub delta_rho: Option<f64>,
    /// Excess density of the liquid over the ambient, Δρ_u (kg m⁻³). Optional (default
    /// `delta_rho`), > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub delta_rho_liquid: Option<f64>,
    /// Gravity g (m s⁻²). Default 9.81. > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub g: Option<f64>,
    /// Liquid dynamic viscosity η (Pa s). > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub eta: Option<f64>,
    /// Dimensionless constant b of the linearised μ(I) law (2.4). > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub b: Option<f64>,
    /// Grain mass m (kg m⁻¹, per unit length as in the paper). > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub m: Option<f64>,
    /// Initial granular bed thickness L (m): the length scale. > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub bed_thickness: Option<f64>,
    /// Deposit maximum thickness (m); replaces `deposit.height`. Optional, > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub deposit_height: Option<f64>,
    /// Deposit half-width (m); replaces `deposit.half_width`. Optional, > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub deposit_half_width: Option<f64>,
    /// Liquid–ambient interfacial tension γ (N m⁻¹), for the capillary check. Optional, > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub gamma: Option<f64>,
    /// Contact angle θ of the liquid on the grains (degrees). Optional, in [0, 180].
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub contact_angle: Option<f64>,
    /// Grain diameter d (m); pore-throat radius a = d/6. Optional, > 0.
    #[serde(
        default,
        deserialize_with = "de_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub grain_diameter: Option<f64>,
}

/// Standard gravity, the default of `physical.g`.
pub const G_DEFAULT: f64 = 9.81;

/// Quantities derived from `[physical]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// Viscosity ratio α (2.13).
    pub alpha: f64,
    /// Granular time scale T_g (2.10), seconds.
    pub t_g: f64,
    /// Length scale L, metres.
    pub length: f64,
    /// Density ratio r = Δρ_u / Δρ_l.
    pub density_ratio: f64,
    /// The two excess densities (Δρ_u, Δρ_l), kg m⁻³.
    pub delta_rho: (f64, f64),
    /// Deposit height in metres, when known.
    pub deposit_height: Option<f64>,
    /// Capillary entry thickness 2γ|cos θ|/(aΔρg), a = d/6, metres, when γ, θ and d are given.
    pub entry_thickness: Option<f64>,
}

impl Physical {
    /// The keys required when the section is present (their ranges, like those of every
    /// key, are in the table of `super::keys`); errors are `(dotted field, value, reason)`.
    pub fn check(&self) -> Result<(), (String, String, String)> {
        let required = [
            ("delta_rho", self.delta_rho),
            ("eta", self.eta),
            ("b", self.b),
            ("m", self.m),
            ("bed_thickness", self.bed_thickness),
        ];
        match required.iter().find(|(_, v)| v.is_none()) {
            Some((k, _)) => Err((
                format!("physical.{k}"),
                "(unset)".into(),
                "is required in [physical]".into(),
            )),
            None => Ok(()),
        }
    }

    /// The derived quantities (call after [`Physical::check`]; unset required values are NaN).
    pub fn derive(&self) -> Derived {
        let nan = f64::NAN;
        let (drho, g, eta) = (
            self.delta_rho.unwrap_or(nan),
            self.g.unwrap_or(G_DEFAULT),
            self.eta.unwrap_or(nan),
        );
        let (b, m, l) = (
            self.b.unwrap_or(nan),
            self.m.unwrap_or(nan),
            self.bed_thickness.unwrap_or(nan),
        );
        let drho_u = self.delta_rho_liquid.unwrap_or(drho);
        let entry_thickness = match (self.gamma, self.contact_angle, self.grain_diameter) {
            (Some(gamma), Some(theta), Some(d)) => {
                let a = d / 6.0;
                Some(2.0 * gamma * theta.to_radians().cos().abs() / (a * drho_u * g))
            }
            _ => None,
        };
        Derived {
            alpha: b * (m * l * drho * g).sqrt() / eta,
            t_g: 3.0 * b * m.sqrt() / (drho * g * l).sqrt(),
            length: l,
            density_ratio: drho_u / drho,
            delta_rho: (drho_u, drho),
            deposit_height: self.deposit_height,
            entry_thickness,
        }
    }
}

impl Derived {
    /// Human-readable account; `deposit_height_dimensionless` is the scene's deposit height
    /// (in units of L) and `t_end` its end time (in units of T_g).
    pub fn describe(&self, deposit_height_dimensionless: f64, t_end: f64) -> String {
        let mut out = format!(
            "  physical: alpha = {:.4} (2.13), T_g = {:.4e} s (2.10), L = {} m; t_end = {:.4e} T_g = {:.4e} s\n",
            self.alpha,
            self.t_g,
            self.length,
            t_end,
            t_end * self.t_g
        );
        let (u, l) = self.delta_rho;
        out += &format!(
            "  densities: liquid {u} kg/m^3, bed {l} kg/m^3 in excess of the ambient: density ratio r = {:.4}\n",
            self.density_ratio
        );
        if let Some(h) = self.entry_thickness {
            let dep = self
                .deposit_height
                .unwrap_or(deposit_height_dimensionless * self.length);
            let verdict = if dep < h {
                "below it: no percolation, as the model assumes"
            } else {
                "at or above it: the liquid would percolate into the bed (outside the model)"
            };
            out += &format!(
                "  capillary entry thickness 2 gamma |cos theta| / (a drho g), a = d/6: {:.4} m; deposit height {:.4} m is {verdict}\n",
                h, dep
            );
        }
        out
    }

    /// Store the derived values as attributes of `/physical` in a closed run file, with the
    /// output times in seconds as `/physical/t_seconds`.
    pub fn write(&self, path: &Path) -> hdf5::Result<()> {
        let file = hdf5::File::open_rw(path)?;
        let g = if file.link_exists("physical") {
            file.group("physical")?
        } else {
            file.create_group("physical")?
        };
        let put = |name: &str, v: f64| -> hdf5::Result<()> {
            if g.attr(name).is_ok() {
                g.delete_attr(name)?;
            }
            g.new_attr::<f64>().create(name)?.write_scalar(&v)
        };
        put("alpha", self.alpha)?;
        put("T_g_seconds", self.t_g)?;
        put("L_metres", self.length)?;
        put("density_ratio", self.density_ratio)?;
        put("delta_rho_liquid", self.delta_rho.0)?;
        put("delta_rho_bed", self.delta_rho.1)?;
        if let Some(h) = self.entry_thickness {
            put("capillary_entry_thickness_metres", h)?;
        }
        if let Some(h) = self.deposit_height {
            put("deposit_height_metres", h)?;
        }
        let t: Vec<f64> = file.dataset("diagnostics/t")?.read_raw::<f64>()?;
        let secs: Vec<f64> = t.iter().map(|t| t * self.t_g).collect();
        if g.link_exists("t_seconds") {
            g.unlink("t_seconds")?;
        }
        let ds = g
            .new_dataset_builder()
            .with_data(&secs)
            .create("t_seconds")?;
        let units: hdf5::types::VarLenUnicode = "s".parse().unwrap_or_default();
        ds.new_attr::<hdf5::types::VarLenUnicode>()
            .create("units")?
            .write_scalar(&units)?;
        file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// §4 of the paper: α ≈ 0.1, T_g ≈ 0.6 ms, entry thickness ≈ 60 cm.
    #[test]
    fn sulphide_numbers() {
        let p = Physical {
            delta_rho: Some(1000.0),
            g: Some(9.81),
            eta: Some(20.0),
            b: Some(1.0),
            m: Some(4e-4),
            bed_thickness: Some(1.0),
            gamma: Some(0.3),
            contact_angle: Some(150.0),
            grain_diameter: Some(5e-4),
            ..Physical::default()
        };
        p.check().unwrap();
        let d = p.derive();
        assert!((d.alpha - 0.099).abs() < 0.001, "{d:?}");
        assert!((d.t_g - 6.06e-4).abs() < 0.01e-4, "{d:?}");
        let h = d.entry_thickness.unwrap();
        assert!((h - 0.636).abs() < 0.005, "{d:?}");
        assert_eq!(d.density_ratio, 1.0);
        // a liquid twice as dense as the bed: r = 2, alpha and T_g unchanged (the bed's Δρ),
        // the entry thickness halved (the liquid's weight)
        let heavy = Physical {
            delta_rho: Some(500.0),
            delta_rho_liquid: Some(1000.0),
            ..p.clone()
        }
        .derive();
        assert_eq!(heavy.density_ratio, 2.0);
        assert!((heavy.alpha - d.alpha / 2f64.sqrt()).abs() < 1e-12);
        assert!((heavy.entry_thickness.unwrap() - h).abs() < 1e-12);
        let missing = Physical {
            eta: None,
            ..p.clone()
        };
        assert_eq!(missing.check().unwrap_err().0, "physical.eta");
    }
}
