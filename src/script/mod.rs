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
#[cfg(feature = "cli")]
pub mod study;
pub mod values;

#[cfg(feature = "cli")]
mod cli;

pub use command::ScriptCommand;
pub use crane::Crane;
pub use maneuver::ScriptManeuver;
pub use response::{RunOptions, ScriptResponse};

use crate::command::Leg;
use crate::model::Params;
use rhai::{Dynamic, Engine, Scope};
use sandbox::Limits;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;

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
    /// A maneuver script that cannot be read: where it was looked for, and how else to name it.
    #[error(
        "cannot read the maneuver script {path}: {source}; the unit looked for {file} in {dir} (a \
         relative maneuver name is resolved against the unit's resources directory; an absolute \
         path, such as /home/me/pick_place.rhai, is read as given)"
    )]
    ManeuverRead { path: String, file: String, dir: String, source: std::io::Error },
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
    /// The native work the script may do in all (processor time of its simulations, designs,
    /// studies and files; [`sandbox::NATIVE_WORK`] by default, `crane run --budget`).
    pub native_work: std::time::Duration,
}

/// A sandboxed engine with the maneuver subset only: `crane`, the command constructors,
/// `move_to`, `dwell`, `set_level` and rhai's arithmetic. This is all the FMU evaluates:
/// nothing in it plots, writes files, prints to the process's streams or starts threads.
/// `print` and `debug` go to `on_print`.
pub fn maneuver_engine(on_print: PrintFn) -> Engine {
    let mut engine = Engine::new();
    Limits::default().apply(&mut engine);
    engine.build_type::<Crane>().build_type::<ScriptCommand>().build_type::<ScriptManeuver>();
    let p = on_print.clone();
    engine.on_print(move |s| p(s));
    engine.on_debug(move |s, _, _| on_print(s));
    engine
}

/// A sandboxed engine with every binding registered: the maneuver subset, and with the
/// `cli` feature the simulations, the studies, tables, CSV files and plots.
pub fn engine(host: &Host) -> Engine {
    script_engine(host, "script")
}

/// [`engine`] for the script called `name` (the budget's progress line names it).
fn script_engine(host: &Host, #[allow(unused_variables)] name: &str) -> Engine {
    // without a sink of the host's own, print goes to standard output (the command line)
    let on_print: PrintFn = host.on_print.clone().unwrap_or_else(|| Arc::new(|s: &str| println!("{s}")));
    #[allow(unused_mut)] // only the cli feature adds bindings
    let mut engine = maneuver_engine(on_print);
    #[cfg(feature = "cli")]
    cli::register(&mut engine, host, name);
    engine
}

/// Largest script file read: 1 MiB. The paper's longest study script is a few KiB; a
/// maneuver of [`crate::command::MAX_LEGS`] legs written out is under 50 KiB. Reading stops
/// there, so `/dev/zero` or a huge file cannot exhaust the host's memory.
pub const MAX_SCRIPT_BYTES: u64 = 1 << 20;

/// What a file of this type is called in an error.
fn file_kind(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "FIFO";
        } else if t.is_char_device() {
            return "character device";
        } else if t.is_block_device() {
            return "block device";
        } else if t.is_socket() {
            return "socket";
        }
    }
    if t.is_dir() { "directory" } else { "special file" }
}

/// Opens `path` for reading without blocking: opening a FIFO for reading would wait until a
/// writer comes.
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// The text of the script file at `path`: a regular file of at most [`MAX_SCRIPT_BYTES`].
///
/// The type is checked before opening, the file is opened non-blocking and its handle
/// checked again (the path may have been swapped in between), and at most one byte more
/// than the limit is read.
pub fn read_script(path: &Path) -> Result<String, ScriptError> {
    use std::io::Read;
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
    let file = open_nonblocking(path).map_err(io)?;
    check(file.metadata().map_err(io)?.file_type())?;
    let mut bytes = Vec::new();
    file.take(MAX_SCRIPT_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_SCRIPT_BYTES {
        return Err(ScriptError::TooLarge { path: name, limit: MAX_SCRIPT_BYTES });
    }
    String::from_utf8(bytes).map_err(|e| io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))
}

/// Runs the script at `path` and returns its value.
pub fn run_file(path: &Path, host: &Host, scope: &mut Scope) -> Result<Dynamic, ScriptError> {
    let name = path.file_name().map_or_else(|| path.display().to_string(), |f| f.to_string_lossy().into());
    eval_file(&script_engine(host, &name), path, scope)
}

/// Reads the script at `path` and evaluates it with `engine`.
fn eval_file(engine: &Engine, path: &Path, scope: &mut Scope) -> Result<Dynamic, ScriptError> {
    let name = path.display().to_string();
    let source = read_script(path)?;
    engine
        .eval_with_scope::<Dynamic>(scope, &source)
        .map_err(|e| ScriptError::Eval { path: name, message: e.to_string() })
}

/// Evaluates a maneuver script for the plant `p` (in scope as `plant`): its value must be a
/// maneuver (a command alone is one move over `d`). The engine is the maneuver subset
/// ([`maneuver_engine`]); `print` and `debug` go to `on_print`.
pub fn eval_maneuver(path: &Path, p: &Params, on_print: PrintFn) -> Result<Vec<Leg>, ScriptError> {
    let mut scope = Scope::new();
    scope.push_constant("plant", Crane(p.clone()));
    let value = eval_file(&maneuver_engine(on_print), path, &mut scope).map_err(|e| match e {
        ScriptError::Read { path: shown, source } => ScriptError::ManeuverRead {
            path: shown,
            file: path.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned()),
            dir: path.parent().map_or_else(String::new, |d| d.display().to_string()),
            source,
        },
        e => e,
    })?;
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
        eval_str(
            source,
            &Host {
                out_dir: None,
                on_print: Some(Arc::new(|_| {})),
                progress: false,
                native_work: sandbox::NATIVE_WORK,
            },
        )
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
    #[cfg(feature = "cli")]
    use super::*;
    #[cfg(feature = "cli")]
    use rhai::Map;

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
    #[cfg(feature = "cli")]
    fn writes_stay_inside_the_output_directory() {
        let dir = std::env::temp_dir().join(format!("crane-sandbox-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let host = Host {
            out_dir: Some(dir.clone()),
            on_print: Some(Arc::new(|_| {})),
            progress: false,
            native_work: sandbox::NATIVE_WORK,
        };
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
    #[cfg(feature = "cli")]
    fn design_reports_the_table2_row() {
        let m = eval("design(crane(), msic(#{ dtau: 0.24, decel: \"mirrored\" }))").unwrap().cast::<Map>();
        assert_eq!(m["steps"].as_int().unwrap(), 5);
        let a0 = m["amplitudes"].clone().into_array().unwrap()[0].as_float().unwrap();
        assert!((a0 - 0.6544).abs() < 1e-4, "MODEL.md §7 Table 2: A_1 = 0.6544, got {a0}");
        assert!((m["T"].as_float().unwrap() - 3.19).abs() < 0.01);
    }

    #[test]
    #[cfg(feature = "cli")]
    fn the_sine_fit_gives_each_term_in_hz_beside_rad_per_s() {
        let m = eval("design(crane(#{ n: 3 }), sine())").unwrap().cast::<Map>();
        let terms = m["terms"].clone().into_array().unwrap();
        assert!(!terms.is_empty());
        for t in terms {
            let t = t.cast::<Map>();
            let (w, f) = (t["omega"].as_float().unwrap(), t["f_hz"].as_float().unwrap());
            assert!(
                (f - w / std::f64::consts::TAU).abs() <= 1e-12 * w.abs(),
                "f = omega/(2 pi): {f} Hz, {w} rad/s"
            );
        }
    }

    #[test]
    #[cfg(feature = "cli")]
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
