//! Drawing: PNG and GIF charts with plotters (bitmap backend, pure Rust), text in the font
//! embedded in the binary ([`font()`]).
//!
//! Every function here takes the numbers it draws as plain slices and structs, and imports
//! nothing of levee: the commands (`levee plot`, `bench`, `figures`) and the validation
//! report read their files and cases themselves and share one look through this layer.
//! Time axes show `log10 t`.

pub mod animation;
pub mod font;
pub mod line_chart;
pub mod profile;
pub mod run_figure;
pub mod time_series;
pub mod trapped_fraction;

pub use font::font;
pub use line_chart::{render, Plot};

/// A plotters error as the message levee reports.
fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The smallest and largest finite value, if any.
fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

/// `lo … hi` widened by 8 % of its span on each side (a little more than nothing when the
/// span is zero), so that no point sits on the frame.
fn padded((lo, hi): (f64, f64)) -> std::ops::Range<f64> {
    let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1.0));
    (lo - pad)..(hi + pad)
}
