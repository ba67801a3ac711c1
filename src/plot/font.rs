//! The font every chart's text is drawn in, embedded in the binary so that no system font or
//! font library is needed.

use plotters::prelude::FontStyle;
use std::sync::OnceLock;

/// DejaVu Sans (licence in `data/fonts/DejaVuSans-LICENSE.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../../data/fonts/DejaVuSans.ttf");

/// Register the embedded font with plotters as "sans-serif" (once per process).
pub fn font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            for style in [FontStyle::Normal, FontStyle::Bold] {
                plotters::style::register_font("sans-serif", style, FONT_BYTES)
                    .map_err(|_| "cannot load the embedded font".to_string())?;
            }
            Ok(())
        })
        .clone()
}
