//! The scene's optional `[sweep]` section: the values of `mu_s`, `alpha` and the deposit
//! `shape` that `levee sweep` (see `crate::commands::sweep`) runs every combination of.

use crate::model::initial::Shape;
use serde::{Deserialize, Serialize};

/// `[sweep]`: the values swept over; an empty or missing list keeps the base scene's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sweep {
    /// Values of `physics.mu_s`.
    pub mu_s: Vec<f64>,
    /// Values of `physics.alpha`.
    pub alpha: Vec<f64>,
    /// Deposit shapes.
    pub shape: Vec<Shape>,
    /// Keep the base deposit's volume when the shape changes (by scaling the height).
    pub equal_volume: bool,
}

impl Default for Sweep {
    fn default() -> Self {
        Sweep {
            mu_s: Vec::new(),
            alpha: Vec::new(),
            shape: Vec::new(),
            equal_volume: true,
        }
    }
}

/// The keys of `[sweep]`, for the scene's list of known keys.
pub const SWEEP_KEYS: &[&str] = &["mu_s", "alpha", "shape", "equal_volume"];

impl Sweep {
    /// Check the values; errors are `(dotted field, value, reason)`.
    pub fn check(&self) -> Result<(), (String, String, String)> {
        for (i, &v) in self.mu_s.iter().enumerate() {
            if !(v.is_finite() && v >= 0.0) {
                return Err((
                    format!("sweep.mu_s[{i}]"),
                    v.to_string(),
                    "must be a finite number >= 0".into(),
                ));
            }
        }
        for (i, &v) in self.alpha.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err((
                    format!("sweep.alpha[{i}]"),
                    v.to_string(),
                    "must be a finite number > 0".into(),
                ));
            }
        }
        Ok(())
    }
}
