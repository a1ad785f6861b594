//! rhai scripts: maneuvers (evaluated by the FMU at initialization) and
//! studies (run by `crane run`, printing tables, writing CSV and plots; the
//! paper's studies are bound in [`study`]).
//!
//! The bindings are thin: small `Clone` values — [`Crane`], [`ScriptCommand`],
//! [`ScriptManeuver`], [`ScriptResponse`] — each registered by its own
//! `CustomType::build`, over the core's planner and simulation. The engine is
//! sandboxed ([`sandbox`]): bounded operations, sizes and call depth, no
//! modules, and files written only below the caller's output directory.
//! Numbers may be written as integers wherever floats are meant.

pub mod command;
pub mod crane;
pub mod maneuver;
pub mod response;
pub mod sandbox;
pub mod study;
pub mod values;

pub use command::ScriptCommand;
pub use crane::Crane;
pub use maneuver::ScriptManeuver;
pub use response::{RunOptions, ScriptResponse};

use crate::command::{DetailedPlan, Leg, PlanDetail, plan_detailed};
use crate::model::Params;
use crate::report::{csv, format_table, four_panels};
use crate::study::sweep;
use rhai::{Array, Dynamic, Engine, Map, Scope};
use sandbox::{Limits, OutputDir};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;
use values::{RResult, fail, float_array, record};

/// Why a script did not give what was asked of it.
#[derive(Debug, Error)]
pub enum ScriptError {
    #[error("cannot read script {path}: {source}")]
    Read { path: String, source: std::io::Error },
    /// A script path that names a device, a FIFO, a directory or a socket.
    #[error(
        "cannot read script {path}: it is a {kind}, not a regular file (scripts are read from regular files only)"
    )]
    NotAFile { path: String, kind: &'static str },
    /// A script file larger than [`MAX_SCRIPT_BYTES`].
    #[error("cannot read script {path}: it is larger than the limit of {limit} bytes for a script file")]
    TooLarge { path: String, limit: u64 },
    #[error("script {path}: {message}")]
    Eval { path: String, message: String },
    #[error("script {path} must end with a maneuver (e.g. `move_to(0.6, msic())`), but it gave a {got}")]
    NotAManeuver { path: String, got: String },
}

/// Where a script's `print` goes.
pub type PrintFn = Arc<dyn Fn(&str) + Send + Sync>;

/// What the host lets a script do.
#[derive(Clone, Default)]
pub struct Host {
    /// Directory for `write_csv` and `plot` (None: no file output).
    pub out_dir: Option<PathBuf>,
    /// Where `print` goes (None: standard output).
    pub on_print: Option<PrintFn>,
    /// Show progress bars on long sweeps.
    pub progress: bool,
}

/// A sandboxed engine with every binding registered.
pub fn engine(host: &Host) -> Engine {
    let mut engine = Engine::new();
    Limits::default().apply(&mut engine);
    engine
        .build_type::<Crane>()
        .build_type::<ScriptCommand>()
        .build_type::<ScriptManeuver>()
        .build_type::<ScriptResponse>();
    if let Some(p) = &host.on_print {
        let p = p.clone();
        engine.on_print(move |s| p(s));
        let p = host.on_print.clone();
        engine.on_debug(move |s, _, _| p.as_ref().map_or((), |p| p(s)));
    }
    let out = OutputDir(host.out_dir.clone());
    register_simulation(&mut engine, host.progress);
    study::register(&mut engine, out.clone(), host.progress);
    register_output(&mut engine, out);
    engine
}

fn register_simulation(engine: &mut Engine, progress: bool) {
    engine
        .register_fn("simulate", |c: Crane, what: Dynamic| response::simulate(&c, &what, &Map::new()))
        .register_fn("simulate", |c: Crane, what: Dynamic, opts: Map| response::simulate(&c, &what, &opts))
        .register_fn("simulate_all", move |cases: Array| simulate_all(&cases, &Map::new(), progress))
        .register_fn("simulate_all", move |cases: Array, opts: Map| simulate_all(&cases, &opts, progress))
        .register_fn("design", |c: Crane, cmd: ScriptCommand| design(&c.0, &cmd));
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
    let more = match detail {
        PlanDetail::Sine(fit) => {
            let term = |s: &crate::command::Sine| {
                Dynamic::from_map(record([
                    ("A", s.amplitude.into()),
                    ("omega", s.omega.into()),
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
        PlanDetail::Steps | PlanDetail::BangBang { .. } => Map::new(),
    };
    m.extend(more);
    Ok(m)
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
    four_panels(&file, &title, &series).or_else(|e| fail(e.to_string()))
}

fn register_output(engine: &mut Engine, out: OutputDir) {
    engine.register_fn("print_table", |rows: Array| -> RResult<()> {
        let (h, b) = table_rows(None, &rows)?;
        print!("{}", format_table(&h, &b));
        Ok(())
    });
    engine.register_fn("print_table", |headers: Array, rows: Array| -> RResult<()> {
        let (h, b) = table_rows(Some(&headers), &rows)?;
        print!("{}", format_table(&h, &b));
        Ok(())
    });
    let o = out.clone();
    engine.register_fn("write_csv", move |r: ScriptResponse, path: &str| -> RResult<()> {
        let file = o.resolve(path).or_else(fail)?;
        csv::write_response(&file, &r.response)
            .or_else(|e| fail(format!("cannot write {}: {e}", file.display())))
    });
    let o = out.clone();
    engine.register_fn("write_csv", move |headers: Array, rows: Array, path: &str| -> RResult<()> {
        let (h, b) = table_rows(Some(&headers), &rows)?;
        let file = o.resolve(path).or_else(fail)?;
        csv::write_table(&file, &h, &b).or_else(|e| fail(format!("cannot write {}: {e}", file.display())))
    });
    let o = out.clone();
    engine.register_fn("plot", move |what: Dynamic, path: &str| plot(&o, &what, path, &Map::new()));
    let o = out;
    engine.register_fn("plot", move |what: Dynamic, path: &str, opts: Map| plot(&o, &what, path, &opts));
}

/// Largest script file read: 1 MiB. The paper's longest study script is a few KiB; a
/// maneuver of [`crate::command::MAX_LEGS`] legs written out is under 50 KiB. Reading stops
/// there, so `/dev/zero` or a huge file cannot exhaust the host's memory.
pub const MAX_SCRIPT_BYTES: u64 = 1 << 20;

/// What a file of this type is called in an error.
fn file_kind(t: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        "directory"
    } else if t.is_fifo() {
        "FIFO"
    } else if t.is_char_device() {
        "character device"
    } else if t.is_block_device() {
        "block device"
    } else if t.is_socket() {
        "socket"
    } else {
        "special file"
    }
}

/// The text of the script file at `path`: a regular file of at most [`MAX_SCRIPT_BYTES`].
///
/// The type is checked before opening (opening a FIFO would block until a writer comes),
/// the file is opened non-blocking and its handle checked again (the path may have been
/// swapped in between), and at most one byte more than the limit is read.
pub fn read_script(path: &Path) -> Result<String, ScriptError> {
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    let name = path.display().to_string();
    let io = |source| ScriptError::Read { path: name.clone(), source };
    let check = |t: std::fs::FileType| {
        if t.is_file() {
            Ok(())
        } else {
            Err(ScriptError::NotAFile { path: name.clone(), kind: file_kind(t) })
        }
    };
    check(std::fs::metadata(path).map_err(io)?.file_type())?;
    let file =
        std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(path).map_err(io)?;
    check(file.metadata().map_err(io)?.file_type())?;
    let mut bytes = Vec::new();
    file.take(MAX_SCRIPT_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_SCRIPT_BYTES {
        return Err(ScriptError::TooLarge { path: name, limit: MAX_SCRIPT_BYTES });
    }
    String::from_utf8(bytes).map_err(|e| io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))
}

/// Runs the script at `path` (see [`read_script`]) and returns its value.
pub fn run_file(path: &Path, host: &Host, scope: &mut Scope) -> Result<Dynamic, ScriptError> {
    let name = path.display().to_string();
    let source = read_script(path)?;
    let engine = engine(host);
    engine
        .eval_with_scope::<Dynamic>(scope, &source)
        .map_err(|e| ScriptError::Eval { path: name, message: e.to_string() })
}

/// Evaluates a maneuver script for the plant `p` (in scope as `plant`): its value must be a
/// maneuver (a command alone is one move over `d`). `print` goes to `on_print`.
pub fn eval_maneuver(path: &Path, p: &Params, on_print: Option<PrintFn>) -> Result<Vec<Leg>, ScriptError> {
    let host = Host { out_dir: None, on_print, progress: false };
    let mut scope = Scope::new();
    scope.push_constant("plant", Crane(p.clone()));
    let value = run_file(path, &host, &mut scope)?;
    let name = path.display().to_string();
    if let Some(m) = value.clone().try_cast::<ScriptManeuver>() {
        Ok(m.legs())
    } else if let Some(c) = value.clone().try_cast::<ScriptCommand>() {
        Ok(vec![Leg::MoveTo { to: p.distance, spec: c.0 }])
    } else {
        Err(ScriptError::NotAManeuver { path: name, got: value.type_name().to_string() })
    }
}

/// Evaluates a script text with `host` (tests and one-liners).
pub fn eval_str(source: &str, host: &Host) -> Result<Dynamic, String> {
    engine(host).eval::<Dynamic>(source).map_err(|e| e.to_string())
}

#[cfg(test)]
pub(crate) mod testing {
    use super::*;

    /// Evaluates `source` with no file output and prints swallowed.
    pub fn eval(source: &str) -> Result<Dynamic, String> {
        eval_str(source, &Host { out_dir: None, on_print: Some(Arc::new(|_| {})), progress: false })
    }

    pub fn float(source: &str) -> f64 {
        let v = eval(source).unwrap_or_else(|e| panic!("{source}: {e}"));
        v.as_float()
            .or_else(|_| v.as_int().map(|i| i as f64))
            .unwrap_or_else(|t| panic!("{source} gave a {t}"))
    }
}

#[cfg(test)]
mod tests {
    use super::testing::eval;
    use super::*;

    #[test]
    fn endless_loop_ends_with_a_clear_error() {
        let err = eval("let x = 0; loop { x += 1; }").unwrap_err();
        assert!(err.contains("Too many operations"), "{err}");
    }

    #[test]
    fn huge_array_is_refused() {
        let err = eval("let a = [1]; loop { a += a; }").unwrap_err();
        assert!(err.to_lowercase().contains("array") && err.contains("too large"), "{err}");
        let err = eval("let s = \"x\"; loop { s += s; }").unwrap_err();
        assert!(err.to_lowercase().contains("string") && err.contains("too large"), "{err}");
    }

    #[test]
    fn deep_recursion_is_refused() {
        let err = eval("fn f(n) { f(n + 1) } f(0)").unwrap_err();
        assert!(
            err.contains("Stack overflow") || err.contains("call levels") || err.contains("nesting"),
            "{err}"
        );
    }

    #[test]
    fn modules_cannot_be_imported() {
        assert!(eval("import \"os\" as os; 1").is_err());
    }

    #[test]
    fn writes_stay_inside_the_output_directory() {
        let dir = std::env::temp_dir().join(format!("crane-sandbox-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let host = Host { out_dir: Some(dir.clone()), on_print: Some(Arc::new(|_| {})), progress: false };
        let table = "write_csv([\"a\"], [[1]], PATH)";
        for bad in ["/tmp/evil.csv", "../evil.csv", "sub/../../evil.csv", ""] {
            let err = eval_str(&table.replace("PATH", &format!("{bad:?}")), &host).unwrap_err();
            assert!(err.contains("cannot write"), "{bad}: {err}");
        }
        assert!(!dir.parent().unwrap().join("evil.csv").exists());
        eval_str(&table.replace("PATH", "\"sub/ok.csv\""), &host).map(|_| ()).unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("sub/ok.csv")).unwrap(), "a\n1\n");
        // without an output directory nothing may be written at all
        let err = eval(&table.replace("PATH", "\"ok.csv\"")).unwrap_err();
        assert!(err.contains("may not write files"), "{err}");
    }

    #[test]
    fn errors_carry_line_and_column() {
        let err = eval("let c = crane();\nlet m = move_to(\"far\", msic());").unwrap_err();
        assert!(err.contains("line 2"), "{err}");
        assert!(err.contains("position"), "{err}");
        assert!(err.contains("move_to's position x"), "{err}");
    }

    #[test]
    fn design_reports_the_table2_row() {
        let m = eval("design(crane(), msic(#{ dtau: 0.24, decel: \"mirrored\" }))").unwrap().cast::<Map>();
        assert_eq!(m["steps"].as_int().unwrap(), 5);
        let a0 = m["amplitudes"].clone().into_array().unwrap()[0].as_float().unwrap();
        assert!((a0 - 0.6544).abs() < 1e-4, "SPEC Table 2: A_1 = 0.6544, got {a0}");
        assert!((m["T"].as_float().unwrap() - 3.19).abs() < 0.01);
    }

    #[test]
    fn simulate_all_runs_every_case() {
        let v = eval(
            "let c = crane(); simulate_all([[c, torb()], #{ crane: c.updated(#{ h: 0.05 }), maneuver: msic(), label: \"deep\" }], #{ t_end: 3 })",
        )
        .unwrap()
        .into_array()
        .unwrap();
        assert_eq!(v.len(), 2);
        let deep = v[1].clone().cast::<ScriptResponse>();
        assert_eq!(deep.label, "deep");
        assert!((deep.response.t.last().unwrap() - 3.0).abs() < 1e-12);
    }
}
