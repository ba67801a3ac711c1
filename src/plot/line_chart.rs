//! Line and marker charts of named series (the validation report's plots, `levee bench`'s
//! scaling plot). A [`Plot`] is plain data, so a report can keep it on disk and draw it again.
//! Log axes are drawn as log10 of the data on linear axes, labelled `log10(...)`.

use super::font::font;
use plotters::prelude::*;
use std::path::Path;

/// A line plot (log axes optional), rendered to PNG by [`render`].
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Plot {
    pub file: String,
    pub title: String,
    pub xlabel: String,
    pub ylabel: String,
    pub log_x: bool,
    pub log_y: bool,
    /// Draw markers instead of lines.
    pub points: bool,
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

impl Plot {
    pub fn new(file: &str, title: &str, xlabel: &str, ylabel: &str) -> Self {
        Plot {
            file: file.into(),
            title: title.into(),
            xlabel: xlabel.into(),
            ylabel: ylabel.into(),
            log_x: false,
            log_y: false,
            points: false,
            series: vec![],
        }
    }
    pub fn series(&mut self, label: &str, pts: Vec<(f64, f64)>) {
        self.series.push((label.into(), pts));
    }
}

fn tr(v: f64, log: bool) -> Option<f64> {
    let v = if log { v.log10() } else { v };
    v.is_finite().then_some(v)
}

/// Draw `plot` into a 900×600 PNG at `path`.
pub fn render(plot: &Plot, path: &Path) -> Result<(), String> {
    font()?;
    let data: Vec<(String, Vec<(f64, f64)>)> = plot
        .series
        .iter()
        .map(|(l, pts)| {
            let p = pts
                .iter()
                .filter_map(|&(x, y)| Some((tr(x, plot.log_x)?, tr(y, plot.log_y)?)))
                .collect();
            (l.clone(), p)
        })
        .collect();
    let all = data.iter().flat_map(|(_, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return Err("no finite data".into());
    }
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(1e-12 * a.abs().max(1.0));
        (a - 0.05 * d, b + 0.05 * d)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let label = |s: &str, log: bool| {
        if log {
            format!("log10({s})")
        } else {
            s.to_string()
        }
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(&plot.title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc(label(&plot.xlabel, plot.log_x))
        .y_desc(label(&plot.ylabel, plot.log_y))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, (l, p)) in data.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        if plot.points {
            chart
                .draw_series(p.iter().map(|&pt| Circle::new(pt, 4, color.filled())))
                .map_err(|x| e(&x))?;
            chart
                .draw_series(LineSeries::new(p.iter().copied(), color.stroke_width(1)))
                .map_err(|x| e(&x))?
                .label(l.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        } else {
            chart
                .draw_series(LineSeries::new(p.iter().copied(), color.stroke_width(2)))
                .map_err(|x| e(&x))?
                .label(l.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
