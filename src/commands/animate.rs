//! `levee plot FILE.h5 --animate out.gif`: the profiles over every saved time as a GIF.
//!
//! Each frame is one output row: the profile drawn as in the static plots (grains sand,
//! liquid blue, yielded band green; one height scale for the whole film) above the levee
//! front `x_c` against `log10 t`, the frame's time marked by the dashed line. Output times
//! are log-spaced, so the frames advance evenly in log time. Uses plotters' GIF backend.

use super::run_view::{draw_series, top_of, RunView};
use crate::output::RunFile;
use plotters::prelude::*;
use std::path::Path;

/// Frame size in pixels, and time each frame is shown.
const SIZE: (u32, u32) = (900, 560);
const FRAME_MS: u32 = 120;
/// Height of the profile panel in a frame.
const PROFILE_H: u32 = 340;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Write the animation of run file `file` to `out` (a GIF), with a progress bar unless
/// `quiet`.
pub fn animate_run(file: &Path, out: &Path, quiet: bool) -> Result<usize, String> {
    let view = RunView::open(file)?;
    let rows: Vec<(f64, Vec<f64>, Vec<f64>)> = (0..view.run.times.len())
        .map(|i| RunFile::trajectory_row(file, i).map_err(err))
        .collect::<Result<_, _>>()?;
    if rows.is_empty() {
        return Err(format!("{}: no output rows to animate", file.display()));
    }
    let y_top = top_of(rows.iter().map(|(_, hu, hl)| (&hu[..], &hl[..])));
    let front = view.log_series("x_c");
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let bar = indicatif::ProgressBar::new(rows.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] frame {pos}/{len}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar
    };
    let root = BitMapBackend::gif(out, SIZE, FRAME_MS)
        .map_err(|e| format!("{}: {e}", out.display()))?
        .into_drawing_area();
    for (k, (t, hu, hl)) in rows.iter().enumerate() {
        root.fill(&WHITE).map_err(err)?;
        let (top, bottom) = root.split_vertically(PROFILE_H);
        view.draw_profile(&top, &view.caption(*t, true), (hu, hl), y_top)?;
        let now: Vec<f64> = (*t > 0.0).then(|| t.log10()).into_iter().collect();
        draw_series(
            &bottom,
            "levee front x_c against log10 t (dashed: this frame)",
            "x_c",
            &front,
            None,
            &now,
        )?;
        root.present()
            .map_err(|e| format!("{}: frame {k}: {e}", out.display()))?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(rows.len())
}
