//! An animated GIF of profiles: each frame one profile panel above a time series whose
//! dashed line marks the frame's time.

use super::profile::{draw_profile, Profile};
use super::time_series::{draw_time_series, TimeSeries};
use super::{err, font};
use plotters::prelude::*;
use std::path::Path;

/// Frame size in pixels, and time each frame is shown.
const SIZE: (u32, u32) = (900, 560);
const FRAME_MS: u32 = 120;
/// Height of the profile panel in a frame.
const PROFILE_H: u32 = 340;

/// One frame: the profile and the `log10 t` marked on the time series.
pub struct Frame<'a> {
    pub profile: Profile<'a>,
    pub now: Option<f64>,
}

/// Write `frames` to the GIF `out`, each above `series` (its marks replaced by the frame's
/// time); `on_frame` is called after each frame (a progress bar). Returns the frame count.
pub fn draw_animation<'a>(
    out: &Path,
    frames: impl Iterator<Item = Frame<'a>>,
    series: &TimeSeries,
    on_frame: &mut dyn FnMut(),
) -> Result<usize, String> {
    font()?;
    let root = BitMapBackend::gif(out, SIZE, FRAME_MS)
        .map_err(|e| format!("{}: {e}", out.display()))?
        .into_drawing_area();
    let mut count = 0;
    for (k, frame) in frames.enumerate() {
        root.fill(&WHITE).map_err(err)?;
        let (top, bottom) = root.split_vertically(PROFILE_H);
        draw_profile(&top, &frame.profile)?;
        let now: Vec<f64> = frame.now.into_iter().collect();
        draw_time_series(
            &bottom,
            &TimeSeries {
                marks: &now,
                ..*series
            },
        )?;
        root.present()
            .map_err(|e| format!("{}: frame {k}: {e}", out.display()))?;
        on_frame();
        count += 1;
    }
    Ok(count)
}
