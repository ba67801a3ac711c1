//! `levee plot FILE.h5 --animate out.gif`: the profiles over every saved time as a GIF.
//!
//! Each frame is one output row: the profile drawn as in the static plots (grains sand,
//! liquid blue, yielded band green; one height scale for the whole film) above the levee
//! front `x_c` against `log10 t`, the frame's time marked by the dashed line. Output times
//! are log-spaced, so the frames advance evenly in log time.

use super::run_view::RunView;
use crate::output::RunFile;
use crate::plot::animation::{draw_animation, Frame};
use crate::plot::profile::top_of;
use crate::plot::time_series::TimeSeries;
use std::path::Path;

/// Write the animation of run file `file` to `out` (a GIF), with a progress bar unless
/// `quiet`. Returns the number of frames.
pub fn animate_run(file: &Path, out: &Path, quiet: bool) -> Result<usize, String> {
    let view = RunView::open(file)?;
    let rows: Vec<(f64, Vec<f64>, Vec<f64>)> = (0..view.run.times.len())
        .map(|i| RunFile::trajectory_row(file, i).map_err(|e| e.to_string()))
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
    let frames = rows.iter().map(|(t, hu, hl)| Frame {
        profile: view.profile(view.caption(*t, true), (hu, hl), y_top),
        now: (*t > 0.0).then(|| t.log10()),
    });
    let series = TimeSeries {
        caption: "levee front x_c against log10 t (dashed: this frame)",
        y_desc: "x_c",
        points: &front,
        level: None,
        marks: &[],
    };
    let count = draw_animation(out, frames, &series, &mut || bar.inc(1))?;
    bar.finish_and_clear();
    Ok(count)
}
