//! A run's figure: profile panels stacked above three time-series panels side by side.

use super::profile::{draw_profile, Profile};
use super::time_series::{draw_time_series, TimeSeries};
use super::{err, font};
use plotters::prelude::*;
use std::path::Path;

/// Width, height of one profile panel and height of the time-series row, in pixels.
const WIDTH: u32 = 1200;
const PROFILE_H: u32 = 210;
const SERIES_H: u32 = 330;

/// Draw `profiles` (top to bottom) and `series` (left to right) into the PNG `out`.
pub fn draw_run_figure(
    out: &Path,
    profiles: &[Profile],
    series: &[TimeSeries],
) -> Result<(), String> {
    font()?;
    let n = profiles.len() as u32;
    let root = BitMapBackend::new(out, (WIDTH, PROFILE_H * n + SERIES_H)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, bottom) = root.split_vertically(PROFILE_H * n);
    let panels = top.split_evenly((profiles.len().max(1), 1));
    for (p, area) in profiles.iter().zip(&panels) {
        draw_profile(area, p)?;
    }
    let cols = bottom.split_evenly((1, series.len().max(1)));
    for (s, area) in series.iter().zip(&cols) {
        draw_time_series(area, s)?;
    }
    root.present().map_err(err)?;
    Ok(())
}
