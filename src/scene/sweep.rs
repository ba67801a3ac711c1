//! The scene's optional `[sweep]` section: the values of `mu_s`, `alpha`, the deposit
//! `shape` and the grid `dx` that `levee sweep` (see `crate::commands::sweep`) runs every combination of.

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
    /// Grid spacings `domain.dx` (replacing `domain.cells`); with several, the summary
    /// carries a Richardson estimate of the trapped fraction per parameter point.
    pub dx: Vec<f64>,
    /// Keep the base deposit's volume when the shape changes (by scaling the height).
    pub equal_volume: bool,
}

impl Default for Sweep {
    fn default() -> Self {
        Sweep {
            mu_s: Vec::new(),
            alpha: Vec::new(),
            shape: Vec::new(),
            dx: Vec::new(),
            equal_volume: true,
        }
    }
}
