//! Figures (plotters) as PNG, SVG or PDF, chosen by the file's extension ([`Format`]):
//! [`panels`] draws a grid of x–y panels, each with labelled curves, optional dashed curves,
//! markers, stems and horizontal reference lines (the 5 % band, a target); [`response_figure`]
//! is the paper's response figure (Figs. 3, 4, …) on it — swing angle θ \[deg\], wall wave height
//! δ \[mm\], jib position, velocity and acceleration over time, several responses overlaid with
//! TORB's for reference; [`command_figure`] draws a designed command.
//!
//! A legend never covers a curve: it stands beside the plot area, never inside it — one legend
//! for the figure when every panel shows the same curves (in the grid's empty cell if it has
//! one, else right of the grid), else one beside each panel — in as many columns as its
//! entries need. Every text passes through [`round_long_numbers`], and tick labels show their
//! values to meaningful digits, so a computed 0.28500000000000003 reads 0.285.

use crate::command::CommandTable;
use crate::digits::{round_long_numbers, significant};
use crate::sim::Response;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// Why a plot could not be drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    #[error("cannot draw {path}: {message}")]
    Draw { path: String, message: String },
    #[error(
        "cannot draw {path}: a figure is written as PNG, SVG or PDF, chosen by the file's extension \
         (.png, .svg or .pdf), not {extension}"
    )]
    Format { path: String, extension: String },
    #[error("nothing to plot: give at least one response with samples")]
    Empty,
}

/// The file format of a figure, by its path's extension (any case).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
    Pdf,
}

impl Format {
    /// The format `path` names, or why it names none.
    pub fn of(path: &Path) -> Result<Format, PlotError> {
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            Some("pdf") => Ok(Format::Pdf),
            other => Err(PlotError::Format {
                path: path.display().to_string(),
                extension: other.map_or("a name without an extension".into(), |e| format!(".{e}")),
            }),
        }
    }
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
    /// Each point drawn as a stem from y = 0 with a marker (impulses), not joined.
    pub stems: bool,
    /// Drawn in black, whatever its place in the panel (a reference such as TORB's response).
    pub reference: bool,
    /// Drawn twice as wide (the one a figure picks out, e.g. a recommendation).
    pub bold: bool,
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
    /// An x interval shaded grey behind the curves (label, from, to), e.g. a design range.
    pub shade: Option<(String, f64, f64)>,
}

/// Figure size \[px\].
pub const SIZE: (u32, u32) = (1400, 1000);

/// Draws `panels` in a grid of `rows` × `cols` into `path` ([`SIZE`]; PNG, SVG or PDF by its
/// extension), titled `title`.
pub fn panels(
    path: &Path,
    title: &str,
    panels: &[Panel],
    (rows, cols): (usize, usize),
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    if panels.iter().all(|p| p.series.iter().all(|s| !s.points.iter().any(|q| finite(&q)))) {
        return Err(PlotError::Empty);
    }
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let figure = Figure { title, panels, grid: (rows.max(1), cols.max(1)) };
    super::file::replace_file(
        path,
        |file| {
            match format {
                Format::Png => figure.draw(BitMapBackend::new(file, SIZE).into_drawing_area()),
                Format::Svg => figure.draw(SVGBackend::new(file, SIZE).into_drawing_area()),
                Format::Pdf => figure
                    .svg()
                    .and_then(|svg| svg_to_pdf(&svg))
                    .and_then(|pdf| std::fs::write(file, pdf).map_err(|e| e.to_string()))
                    .map(|()| Layout::default()),
            }
            .map(|_| ())
            .map_err(|m| err(&m))
        },
        |e| err(&e),
    )
}

fn finite(p: &&(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// A PDF page of the SVG `svg`, its text set in the system's sans-serif face and embedded.
fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, String> {
    use svg2pdf::usvg;
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_system_fonts();
    // plotters names the generic family "sans-serif": map it to a face this host has
    let sans = ["DejaVu Sans", "Liberation Sans", "Noto Sans", "FreeSans", "Arial", "Helvetica"]
        .into_iter()
        .find(|name| fonts.faces().any(|f| f.families.iter().any(|(n, _)| n == name)))
        .map(str::to_string)
        .or_else(|| fonts.faces().next().and_then(|f| f.families.first().map(|(n, _)| n.clone())))
        .ok_or("a PDF's text needs a font, and this host has none installed (install fonts-dejavu-core)")?;
    fonts.set_sans_serif_family(sans.clone());
    let options =
        usvg::Options { fontdb: std::sync::Arc::new(fonts), font_family: sans, ..Default::default() };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| format!("the figure's SVG: {e}"))?;
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), svg2pdf::PageOptions::default())
        .map_err(|e| format!("converting the figure to PDF: {e}"))
}

/// A pixel rectangle `(left, top, right, bottom)`, right and bottom exclusive.
type Rect = (i32, i32, i32, i32);

/// Where a drawn figure put things, in pixels (what the legend test checks).
#[derive(Clone, Debug, Default)]
struct Layout {
    /// Each panel's plot area.
    plots: Vec<Rect>,
    /// Every legend's box.
    legends: Vec<Rect>,
    /// Every point of every curve, stem and reference line as drawn.
    points: Vec<(i32, i32)>,
}

/// One legend entry: what its swatch looks like and its text.
#[derive(Clone, Debug, PartialEq)]
struct Entry {
    label: String,
    color: RGBColor,
    dashed: bool,
    markers: bool,
    width: u32,
}

/// The colour of a shaded interval.
const SHADE: RGBColor = RGBColor(225, 225, 225);

const LEGEND_FONT: u32 = 15;
const ENTRY_HEIGHT: i32 = 22;
const SWATCH: i32 = 26;
const PAD: i32 = 8;

struct Figure<'a> {
    title: &'a str,
    panels: &'a [Panel],
    grid: (usize, usize),
}

impl Figure<'_> {
    /// The figure as SVG text.
    fn svg(&self) -> Result<String, String> {
        let mut text = String::new();
        self.draw(SVGBackend::with_string(&mut text, SIZE).into_drawing_area())?;
        Ok(text)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<Layout, String> {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let root = root.titled(&round_long_numbers(self.title), ("sans-serif", 26)).map_err(|x| e(&x))?;
        let entries: Vec<Vec<Entry>> = self.panels.iter().map(entries).collect();
        let cells = self.grid.0 * self.grid.1;
        // one legend for the figure when every panel shows the same curves: theirs, then each
        // panel's reference lines once
        let curves =
            |k: usize| &entries[k][..self.panels[k].series.iter().filter(|s| !s.label.is_empty()).count()];
        let shared = self.panels.len() > 1
            && !curves(0).is_empty()
            && (0..self.panels.len()).all(|k| curves(k) == curves(0));
        let mut figure_entries = if shared { curves(0).to_vec() } else { Vec::new() };
        for e in entries.iter().flatten() {
            if shared && !figure_entries.contains(e) {
                figure_entries.push(e.clone());
            }
        }
        let mut layout = Layout::default();
        let (grid_area, figure_legend) = if shared && self.panels.len() < cells {
            (root.clone(), None)
        } else if shared {
            let width = legend_width(&root, &figure_entries, root.dim_in_pixel().1 as i32)?;
            let (w, _) = root.dim_in_pixel();
            let (left, right) = root.split_horizontally(w as i32 - width - 2 * PAD);
            (left, Some(right))
        } else {
            (root.clone(), None)
        };
        let areas = grid_area.split_evenly(self.grid);
        for (k, panel) in self.panels.iter().enumerate() {
            let Some(area) = areas.get(k) else { break };
            let own = if shared { &[][..] } else { &entries[k][..] };
            draw_panel(area, panel, own, &mut layout)?;
        }
        if shared {
            let area =
                figure_legend.as_ref().or_else(|| areas.get(self.panels.len())).ok_or("no legend area")?;
            let height = area.dim_in_pixel().1 as i32;
            draw_legend(area, &figure_entries, height, &mut layout)?;
        }
        root.present().map_err(|x| e(&x))?;
        Ok(layout)
    }
}

/// The legend entries of `panel`: its labelled curves, then its labelled reference lines.
fn entries(panel: &Panel) -> Vec<Entry> {
    let mut out: Vec<Entry> = panel
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(k, s)| Entry {
            label: round_long_numbers(&s.label).into_owned(),
            color: color(panel, k),
            dashed: s.dashed,
            markers: s.markers || s.stems,
            width: if s.bold {
                6
            } else if s.reference {
                2
            } else {
                3
            },
        })
        .collect();
    out.extend(panel.shade.iter().filter(|(l, _, _)| !l.is_empty()).map(|(l, _, _)| Entry {
        label: round_long_numbers(l).into_owned(),
        color: SHADE,
        dashed: false,
        markers: false,
        width: 12,
    }));
    out.extend(panel.hlines.iter().filter(|(l, _)| !l.is_empty()).map(|(l, _)| Entry {
        label: round_long_numbers(l).into_owned(),
        color: BLACK,
        dashed: true,
        markers: false,
        width: 1,
    }));
    out
}

/// The colour of the `k`-th series of `panel`: black for a reference, else the palette in
/// order over the other series.
fn color(panel: &Panel, k: usize) -> RGBColor {
    if panel.series[k].reference {
        return RGBColor(0, 0, 0);
    }
    let place = panel.series[..k].iter().filter(|s| !s.reference).count();
    COLORS[place % COLORS.len()]
}

/// Rows of entries a column holds in a legend `height` px high, and the columns needed.
fn legend_grid(n: usize, height: i32) -> (usize, usize) {
    let rows = (((height - 2 * PAD - 40) / ENTRY_HEIGHT).max(1) as usize).min(n.max(1));
    (rows, n.div_ceil(rows).max(1))
}

/// Width [px] of the legend of `entries` in an area `height` px high.
fn legend_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    height: i32,
) -> Result<i32, String> {
    let font = ("sans-serif", LEGEND_FONT).into_text_style(area);
    let mut text = 0;
    for e in entries {
        text = text.max(area.estimate_text_size(&e.label, &font).map_err(|x| x.to_string())?.0 as i32);
    }
    let (_, cols) = legend_grid(entries.len(), height);
    Ok(cols as i32 * (SWATCH + 8 + text + 14) + PAD)
}

/// Draws the legend of `entries` at the top left of `area`, in columns as its height needs.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    height: i32,
    layout: &mut Layout,
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let width = legend_width(area, entries, height)?;
    let (rows, cols) = legend_grid(entries.len(), height);
    let column = (width - PAD) / cols as i32;
    let (x0, y0) = (PAD / 2, 40);
    let bottom = y0 + rows as i32 * ENTRY_HEIGHT + PAD;
    area.draw(&Rectangle::new([(x0, y0), (x0 + width, bottom)], WHITE.filled())).map_err(|x| e(&x))?;
    area.draw(&Rectangle::new([(x0, y0), (x0 + width, bottom)], BLACK.stroke_width(1))).map_err(|x| e(&x))?;
    let offset = area.get_base_pixel();
    layout.legends.push((offset.0 + x0, offset.1 + y0, offset.0 + x0 + width + 1, offset.1 + bottom + 1));
    for (k, entry) in entries.iter().enumerate() {
        let (col, row) = ((k / rows) as i32, (k % rows) as i32);
        let x = x0 + PAD + col * column;
        let y = y0 + PAD / 2 + row * ENTRY_HEIGHT + ENTRY_HEIGHT / 2;
        let style = entry.color.stroke_width(entry.width);
        if entry.dashed {
            for piece in 0..3 {
                let a = x + piece * 10;
                area.draw(&PathElement::new([(a, y), (a + 6, y)], style)).map_err(|x| e(&x))?;
            }
        } else {
            area.draw(&PathElement::new([(x, y), (x + SWATCH, y)], style)).map_err(|x| e(&x))?;
        }
        if entry.markers {
            area.draw(&Circle::new((x + SWATCH / 2, y), 5, entry.color.filled())).map_err(|x| e(&x))?;
        }
        area.draw(&Text::new(
            entry.label.clone(),
            (x + SWATCH + 8, y - LEGEND_FONT as i32 / 2 - 1),
            ("sans-serif", LEGEND_FONT).into_font(),
        ))
        .map_err(|x| e(&x))?;
    }
    Ok(())
}

/// A tick label: the value to meaningful digits, 0 for what is rounding next to the range.
fn tick(value: f64, span: f64) -> String {
    if value.abs() <= 1e-9 * span.abs() { "0".into() } else { significant(value, 6) }
}

/// Draws `panel` into `area`, with the legend of `entries` (if any) beside its plot.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    entries: &[Entry],
    layout: &mut Layout,
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let points = || panel.series.iter().flat_map(|s| s.points.iter().filter(finite));
    let (x_lo, x_hi) =
        points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    if !x_lo.is_finite() {
        return Ok(());
    }
    let (w, h) = area.dim_in_pixel();
    let (plot_area, legend_area) = if entries.is_empty() {
        (area.clone(), None)
    } else {
        let width = legend_width(area, entries, h as i32)?.min(w as i32 / 2);
        let (left, right) = area.split_horizontally(w as i32 - width - PAD);
        (left, Some(right))
    };
    // room for markers at the edges
    let x_pad =
        if panel.series.iter().any(|s| s.markers || s.stems) { 0.04 * (x_hi - x_lo).max(1e-9) } else { 0.0 };
    let (x_lo, x_hi) = (x_lo - x_pad, x_hi + x_pad);
    let (y_lo, y_hi) = panel.y_range.unwrap_or_else(|| {
        let stems = panel.series.iter().any(|s| s.stems).then_some(0.0);
        let (lo, hi) = points()
            .map(|p| p.1)
            .chain(panel.hlines.iter().map(|h| h.1))
            .chain(stems)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
        let pad = ((hi - lo) * 0.08).max(1e-9);
        (lo - pad, hi + pad)
    });
    let (x_hi, y_hi) = (x_hi.max(x_lo + 1e-9), y_hi.max(y_lo + 1e-9));
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(round_long_numbers(&panel.title), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)
        .map_err(|x| e(&x))?;
    let (x_span, y_span) = (x_hi - x_lo, y_hi - y_lo);
    chart
        .configure_mesh()
        .x_desc(round_long_numbers(&panel.x_desc))
        .y_desc(round_long_numbers(&panel.y_desc))
        .x_label_formatter(&|v| tick(*v, x_span))
        .y_label_formatter(&|v| tick(*v, y_span))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    layout.plots.push((xr.start, yr.start, xr.end, yr.end));
    let clip = |p: &(f64, f64)| (p.0, p.1.clamp(y_lo, y_hi));
    let mut drawn: Vec<(f64, f64)> = Vec::new();
    if let Some((_, a, b)) = &panel.shade {
        let (a, b) = (a.clamp(x_lo, x_hi), b.clamp(x_lo, x_hi));
        chart.draw_series([Rectangle::new([(a, y_lo), (b, y_hi)], SHADE.filled())]).map_err(|x| e(&x))?;
    }
    for (k, s) in panel.series.iter().enumerate() {
        let color = color(panel, k);
        let style = color.stroke_width(if s.bold { 5 } else { 2 });
        let line: Vec<(f64, f64)> = s.points.iter().filter(finite).map(clip).collect();
        if s.stems {
            for &(x, y) in &line {
                let base = 0.0f64.clamp(y_lo, y_hi);
                chart.draw_series(LineSeries::new([(x, base), (x, y)], style)).map_err(|x| e(&x))?;
                drawn.push((x, base));
            }
        } else if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(line.iter().copied(), 10, 6, style))
                .map_err(|x| e(&x))?;
        } else {
            chart.draw_series(LineSeries::new(line.iter().copied(), style)).map_err(|x| e(&x))?;
        }
        if s.markers || s.stems {
            let fill = color.filled();
            chart.draw_series(line.iter().map(|&p| Circle::new(p, 6, fill))).map_err(|x| e(&x))?;
        }
        drawn.extend(line);
    }
    for (_, y) in &panel.hlines {
        let ends = [(x_lo, *y), (x_hi, *y)];
        chart.draw_series(DashedLineSeries::new(ends, 6, 6, BLACK.stroke_width(1))).map_err(|x| e(&x))?;
        drawn.extend(ends.iter().map(clip));
    }
    let plot = chart.plotting_area();
    layout.points.extend(drawn.iter().map(|p| plot.map_coordinate(p)));
    if let Some(legend) = legend_area {
        draw_legend(&legend, entries, h as i32, layout)?;
    }
    Ok(())
}

/// One panel's signal, in display units, from a response.
type Signal = fn(&Response) -> Vec<f64>;

/// One response of a response figure: its label and samples.
pub type Labelled<'a> = (String, &'a Response);

/// Draws `series` (label, response) as the paper's response figure: θ, δ, x (with the
/// `targets` as reference lines), v and the jib acceleration over time, with `torb`, TORB's
/// response of the same maneuver, dashed in black in every panel when given.
pub fn response_figure(
    path: &Path,
    title: &str,
    series: &[Labelled],
    torb: Option<&Labelled>,
    targets: &[f64],
) -> Result<(), PlotError> {
    if series.is_empty() || series.iter().all(|(_, r)| r.is_empty()) {
        return Err(PlotError::Empty);
    }
    let signals: [(&str, &str, Signal); 5] = [
        ("swing angle θ", "θ [deg]", |r| r.theta().iter().map(|v| v.to_degrees()).collect()),
        ("wall wave height δ", "δ [mm]", |r| r.delta().iter().map(|v| v * 1e3).collect()),
        ("jib position x", "x [m]", |r| r.x.clone()),
        ("jib velocity v", "v [m/s]", |r| r.v.clone()),
        ("jib acceleration u", "u [m/s²]", |r| r.u_acc.clone()),
    ];
    let grid: Vec<Panel> = signals
        .iter()
        .map(|(name, axis, signal)| Panel {
            title: name.to_string(),
            x_desc: "time [s]".into(),
            y_desc: axis.to_string(),
            series: series
                .iter()
                .map(|(label, r)| Series {
                    label: label.clone(),
                    points: r.t.iter().copied().zip(signal(r)).collect(),
                    ..Series::default()
                })
                .chain(torb.map(|(label, r)| Series {
                    label: label.clone(),
                    points: r.t.iter().copied().zip(signal(r)).collect(),
                    dashed: true,
                    reference: true,
                    ..Series::default()
                }))
                .collect(),
            hlines: if axis.starts_with('x') {
                targets.iter().map(|&d| (format!("target x = {} m", significant(d, 6)), d)).collect()
            } else {
                Vec::new()
            },
            ..Panel::default()
        })
        .collect();
    panels(path, title, &grid, (3, 2))
}

/// Draws the designed command `table` (as `crane design` exports it): its jib acceleration,
/// velocity and position over the move, with the target `d`, and the impulses of its shaper
/// when it has one.
pub fn command_figure(path: &Path, table: &CommandTable) -> Result<(), PlotError> {
    let b = &table.breakpoints;
    if b.is_empty() {
        return Err(PlotError::Empty);
    }
    let end = table.facts.duration;
    let ends: Vec<f64> = b.iter().skip(1).map(|p| p.time).chain([end.max(b[b.len() - 1].time)]).collect();
    // each breakpoint's acceleration holds to the next (a sampled command is joined instead);
    // between breakpoints v is linear and x quadratic in time
    let mut u = Vec::new();
    let (mut v, mut x) = (Vec::new(), Vec::new());
    for (p, &t1) in b.iter().zip(&ends) {
        u.push((p.time, p.u_acc));
        if !table.sampled {
            u.push((t1, p.u_acc));
        }
        for k in 0..=8 {
            let tau = (t1 - p.time) * k as f64 / 8.0;
            v.push((p.time + tau, p.v + p.u_acc * tau));
            x.push((p.time + tau, p.x + p.v * tau + 0.5 * p.u_acc * tau * tau));
        }
    }
    let name = table.command.clone();
    let panel = |title: &str, y: &str, points: Vec<(f64, f64)>| Panel {
        title: title.into(),
        x_desc: "time [s]".into(),
        y_desc: y.into(),
        series: vec![Series { label: name.clone(), points, ..Series::default() }],
        ..Panel::default()
    };
    let f = &table.facts;
    let mut grid = vec![
        panel("jib acceleration u", "u [m/s²]", u),
        panel("jib velocity v", "v [m/s]", v),
        Panel {
            hlines: vec![(format!("target d = {} m", significant(f.d, 6)), f.d)],
            ..panel("jib position x", "x [m]", x)
        },
    ];
    if !table.impulses.is_empty() {
        grid.push(Panel {
            title: "impulses of the shaper".into(),
            x_desc: "time [s]".into(),
            y_desc: "amplitude [-]".into(),
            series: vec![Series {
                label: format!("{name}: {} impulses", table.impulses.len()),
                points: table.impulses.iter().map(|i| (i.time, i.amplitude)).collect(),
                stems: true,
                ..Series::default()
            }],
            ..Panel::default()
        });
    }
    let title = format!(
        "{name}: T = {} s, t_a = {} s, v_f = {} m/s, d = {} m",
        significant(f.duration, 5),
        significant(f.t_a, 5),
        significant(f.v_f, 5),
        significant(f.d, 6)
    );
    panels(path, &title, &grid, (2, 2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(label: &str, f: impl Fn(f64) -> f64) -> Series {
        Series {
            label: label.into(),
            points: (0..=200).map(|i| i as f64 * 0.05).map(|t| (t, f(t))).collect(),
            ..Series::default()
        }
    }

    fn inside((x, y): (i32, i32), (l, t, r, b): Rect) -> bool {
        x >= l && x < r && y >= t && y < b
    }

    fn disjoint(a: Rect, b: Rect) -> bool {
        a.2 <= b.0 || b.2 <= a.0 || a.3 <= b.1 || b.3 <= a.1
    }

    /// Every drawn point stays in its plot area, no legend box meets a plot area, so no legend
    /// covers a point or a line between two points (each plot area is convex).
    fn assert_legends_hide_nothing(layout: &Layout) {
        assert!(!layout.legends.is_empty(), "a figure with labels draws a legend");
        assert!(!layout.points.is_empty());
        for p in &layout.points {
            assert!(layout.plots.iter().any(|&r| inside(*p, r)), "point {p:?} outside every plot area");
            for &l in &layout.legends {
                assert!(!inside(*p, l), "legend {l:?} covers the drawn point {p:?}");
            }
        }
        for &l in &layout.legends {
            for &r in &layout.plots {
                assert!(disjoint(l, r), "legend {l:?} overlaps the plot area {r:?}");
            }
        }
    }

    #[test]
    fn twenty_six_curves_keep_their_legend_off_the_data() {
        let series: Vec<Series> = (0..26)
            .map(|k| curve(&format!("h/W = {}", 0.285 + 0.015 * k as f64), move |t| (t + k as f64).sin()))
            .collect();
        let panel = Panel {
            title: "sweep".into(),
            x_desc: "t [s]".into(),
            y_desc: "y [-]".into(),
            series,
            ..Panel::default()
        };
        let figure = Figure { title: "26 curves", panels: &[panel], grid: (1, 1) };
        let mut svg = String::new();
        let layout = figure.draw(SVGBackend::with_string(&mut svg, SIZE).into_drawing_area()).unwrap();
        assert_legends_hide_nothing(&layout);
        // all 26 labels are drawn, rounded: 0.285 + 0.015·k prints with 17 digits for some k
        let texts: Vec<&str> = svg.lines().filter(|l| !l.starts_with('<')).collect();
        for k in 0..26 {
            let shown = significant(0.285 + 0.015 * k as f64, 6);
            assert!(
                texts.contains(&format!("h/W = {shown}").as_str()),
                "label of curve {k} ({shown}) is missing"
            );
        }
        assert!(
            texts.iter().all(|t| !t.contains("0000000") && !t.contains("9999999")),
            "a text shows a rounding"
        );
    }

    #[test]
    fn per_panel_and_shared_legends_hide_nothing() {
        let a = Panel {
            title: "a".into(),
            series: vec![curve("sin", f64::sin), curve("cos", f64::cos)],
            hlines: vec![("5 % band".into(), 0.05)],
            ..Panel::default()
        };
        let b = Panel { title: "b".into(), series: vec![curve("other", |t| t * t)], ..Panel::default() };
        for (panels, grid) in [
            (vec![a.clone(), b], (1, 2)),
            (vec![a.clone(), a.clone(), a.clone()], (2, 2)),
            (vec![a.clone(), a], (1, 2)),
        ] {
            let figure = Figure { title: "legends", panels: &panels, grid };
            let mut svg = String::new();
            let layout = figure.draw(SVGBackend::with_string(&mut svg, SIZE).into_drawing_area()).unwrap();
            assert_legends_hide_nothing(&layout);
            assert_eq!(layout.plots.len(), panels.len());
        }
    }

    #[test]
    fn the_format_follows_the_extension_and_any_other_is_refused() {
        assert_eq!(Format::of(Path::new("a/b.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::of(Path::new("b.svg")).unwrap(), Format::Svg);
        assert_eq!(Format::of(Path::new("b.pdf")).unwrap(), Format::Pdf);
        for bad in ["b.jpg", "b", "b.png.txt"] {
            let e = Format::of(Path::new(bad)).unwrap_err().to_string();
            assert!(e.contains(".png, .svg or .pdf") && e.contains(bad), "{e}");
        }
    }

    #[test]
    fn ticks_show_meaningful_digits() {
        assert_eq!(tick(0.30000000000000004, 1.0), "0.3");
        assert_eq!(tick(1e-17, 1.0), "0");
        assert_eq!(tick(0.28500000000000003, 1.0), "0.285");
    }
}
