//! Figures as PNG (plotters): [`panels`] draws a grid of x–y panels, each
//! with labelled curves, optional dashed curves and horizontal reference
//! lines (the 5 % band), and a legend; [`four_panels`] is the paper's response
//! figure (Figs. 3, 4, …) on it — swing angle θ [deg], wall wave height δ [mm],
//! jib acceleration [m/s²] and jib velocity [m/s] over time, several responses
//! overlaid.

use crate::sim::Response;
use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// Why a plot could not be drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    #[error("cannot draw {path}: {message}")]
    Draw { path: String, message: String },
    #[error("nothing to plot: give at least one response with samples")]
    Empty,
}

const COLORS: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(127, 127, 127),
    RGBColor(0, 0, 128),
    RGBColor(128, 0, 0),
];

/// One curve of a panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed (e.g. a second family of curves on the same axes).
    pub dashed: bool,
    /// A marker at every point as well (a curve of one point shows as its marker).
    pub markers: bool,
}

/// One x–y panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub series: Vec<Series>,
    /// Horizontal reference lines (label, y), drawn dashed in black.
    pub hlines: Vec<(String, f64)>,
    /// Fixed y range; `None`: fitted to the data (and the reference lines).
    pub y_range: Option<(f64, f64)>,
}

/// Figure size [px].
pub const SIZE: (u32, u32) = (1400, 1000);

/// Draws `panels` in a grid of `rows` × `cols` into a PNG at `path` ([`SIZE`]), titled `title`.
pub fn panels(
    path: &Path,
    title: &str,
    panels: &[Panel],
    (rows, cols): (usize, usize),
) -> Result<(), PlotError> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    if panels.iter().all(|p| p.series.iter().all(|s| s.points.iter().filter(finite).count() == 0)) {
        return Err(PlotError::Empty);
    }
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    super::file::replace_file(path, |file| draw(file, path, title, panels, (rows, cols)), |e| err(&e))
}

/// [`panels`] drawn into `file` (`path` is the name errors give).
fn draw(
    file: &Path,
    path: &Path,
    title: &str,
    panels: &[Panel],
    (rows, cols): (usize, usize),
) -> Result<(), PlotError> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let root = BitMapBackend::new(file, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 26)).map_err(|e| err(&e))?;
    for (area, panel) in root.split_evenly((rows.max(1), cols.max(1))).iter().zip(panels) {
        let points = || panel.series.iter().flat_map(|s| s.points.iter().filter(finite));
        let (x_lo, x_hi) =
            points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
        if !x_lo.is_finite() {
            continue;
        }
        // room for markers at the edges
        let x_pad = if panel.series.iter().any(|s| s.markers) { 0.04 * (x_hi - x_lo).max(1e-9) } else { 0.0 };
        let (x_lo, x_hi) = (x_lo - x_pad, x_hi + x_pad);
        let (y_lo, y_hi) = panel.y_range.unwrap_or_else(|| {
            let (lo, hi) = points()
                .map(|p| p.1)
                .chain(panel.hlines.iter().map(|h| h.1))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
            let pad = ((hi - lo) * 0.08).max(1e-9);
            (lo - pad, hi + pad)
        });
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x_lo..x_hi.max(x_lo + 1e-9), y_lo..y_hi.max(y_lo + 1e-9))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(&panel.x_desc)
            .y_desc(&panel.y_desc)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        let clip = |p: &(f64, f64)| (p.0, p.1.clamp(y_lo, y_hi));
        for (k, s) in panel.series.iter().enumerate() {
            let style = COLORS[k % COLORS.len()].stroke_width(2);
            let line = s.points.iter().filter(finite).map(clip);
            let drawn = if s.dashed {
                chart.draw_series(DashedLineSeries::new(line, 10, 6, style))
            } else {
                chart.draw_series(LineSeries::new(line, style))
            };
            drawn
                .map_err(|e| err(&e))?
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style.stroke_width(3)));
            if s.markers {
                let fill = style.filled();
                chart
                    .draw_series(s.points.iter().filter(finite).map(clip).map(|p| Circle::new(p, 6, fill)))
                    .map_err(|e| err(&e))?;
            }
        }
        for (label, y) in &panel.hlines {
            let style = BLACK.stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new([(x_lo, *y), (x_hi, *y)], 6, 6, style))
                .map_err(|e| err(&e))?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
        }
        if panel.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperMiddle)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// One panel's signal, in display units, from a response.
type Signal = fn(&Response) -> Vec<f64>;

/// Draws `series` (label, response) as the paper's four-panel response figure.
pub fn four_panels(path: &Path, title: &str, series: &[(String, &Response)]) -> Result<(), PlotError> {
    if series.is_empty() || series.iter().all(|(_, r)| r.is_empty()) {
        return Err(PlotError::Empty);
    }
    let signals: [(&str, Signal); 4] = [
        ("swing angle θ [deg]", |r| r.theta().iter().map(|v| v * 180.0 / std::f64::consts::PI).collect()),
        ("wave height δ [mm]", |r| r.delta().iter().map(|v| v * 1e3).collect()),
        ("jib acceleration [m/s²]", |r| r.u_acc.clone()),
        ("jib velocity [m/s]", |r| r.v.clone()),
    ];
    let grid: Vec<Panel> = signals
        .iter()
        .map(|(name, signal)| Panel {
            title: name.to_string(),
            x_desc: "time [s]".into(),
            y_desc: name.to_string(),
            series: series
                .iter()
                .map(|(label, r)| Series {
                    label: label.clone(),
                    points: r.t.iter().copied().zip(signal(r)).collect(),
                    dashed: false,
                    markers: false,
                })
                .collect(),
            ..Panel::default()
        })
        .collect();
    panels(path, title, &grid, (2, 2))
}
