//! The studies in rhai, thin over [`crate::study`]: each takes a crane, the
//! commands and a map of options (unknown keys are errors naming them), runs
//! its sweep on all cores and returns plain maps and arrays a script can
//! print, write or plot; `plot_curves` draws x–y panels (PNG, SVG or PDF); `tune` ranks the commands.
//!
//! - `sensitivity(crane, commands, #{ vary: "h", ratios: [...], model })`
//! - `initial_disturbance(crane, command, #{ theta_0: [deg...], q1_0: [fraction of h...] })`
//! - `tradeoff(crane, command, #{ levels: [m...], dtau_max })`
//! - `unmodelled_modes(crane, command, [n_design...])`
//! - `wall_force(crane, commands, #{ t_end, dt_out })`
//! - `compare(crane, commands)`
//! - `plot_curves(panels_or_curves, "file.png", #{ title, layout: [rows, cols] })`

use super::command::ScriptCommand;
use super::crane::Crane;
use super::sandbox::{OutputDir, WorkBudget};
use super::values::{RResult, fail, float_array as floats, from_map, record, to_json};
use crate::command::DesignSpec;
use crate::model::ModelKind;
use crate::report::{Panel, Series, panels};
use crate::study::{self, Varied};
use rhai::{Array, Dynamic, Engine, Map};
use serde::{Deserialize, Serialize, de::DeserializeOwned};

/// Commands to study: each a command (labelled by its `to_string`) or `#{ label, command }`.
fn labelled_commands(cases: &Array) -> RResult<Vec<(String, DesignSpec)>> {
    cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if let Some(cmd) = c.clone().try_cast::<ScriptCommand>() {
                return Ok((cmd.describe(), cmd.0));
            }
            let Some(m) = c.clone().try_cast::<Map>() else {
                return fail(format!(
                    "command {i}: give a command or #{{ label, command }}, not a {}",
                    c.type_name()
                ));
            };
            let cmd = m.get("command").and_then(|v| v.clone().try_cast::<ScriptCommand>());
            let Some(cmd) = cmd else {
                return fail(format!("command {i}: the map needs a `command` (e.g. msic()), got {m:?}"));
            };
            let label = match m.get("label") {
                Some(l) => l.to_string(),
                None => cmd.describe(),
            };
            Ok((label, cmd.0))
        })
        .collect()
}

fn read<T: DeserializeOwned + Serialize>(base: T, opts: &Map, what: &str) -> RResult<T> {
    from_map(&base, opts, what)
}

#[derive(Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct SensitivityOptions {
    vary: String,
    ratios: Vec<f64>,
    model: ModelKind,
}

impl Default for SensitivityOptions {
    fn default() -> Self {
        SensitivityOptions {
            vary: "h".into(),
            ratios: (0..=24).map(|k| 0.7 + 0.025 * k as f64).collect(),
            model: ModelKind::Nonlinear,
        }
    }
}

fn sensitivity(c: &Crane, cases: &Array, opts: &Map, progress: bool) -> RResult<Array> {
    let o = read(SensitivityOptions::default(), opts, "sensitivity options")?;
    let varied = Varied::parse(&o.vary).or_else(|e| fail(e.to_string()))?;
    let cases = labelled_commands(cases)?;
    let curves = study::sensitivity(&c.0, varied, &o.ratios, &cases, o.model, progress.into())
        .or_else(|e| fail(e.to_string()))?;
    Ok(curves
        .into_iter()
        .map(|cv| {
            let band = cv.band;
            Dynamic::from_map(record([
                ("label", cv.label.into()),
                ("command", cv.kind.name().into()),
                ("n_design", (cv.n_design as rhai::INT).into()),
                ("dtau", cv.dtau.into()),
                ("t_a", cv.accel_end.into()),
                ("T", cv.duration.into()),
                ("ratio", floats(cv.points.iter().map(|p| p.ratio))),
                ("percent", floats(cv.points.iter().map(|p| p.percent))),
                ("residual", floats(cv.points.iter().map(|p| p.residual))),
                ("band_lo", band.map_or(f64::NAN, |b| b.lo).into()),
                ("band_hi", band.map_or(f64::NAN, |b| b.hi).into()),
                ("band_width", band.map_or(0.0, |b| b.width()).into()),
                ("band_open", band.is_some_and(|b| b.open_lo || b.open_hi).into()),
            ]))
        })
        .collect())
}

#[derive(Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct TuneOptions {
    /// Fill levels and cable lengths to hold, `[lo, hi]` [m].
    h_range: Option<[f64; 2]>,
    a_range: Option<[f64; 2]>,
    /// Worst residual allowed [% of TORB's].
    tol: f64,
    model: ModelKind,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions { h_range: None, a_range: None, tol: 5.0, model: ModelKind::Nonlinear }
    }
}

/// `tune(crane, #{ h_range: [lo, hi], a_range: [lo, hi], tol })`: the ranked table, a map a
/// command, fastest first (`crane tune`).
fn tune(c: &Crane, opts: &Map, progress: bool) -> RResult<Array> {
    let o = read(TuneOptions::default(), opts, "tune options")?;
    if o.h_range.is_none() && o.a_range.is_none() {
        return fail("tune: give the uncertainty, h_range: [lo, hi] and/or a_range: [lo, hi] (metres)");
    }
    let spec = study::TuneSpec {
        h_range: o.h_range.map(|[a, b]| (a, b)),
        a_range: o.a_range.map(|[a, b]| (a, b)),
        tol_percent: o.tol,
        model: o.model,
    };
    let t = study::tune(&c.0, &crate::command::DesignSpec::default(), &spec, progress.into())
        .or_else(|e| fail(e.to_string()))?;
    Ok(t.candidates
        .into_iter()
        .map(|cd| {
            let band = |end: fn((f64, f64)) -> f64| floats(cd.bands.iter().map(|b| b.map_or(f64::NAN, end)));
            Dynamic::from_map(record([
                ("command", cd.command.into()),
                ("settings", cd.settings.clone().into()),
                ("T", cd.duration.into()),
                ("worst_pct", cd.worst_percent.into()),
                ("max_delta_mm", (1e3 * cd.max_delta).into()),
                ("recommended", cd.recommended.into()),
                ("band_lo_pct", band(|b| b.0)),
                ("band_hi_pct", band(|b| b.1)),
                ("h", floats(cd.points.iter().map(|p| p.h))),
                ("a", floats(cd.points.iter().map(|p| p.a))),
                ("percent", floats(cd.points.iter().map(|p| p.percent))),
            ]))
        })
        .collect())
}

#[derive(Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct DisturbanceOptions {
    /// Initial swing angles [deg] (each with no initial slosh).
    theta_0: Vec<f64>,
    /// Initial first-mode slosh as fractions of h (each with no initial swing).
    q1_0: Vec<f64>,
    model: ModelKind,
}

impl Default for DisturbanceOptions {
    fn default() -> Self {
        DisturbanceOptions {
            theta_0: (-4..=4).map(|k| 0.5 * k as f64).collect(),
            q1_0: (0..=4).map(|k| 0.025 * k as f64).collect(),
            model: ModelKind::Nonlinear,
        }
    }
}

fn initial_disturbance(c: &Crane, cmd: &ScriptCommand, opts: &Map, progress: bool) -> RResult<Array> {
    let o = read(DisturbanceOptions::default(), opts, "initial_disturbance options")?;
    let h = c.0.level;
    let states: Vec<(f64, f64)> = o
        .theta_0
        .iter()
        .map(|deg| (deg.to_radians(), 0.0))
        .chain(o.q1_0.iter().map(|f| (0.0, f * h)))
        .collect();
    let rows = study::disturbance(&c.0, &cmd.0, &states, o.model, progress.into())
        .or_else(|e| fail(e.to_string()))?;
    Ok(rows
        .into_iter()
        .map(|r| {
            Dynamic::from_map(record([
                ("theta_0", r.theta_0.to_degrees().into()),
                ("q1_0", (r.q1_0 / h).into()),
                ("initial", r.initial.into()),
                ("residual", r.residual.into()),
                ("replanned", r.replanned.into()),
                ("torb_residual", r.torb_residual.into()),
            ]))
        })
        .collect())
}

#[derive(Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct TradeoffOptions {
    /// Liquid levels [m] (empty: the crane's).
    levels: Vec<f64>,
    /// Longest step length [s].
    dtau_max: f64,
    model: ModelKind,
}

impl Default for TradeoffOptions {
    fn default() -> Self {
        TradeoffOptions { levels: Vec::new(), dtau_max: 0.4, model: ModelKind::Nonlinear }
    }
}

fn tradeoff(c: &Crane, cmd: &ScriptCommand, opts: &Map, progress: bool) -> RResult<Array> {
    let o = read(TradeoffOptions::default(), opts, "tradeoff options")?;
    let levels = if o.levels.is_empty() { vec![c.0.level] } else { o.levels };
    let curves = study::tradeoff(&c.0, &levels, &cmd.0, o.dtau_max, o.model, progress.into())
        .or_else(|e| fail(e.to_string()))?;
    Ok(curves
        .into_iter()
        .map(|cv| {
            let pts = &cv.points;
            Dynamic::from_map(record([
                ("h", cv.level.into()),
                ("torb_T", cv.torb_duration.into()),
                ("torb_psi", cv.torb_psi_mm.into()),
                ("dtau", floats(pts.iter().map(|p| p.dtau))),
                ("t_a", floats(pts.iter().map(|p| p.accel_end))),
                ("T", floats(pts.iter().map(|p| p.duration))),
                ("psi", floats(pts.iter().map(|p| p.psi_mm))),
                ("reduction", floats(pts.iter().map(|p| p.reduction_percent))),
                ("residual", floats(pts.iter().map(|p| p.residual))),
            ]))
        })
        .collect())
}

#[derive(Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
struct ModelOption {
    model: ModelKind,
}

fn unmodelled_modes(c: &Crane, cmd: &ScriptCommand, n: &Array, opts: &Map, progress: bool) -> RResult<Array> {
    let o = read(ModelOption::default(), opts, "unmodelled_modes options")?;
    let n_designs = n
        .iter()
        .map(|v| match v.as_int() {
            Ok(k) if k > 0 => Ok(k as usize),
            _ => fail(format!("n_design must be a positive integer, got {v} ({})", v.type_name())),
        })
        .collect::<RResult<Vec<usize>>>()?;
    let rows = study::unmodelled_modes(&c.0, &cmd.0, &n_designs, o.model, progress.into())
        .or_else(|e| fail(e.to_string()))?;
    Ok(rows
        .into_iter()
        .map(|r| {
            Dynamic::from_map(record([
                ("n_design", (r.n_design as rhai::INT).into()),
                ("dtau", r.dtau.into()),
                ("t_a", r.accel_end.into()),
                ("T", r.duration.into()),
                ("psi", r.psi_mm.into()),
                ("residual", r.residual.into()),
                ("residual_percent", r.residual_percent.into()),
            ]))
        })
        .collect())
}

fn compare(c: &Crane, cases: &Array, progress: bool) -> RResult<Array> {
    let cases = labelled_commands(cases)?;
    let specs: Vec<DesignSpec> = cases.iter().map(|(_, s)| s.clone()).collect();
    let reports = study::compare(&c.0, &specs, progress.into()).or_else(|e| fail(e.to_string()))?;
    Ok(reports
        .into_iter()
        .zip(cases)
        .map(|(r, (label, _))| {
            Dynamic::from_map(record([
                ("label", label.into()),
                ("command", r.kind.name().into()),
                ("T", r.duration.into()),
                ("t_a", r.accel_end.into()),
                ("psi", r.psi_mm.into()),
                ("residual", r.residual.into()),
                ("linear_residual", r.linear_residual.into()),
                ("residual_percent", r.residual_percent.into()),
                ("peak_accel", r.peak_accel.into()),
            ]))
        })
        .collect())
}

#[derive(Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct WallForceOptions {
    t_end: f64,
    dt_out: f64,
    model: ModelKind,
}

impl Default for WallForceOptions {
    fn default() -> Self {
        WallForceOptions { t_end: 8.0, dt_out: 2e-3, model: ModelKind::Nonlinear }
    }
}

fn wall_force(c: &Crane, cases: &Array, opts: &Map, progress: bool) -> RResult<Array> {
    let o = read(WallForceOptions::default(), opts, "wall_force options")?;
    let cases = labelled_commands(cases)?;
    let specs: Vec<DesignSpec> = cases.iter().map(|(_, s)| s.clone()).collect();
    let runs = study::wall_force(&c.0, &specs, o.t_end, o.dt_out, o.model, progress.into())
        .or_else(|e| fail(e.to_string()))?;
    Ok(runs
        .into_iter()
        .zip(cases)
        .map(|(w, (label, _))| {
            Dynamic::from_map(record([
                ("label", label.into()),
                ("command", w.kind.name().into()),
                ("T", w.duration.into()),
                ("t", floats(w.t)),
                ("force", floats(w.force)),
                ("peak", w.peak.into()),
                ("residual_peak", w.residual_peak.into()),
            ]))
        })
        .collect())
}

#[derive(Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
struct CurveSpec {
    label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    dashed: bool,
    markers: bool,
}

#[derive(Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
struct PanelSpec {
    title: String,
    x_label: String,
    y_label: String,
    curves: Vec<CurveSpec>,
    /// A dashed reference line at this y (e.g. the 5 % band), labelled `hline_label`.
    hline: Option<f64>,
    hline_label: String,
    y_range: Option<[f64; 2]>,
}

#[derive(Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
struct PlotOptions {
    title: String,
    layout: Option<[usize; 2]>,
}

fn panel(spec: PanelSpec, k: usize) -> RResult<Panel> {
    let series = spec
        .curves
        .into_iter()
        .map(|c| {
            if c.x.len() != c.y.len() {
                return fail(format!(
                    "panel {k}, curve {:?}: x has {} values but y has {}",
                    c.label,
                    c.x.len(),
                    c.y.len()
                ));
            }
            Ok(Series {
                label: c.label,
                points: c.x.into_iter().zip(c.y).collect(),
                dashed: c.dashed,
                markers: c.markers,
                ..Series::default()
            })
        })
        .collect::<RResult<Vec<Series>>>()?;
    let hline_label = if spec.hline_label.is_empty() { "reference".to_string() } else { spec.hline_label };
    Ok(Panel {
        title: spec.title,
        x_desc: spec.x_label,
        y_desc: spec.y_label,
        series,
        hlines: spec.hline.map(|y| (hline_label, y)).into_iter().collect(),
        y_range: spec.y_range.map(|[a, b]| (a, b)),
        shade: None,
    })
}

/// `plot_curves(what, path, opts)`: `what` is an array of panels (maps with `curves`) or
/// of curves (maps with `x` and `y`, drawn as one panel).
fn plot_curves(out: &OutputDir, what: &Array, path: &str, opts: &Map) -> RResult<()> {
    let o = read(PlotOptions::default(), opts, "plot_curves options")?;
    let one_panel =
        what.iter().all(|v| v.clone().try_cast::<Map>().is_some_and(|m| !m.contains_key("curves")));
    let json = serde_json::Value::Array(what.iter().map(to_json).collect::<RResult<_>>()?);
    let specs: Vec<PanelSpec> = if one_panel {
        let curves = serde_json::from_value(json).or_else(|e| fail(format!("plot_curves curves: {e}")))?;
        vec![PanelSpec { curves, ..PanelSpec::default() }]
    } else {
        serde_json::from_value(json).or_else(|e| fail(format!("plot_curves panels: {e}")))?
    };
    let grid = specs.into_iter().enumerate().map(|(k, s)| panel(s, k)).collect::<RResult<Vec<Panel>>>()?;
    let layout = o.layout.map(|[r, c]| (r, c)).unwrap_or(match grid.len() {
        0..=3 => (1, grid.len().max(1)),
        4 => (2, 2),
        n => (n.div_ceil(3), 3),
    });
    if layout.0 * layout.1 < grid.len() {
        return fail(format!(
            "layout {layout:?} has room for {} panels, not {}",
            layout.0 * layout.1,
            grid.len()
        ));
    }
    let file = out.resolve(path).or_else(fail)?;
    panels(&file, &o.title, &grid, layout).or_else(|e| fail(e.to_string()))
}

/// Registers the study functions (sweeps show a progress bar when `progress`), each
/// charging `budget` with its work.
pub fn register(engine: &mut Engine, out: OutputDir, progress: bool, budget: &WorkBudget) {
    let b = || budget.clone();
    let (b1, b2, b3, b4, b5, b6) = (b(), b(), b(), b(), b(), b());
    let (b7, b8, b9, b10, b11) = (b(), b(), b(), b(), b());
    engine
        .register_fn("sensitivity", move |c: Crane, cases: Array| {
            b1.charge("sensitivity", || sensitivity(&c, &cases, &Map::new(), progress))
        })
        .register_fn("sensitivity", move |c: Crane, cases: Array, o: Map| {
            b2.charge("sensitivity", || sensitivity(&c, &cases, &o, progress))
        })
        .register_fn("initial_disturbance", move |c: Crane, cmd: ScriptCommand| {
            b3.charge("initial_disturbance", || initial_disturbance(&c, &cmd, &Map::new(), progress))
        })
        .register_fn("initial_disturbance", move |c: Crane, cmd: ScriptCommand, o: Map| {
            b4.charge("initial_disturbance", || initial_disturbance(&c, &cmd, &o, progress))
        })
        .register_fn("tradeoff", move |c: Crane, cmd: ScriptCommand| {
            b5.charge("tradeoff", || tradeoff(&c, &cmd, &Map::new(), progress))
        })
        .register_fn("tradeoff", move |c: Crane, cmd: ScriptCommand, o: Map| {
            b6.charge("tradeoff", || tradeoff(&c, &cmd, &o, progress))
        })
        .register_fn("unmodelled_modes", move |c: Crane, cmd: ScriptCommand, n: Array| {
            b7.charge("unmodelled_modes", || unmodelled_modes(&c, &cmd, &n, &Map::new(), progress))
        })
        .register_fn("unmodelled_modes", move |c: Crane, cmd: ScriptCommand, n: Array, o: Map| {
            b8.charge("unmodelled_modes", || unmodelled_modes(&c, &cmd, &n, &o, progress))
        })
        .register_fn("wall_force", move |c: Crane, cases: Array| {
            b9.charge("wall_force", || wall_force(&c, &cases, &Map::new(), progress))
        })
        .register_fn("wall_force", move |c: Crane, cases: Array, o: Map| {
            b10.charge("wall_force", || wall_force(&c, &cases, &o, progress))
        })
        .register_fn("compare", move |c: Crane, cases: Array| {
            b11.charge("compare", || compare(&c, &cases, progress))
        });
    let b14 = b();
    engine.register_fn("tune", move |c: Crane, o: Map| b14.charge("tune", || tune(&c, &o, progress)));
    let (o, b12) = (out.clone(), b());
    engine.register_fn("plot_curves", move |what: Array, path: &str| {
        b12.charge("plot_curves", || plot_curves(&o, &what, path, &Map::new()))
    });
    let b13 = b();
    engine.register_fn("plot_curves", move |what: Array, path: &str, opts: Map| {
        b13.charge("plot_curves", || plot_curves(&out, &what, path, &opts))
    });
}

#[cfg(test)]
mod tests {
    use crate::script::testing::{eval, float};

    #[test]
    fn tune_gives_the_ranked_table_as_maps_with_one_recommendation() {
        let src = "let t = tune(crane(), #{ h_range: [0.02, 0.03], tol: 5.0 });";
        assert_eq!(float(&format!("{src} t.len()")), 12.0, "every designed command");
        assert_eq!(float(&format!("{src} t.filter(|r| r.recommended).len()")), 1.0);
        // TORB over TORB on every sampled plant, and the fastest move of all
        assert_eq!(float(&format!("{src} t[0].worst_pct")), 100.0);
        assert!(float(&format!("{src} t.filter(|r| r.recommended)[0].worst_pct")) <= 5.0);
        assert_eq!(float(&format!("{src} t[1].h.len()")), 9.0, "nine plants along one range");
        let e = eval("tune(crane(), #{ tol: 5.0 })").unwrap_err();
        assert!(e.contains("h_range") && e.contains("a_range"), "{e}");
        let e = eval("tune(crane(), #{ h_rang: [0.02, 0.03] })").unwrap_err();
        assert!(e.contains("h_rang"), "{e}");
    }
}
