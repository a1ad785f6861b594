//! The bindings only the command line has (feature `cli`): simulations (one run, or many
//! on all cores), `design`, the studies ([`super::study`]), tables on standard output, CSV
//! files and plots below the host's output directory.

use super::sandbox::{OutputDir, WorkBudget};
use super::values::{self, RResult, fail, float_array, record};
use super::{Crane, Host, ScriptCommand, ScriptResponse, response, study};
use crate::command::auto::Outcome;
use crate::command::{DetailedPlan, PlanDetail, plan_detailed};
use crate::model::Params;
use crate::report::{csv, format_table, response_figure};
use crate::study::{bars, sweep};
use indicatif::{ProgressBar, ProgressFinish, ProgressState, ProgressStyle};
use rhai::{Array, Dynamic, Engine, Map};

/// Registers the command line's bindings on a maneuver engine; every one that works (runs,
/// designs, studies, tables, files) charges one budget of native work ([`WorkBudget`]),
/// shown with `host.progress` as the progress line of the script `script`.
pub(super) fn register(engine: &mut Engine, host: &Host, script: &str) {
    engine.build_type::<ScriptResponse>().build_type::<super::command::ScriptLive>();
    let out = OutputDir(host.out_dir.clone());
    let budget = if host.progress {
        WorkBudget::with_bar(host.native_work, budget_bar(script, host.native_work))
    } else {
        WorkBudget::new(host.native_work)
    };
    register_simulation(engine, host.progress, &budget);
    study::register(engine, out.clone(), host.progress, &budget);
    register_output(engine, out, &budget);
}

/// The progress line of a script's native work: the budget used of the budget [s], the call
/// under way and the script's name, among the process's [`bars`] (nothing is drawn when
/// standard error is not a terminal); cleared when the engine holding it is dropped.
fn budget_bar(script: &str, budget: std::time::Duration) -> ProgressBar {
    let style = ProgressStyle::with_template(
        "{spinner} {prefix}: {msg:<12} [{bar:20}] {used}/{budget} s of native work, {elapsed}",
    )
    .map(|s| s.with_key("used", used_seconds).with_key("budget", budget_seconds))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    let length = u64::try_from(budget.as_millis()).unwrap_or(u64::MAX);
    let bar = bars().add(ProgressBar::new(length).with_style(style).with_finish(ProgressFinish::AndClear));
    bar.set_prefix(script.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

// the bar's own writer (a String) cannot fail
fn used_seconds(s: &ProgressState, w: &mut dyn std::fmt::Write) {
    let _written = write!(w, "{:.1}", s.pos() as f64 / 1e3);
}

fn budget_seconds(s: &ProgressState, w: &mut dyn std::fmt::Write) {
    let _written = write!(w, "{:.0}", s.len().unwrap_or(0) as f64 / 1e3);
}

fn register_simulation(engine: &mut Engine, progress: bool, budget: &WorkBudget) {
    let (b1, b2, b3, b4, b5) =
        (budget.clone(), budget.clone(), budget.clone(), budget.clone(), budget.clone());
    engine
        .register_fn("simulate", move |c: Crane, what: Dynamic| {
            b1.charge("simulate", || response::simulate(&c, &what, &Map::new()))
        })
        .register_fn("simulate", move |c: Crane, what: Dynamic, opts: Map| {
            b2.charge("simulate", || response::simulate(&c, &what, &opts))
        })
        .register_fn("simulate_all", move |cases: Array| {
            b3.charge("simulate_all", || simulate_all(&cases, &Map::new(), progress))
        })
        .register_fn("simulate_all", move |cases: Array, opts: Map| {
            b4.charge("simulate_all", || simulate_all(&cases, &opts, progress))
        })
        .register_fn("design", move |c: Crane, cmd: ScriptCommand| {
            b5.charge("design", || design(&c.0, &cmd))
        });
}

/// `design(crane, command)`: the command for one move over `d`, without simulating; with
/// the sine fit (`terms`, `rms_misfit`, `v_a`) or the shaper's impulses when it has them.
fn design(p: &Params, cmd: &ScriptCommand) -> RResult<Map> {
    let x0 = vec![0.0; 2 * p.n_modes + 2];
    let DetailedPlan { plan: pl, detail } = plan_detailed(p, &cmd.0, &x0).or_else(|e| fail(e.to_string()))?;
    let mut m = record([
        ("dtau", pl.dtau.into()),
        ("steps", (pl.amplitudes.len() as rhai::INT).into()),
        ("amplitudes", float_array(pl.amplitudes.iter().copied())),
        ("T", pl.command.duration().into()),
        ("t_a", pl.command.accel_end().into()),
    ]);
    m.extend(detail_fields(&detail));
    Ok(m)
}

/// What `design` adds for a command's own findings; `auto`'s with its choice and every candidate.
fn detail_fields(detail: &PlanDetail) -> Map {
    match detail {
        PlanDetail::Sine(fit) => {
            let term = |s: &crate::command::Sine| {
                Dynamic::from_map(record([
                    ("A", s.amplitude.into()),
                    ("omega", s.omega.into()),
                    ("f_hz", (s.omega / std::f64::consts::TAU).into()),
                    ("phi", s.phase.into()),
                ]))
            };
            record([
                ("terms", fit.terms.iter().map(term).collect::<Array>().into()),
                ("rms_misfit", fit.rms_misfit.into()),
                ("v_a", fit.final_velocity.into()),
            ])
        }
        PlanDetail::Shaper { impulses, .. } => record([
            ("impulse_times", float_array(impulses.times.iter().copied())),
            ("impulse_amplitudes", float_array(impulses.amplitudes.iter().copied())),
        ]),
        PlanDetail::Robust(r) => record([
            ("worst_percent", r.worst_percent.into()),
            ("peak_delta", r.peak_delta.into()),
            ("solves", (r.solves as rhai::INT).into()),
            ("solve_seconds", r.solve_seconds.into()),
        ]),
        PlanDetail::Auto(a) => {
            let tried = a.tried.iter().map(|t| {
                let mut row = record([("command", t.command.name().into())]);
                match &t.outcome {
                    Outcome::Measured { duration, worst } => {
                        row.insert("T".into(), (*duration).into());
                        row.insert("worst_percent".into(), (*worst).into());
                    }
                    Outcome::Slower { duration } => {
                        row.insert("T".into(), (*duration).into());
                    }
                    Outcome::Refused(why) => {
                        row.insert("error".into(), why.clone().into());
                    }
                }
                Dynamic::from_map(row)
            });
            let mut m = detail_fields(&a.detail);
            m.extend(record([
                ("command_used", a.chosen.name().into()),
                ("worst_percent", a.worst_percent.into()),
                ("tried", tried.collect::<Array>().into()),
            ]));
            m
        }
        PlanDetail::Steps | PlanDetail::BangBang { .. } => Map::new(),
    }
}

/// Runs every case on all cores, with a progress bar when asked.
fn simulate_all(cases: &Array, opts: &Map, progress: bool) -> RResult<Array> {
    let cases = response::parse_cases(cases, opts)?;
    let results =
        sweep("simulating", &cases, progress.into(), |(p, legs, o)| response::run_native(p, legs, o));
    results
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.map(Dynamic::from).or_else(|e| fail(format!("case {i}: {e}"))))
        .collect()
}

fn cell(v: &Dynamic) -> String {
    if let Ok(f) = v.as_float() {
        if f != 0.0 && (f.abs() < 1e-3 || f.abs() >= 1e6) { format!("{f:.4e}") } else { format!("{f:.4}") }
    } else {
        v.to_string()
    }
}

/// Rows of a table: an array of maps (keys as columns, in `columns`' order or sorted).
fn table_rows(columns: Option<&Array>, rows: &Array) -> RResult<(Vec<String>, Vec<Vec<String>>)> {
    let headers: Vec<String> = match columns {
        Some(c) => c.iter().map(|h| h.to_string()).collect(),
        None => match rows.first() {
            Some(r) if r.is_map() => r.clone().cast::<Map>().keys().map(|k| k.to_string()).collect(),
            Some(r) if r.is_array() => {
                return fail(format!(
                    "rows given as arrays need a header: print_table(headers, rows); got {}",
                    r.type_name()
                ));
            }
            _ => Vec::new(),
        },
    };
    let body = rows
        .iter()
        .map(|r| {
            if r.is_map() {
                let m = r.clone().cast::<Map>();
                Ok(headers.iter().map(|h| m.get(h.as_str()).map(cell).unwrap_or_default()).collect())
            } else if r.is_array() {
                Ok(r.clone().into_array().unwrap_or_default().iter().map(cell).collect())
            } else {
                fail(format!("a table row is a map or an array, not a {}", r.type_name()))
            }
        })
        .collect::<RResult<_>>()?;
    Ok((headers, body))
}

fn responses(what: &Dynamic) -> RResult<Vec<ScriptResponse>> {
    if let Some(r) = what.clone().try_cast::<ScriptResponse>() {
        return Ok(vec![r]);
    }
    match what.clone().into_array() {
        Ok(a) => a
            .into_iter()
            .map(|r| {
                let name = r.type_name();
                r.try_cast::<ScriptResponse>()
                    .map_or_else(|| fail(format!("plot takes responses, not a {name}")), Ok)
            })
            .collect(),
        Err(t) => fail(format!("plot takes a response or an array of responses, not a {t}")),
    }
}

fn plot(out: &OutputDir, what: &Dynamic, path: &str, opts: &Map) -> RResult<()> {
    let rs = responses(what)?;
    let labels: Vec<String> = match opts.get("labels") {
        Some(l) => l
            .clone()
            .into_array()
            .or_else(|t| fail(format!("labels must be an array, not {t}")))?
            .iter()
            .map(|x| x.to_string())
            .collect(),
        None => rs
            .iter()
            .enumerate()
            .map(|(i, r)| if r.label.is_empty() { format!("run {}", i + 1) } else { r.label.clone() })
            .collect(),
    };
    let title =
        values::opt_string(opts, "title")?.unwrap_or_else(|| "crane with a sloshing container".into());
    let file = out.resolve(path).or_else(fail)?;
    let series: Vec<(String, &crate::sim::Response)> = rs
        .iter()
        .enumerate()
        .map(|(i, r)| (labels.get(i).cloned().unwrap_or_default(), r.response.as_ref()))
        .collect();
    // TORB's response of the first run's legs, on its crane, for reference
    let torb = match rs.first().and_then(|r| r.torb_reference()) {
        Some(run) => Some(run.or_else(|e| fail(format!("plot: TORB's reference run: {e}")))?),
        None => None,
    };
    let same_crane =
        rs.iter().all(|r| r.source.as_ref().map(|s| &s.params) == rs[0].source.as_ref().map(|s| &s.params));
    let torb_label = if same_crane {
        "TORB (reference)".to_string()
    } else {
        format!("TORB on the crane of {}", series[0].0)
    };
    let reference = torb.as_ref().map(|t| (torb_label, t.response.as_ref()));
    let targets = rs.first().map(|r| r.targets()).unwrap_or_default();
    response_figure(&file, &title, &series, reference.as_ref(), &targets).or_else(|e| fail(e.to_string()))
}

fn register_output(engine: &mut Engine, out: OutputDir, budget: &WorkBudget) {
    let b = budget.clone();
    engine.register_fn("print_table", move |rows: Array| -> RResult<()> {
        b.charge("print_table", || {
            let (h, b) = table_rows(None, &rows)?;
            bars().suspend(|| print!("{}", format_table(&h, &b)));
            Ok(())
        })
    });
    let b = budget.clone();
    engine.register_fn("print_table", move |headers: Array, rows: Array| -> RResult<()> {
        b.charge("print_table", || {
            let (h, b) = table_rows(Some(&headers), &rows)?;
            bars().suspend(|| print!("{}", format_table(&h, &b)));
            Ok(())
        })
    });
    let (o, b) = (out.clone(), budget.clone());
    engine.register_fn("write_csv", move |r: ScriptResponse, path: &str| -> RResult<()> {
        b.charge("write_csv", || {
            let file = o.resolve(path).or_else(fail)?;
            csv::write_response(&file, &r.response)
                .or_else(|e| fail(format!("cannot write {}: {e}", file.display())))
        })
    });
    let (o, b) = (out.clone(), budget.clone());
    engine.register_fn("write_csv", move |headers: Array, rows: Array, path: &str| -> RResult<()> {
        b.charge("write_csv", || {
            let (h, b) = table_rows(Some(&headers), &rows)?;
            let file = o.resolve(path).or_else(fail)?;
            csv::write_table(&file, &h, &b).or_else(|e| fail(format!("cannot write {}: {e}", file.display())))
        })
    });
    let (o, b) = (out.clone(), budget.clone());
    engine.register_fn("plot", move |what: Dynamic, path: &str| {
        b.charge("plot", || plot(&o, &what, path, &Map::new()))
    });
    let (o, b) = (out, budget.clone());
    engine.register_fn("plot", move |what: Dynamic, path: &str, opts: Map| {
        b.charge("plot", || plot(&o, &what, path, &opts))
    });
}
