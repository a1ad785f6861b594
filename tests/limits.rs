//! Bounded work: every limit of the core (shaper impulses, the eigen-decomposition and the
//! derived model, the smallest-Δτ scan, integrator steps per call, response sizes,
//! script-built maneuvers, maneuver files) refuses a request beyond it with an error that
//! names the limit, at the library and rhai level and through the C functions in process.
//! Every call runs under a watchdog: a regression shows as a failure, not a hung test.

#![allow(non_upper_case_globals)]

mod common;

use common::logged::Logged;

use crane::command::{
    CommandKind, DesignError, DesignSpec, Limits, MAX_IMPULSES, MAX_LEGS, MAX_SCAN_POINTS, MsicDesigner,
    ShaperKind, plan, plan_detailed, shaper,
};
use crane::fmi::c_types::*;
use crane::model::{Equivalent, Modal, ModalError, ModelKind, Params, Plant};
use crane::registry::EXTERNAL;
use crane::script::{Host, MAX_SCRIPT_BYTES, ScriptError, eval_maneuver, eval_str};
use crane::sim::{Drive, MAX_RESPONSE_VALUES, MAX_STEPS_PER_CALL, SimError, Simulation, Tolerances};
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::{Arc, mpsc};
use std::time::Duration;

/// Runs `f` on its own thread and fails the test if it has not returned within 60 s.
fn within_watchdog<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .stack_size(16 << 20)
        .spawn(move || {
            let _ = tx.send(f());
        })
        .unwrap();
    match rx.recv_timeout(Duration::from_secs(60)) {
        Ok(v) => v,
        Err(e) => panic!("{what} did not return within 60 s ({e}): the work is not bounded"),
    }
}

/// A per-process scratch directory.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crane-limits-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn quiet() -> Host {
    Host {
        out_dir: None,
        on_print: Some(Arc::new(|_| {})),
        progress: false,
        native_work: crane::script::sandbox::NATIVE_WORK,
    }
}

// ---------------------------------------------------------------- the C functions

/// What an importer sets before initialization.
#[derive(Clone, Default)]
struct Setup {
    reals: Vec<(&'static str, f64)>,
    integers: Vec<(&'static str, i32)>,
    maneuver: Option<String>,
}

/// The outcome of an instance's initialization (and, when `step` is given, of one
/// fmi2DoStep after it) with the error messages the logger received, all on a watchdog.
fn through_c(setup: Setup, step: Option<(f64, f64)>) -> (fmi2Status, Option<fmi2Status>, Vec<String>) {
    within_watchdog("the C functions", move || {
        let f = Logged::try_new("limits", false).expect("fmi2Instantiate");
        for (n, v) in &setup.reals {
            assert_eq!(f.set_real(n, *v), fmi2OK, "{n} = {v}");
        }
        for (n, v) in &setup.integers {
            assert_eq!(f.set_integer(n, *v), fmi2OK, "{n} = {v}");
        }
        if let Some(m) = &setup.maneuver {
            assert_eq!(f.set_string("maneuver", m), fmi2OK);
        }
        let init = f.initialize();
        let stepped = step.map(|(t, h)| f.step(t, h));
        (init, stepped, f.errors())
    })
}

/// Initialization fails with fmi2Error and a logged message containing every one of `words`.
fn init_fails_naming(setup: Setup, words: &[&str]) {
    let (init, _, errors) = through_c(setup, None);
    assert_eq!(init, fmi2Error, "{errors:?}");
    let msg = errors.join("\n");
    for w in words {
        assert!(msg.contains(w), "{w:?} not in {msg}");
    }
}

fn script_file(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

// ---------------------------------------------------------------- row 1: shaper impulses

/// Impulses per mode of each shaper (the shaper's definition, MODEL.md §8 / shapers.rs table).
fn per_mode(kind: ShaperKind) -> usize {
    match kind {
        ShaperKind::Zv => 2,
        ShaperKind::Zvd | ShaperKind::Mzv | ShaperKind::Ei => 3,
        ShaperKind::Zvdd | ShaperKind::Ei2 => 4,
    }
}

/// The most modes whose convolution stays within the limit: the largest j with k^j <= limit.
fn most_modes(k: usize) -> usize {
    (0..).take_while(|&j| k.pow(j as u32) <= MAX_IMPULSES).last().unwrap()
}

#[test]
fn row1_shaper_impulses_are_capped_and_the_error_names_the_modes_a_shaper_can_cancel() {
    for (kind, command, n) in [
        (ShaperKind::Zvdd, CommandKind::Shaped(ShaperKind::Zvdd), 12),
        (ShaperKind::Zv, CommandKind::Shaped(ShaperKind::Zv), 16),
        (ShaperKind::Zvd, CommandKind::Shaped(ShaperKind::Zvd), 30),
        (ShaperKind::Mzv, CommandKind::Shaped(ShaperKind::Mzv), 30),
    ] {
        let err = within_watchdog("shaper design", move || {
            let p = Params { n_modes: n, ..Params::default() };
            plan(&p, &DesignSpec { command, ..DesignSpec::default() }, &[]).unwrap_err()
        });
        let max = most_modes(per_mode(kind));
        match &err {
            DesignError::Impulses { modes, limit, max_modes, .. } => {
                assert_eq!((*modes, *limit, *max_modes), (n + 1, MAX_IMPULSES, max), "{err}")
            }
            e => panic!("{kind:?} on {} modes: {e}", n + 1),
        }
        let msg = err.to_string();
        assert!(
            msg.contains(&format!("limit of {MAX_IMPULSES}"))
                && msg.contains(&format!("at most {max} modes"))
        );
    }
}

#[test]
fn row1_a_shaper_on_as_many_modes_as_it_can_cancel_cancels_each_of_them() {
    let detail = within_watchdog("shaper design", || {
        let p = Params { n_modes: 12, ..Params::default() };
        let max = most_modes(per_mode(ShaperKind::Zvdd));
        let spec = DesignSpec {
            command: CommandKind::Shaped(ShaperKind::Zvdd),
            shaper_modes: max,
            ..DesignSpec::default()
        };
        plan_detailed(&p, &spec, &[]).unwrap().detail
    });
    let crane::command::PlanDetail::Shaper { impulses, modes } = detail else { panic!("a shaper") };
    assert_eq!(modes.len(), most_modes(4));
    assert!(impulses.len() <= MAX_IMPULSES);
    // the convolution cancels every mode it was designed for (V = 0, Singer & Seering)
    for m in &modes {
        let single = shaper(ShaperKind::Zvdd, *m, 0.05).unwrap();
        assert!(single.vibration(*m) < 1e-9);
        assert!(impulses.vibration(*m) < 1e-9, "mode {m:?}: V = {}", impulses.vibration(*m));
    }
}

#[test]
fn row1_through_the_c_functions() {
    for (shaper, n) in
        [(ShaperKind::Zvdd, 12), (ShaperKind::Zv, 16), (ShaperKind::Zvd, 30), (ShaperKind::Mzv, 30)]
    {
        let cmd = CommandKind::Shaped(shaper).entry().value;
        let setup = Setup { integers: vec![("command", cmd), ("n_modes", n)], ..Setup::default() };
        init_fails_naming(setup, &["impulses", &format!("limit of {MAX_IMPULSES}"), "shaper_modes"]);
    }
}

// ---------------------------------------------------------------- row 2: derived quantities

/// Inputs each finite and accepted by the input rules whose derived model overflows
/// (1.7e308: the 1.8e308 of the report is beyond f64::MAX, i.e. +inf, refused as an input).
const EXTREME: [(&str, f64); 5] =
    [("W", 5.6e-309), ("H", 1e160), ("a", 1e300), ("g", 1.7e308), ("m_c", 1.7e308)];

fn with(name: &str, v: f64) -> Params {
    let mut p = Params::default();
    match name {
        "W" => p.width = v,
        "H" => p.height = v,
        "a" => p.cable = v,
        "g" => p.g = v,
        "m_c" => p.m_c = v,
        _ => unreachable!(),
    }
    p
}

#[test]
fn row2_parameters_whose_derived_model_overflows_are_refused_naming_the_quantity() {
    for (name, v) in EXTREME {
        let p = with(name, v);
        let err = p.validate().unwrap_err();
        assert!(err.name.ends_with("(derived)"), "{name} = {v}: {err}");
        let msg = err.to_string();
        assert!(msg.contains("too extreme") && msg.contains(&format!("{name} = {v:?}")), "{msg}");
        let design = within_watchdog("design", move || plan(&p, &DesignSpec::default(), &[]).map(|_| ()));
        assert!(matches!(design, Err(DesignError::Param(_))), "{design:?}");
    }
}

#[test]
fn row2_the_eigen_decomposition_refuses_a_non_finite_matrix_instead_of_iterating() {
    for (name, v) in EXTREME {
        let r = within_watchdog("Modal::new", move || {
            Modal::new(&Plant::new(Equivalent::new(&with(name, v)), ModelKind::Linear)).map(|_| ())
        });
        assert!(matches!(r, Err(ModalError::NonFinite { .. })), "{name} = {v}: {r:?}");
    }
    // the physical plant still decomposes: the swing frequency of Table 1's crane lies
    // between the rigid pendulums of the cable alone and of the whole container, √(g/l)
    let p = Params::default();
    let w = Modal::new(&Plant::new(Equivalent::new(&p), ModelKind::Linear)).unwrap().natural_frequencies();
    let (short, long) = (p.cable, p.cable + p.height);
    assert!(w[0] < (p.g / short).sqrt() && w[0] > (p.g / long).sqrt(), "{w:?}");
}

#[test]
fn row2_through_the_c_functions() {
    for (name, v) in EXTREME {
        init_fails_naming(
            Setup { reals: vec![(name, v)], ..Setup::default() },
            &["(derived)", "too extreme"],
        );
    }
}

// ---------------------------------------------------------------- row 3: the Δτ scan

fn table1_limits(p: &Params) -> Limits {
    Limits { distance: p.distance, v_max: p.v_max, a_max: p.a_max, decel: crane::command::Decel::Mirrored }
}

#[test]
fn row3_a_grid_too_fine_for_the_scan_is_refused_naming_the_limit() {
    let err = within_watchdog("the dtau scan", || {
        plan(&Params::default(), &DesignSpec { dtau_grid: 1e-9, ..DesignSpec::default() }, &[]).unwrap_err()
    });
    assert!(matches!(err, DesignError::ScanPoints { limit: MAX_SCAN_POINTS, .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("dtau_grid = 0.000000001") && msg.contains(&format!("limit of {MAX_SCAN_POINTS}")));
}

#[test]
fn row3_a_fine_grid_still_finds_the_first_feasible_step() {
    // MODEL.md §7: on the 0.01 s grid 0.24 s is the smallest feasible Δτ (0.23 s is not); a grid of
    // 1e-4 s (8000 points up to the scan bound, more than the limit) finds its first feasible
    // point in (0.23, 0.24] within the limit, and the point before it is infeasible.
    let grid = 1e-4;
    let (stage, before) = within_watchdog("the dtau scan", move || {
        let p = Params::default();
        let design = Plant::new(Equivalent::new(&p), ModelKind::Linear);
        let d = MsicDesigner::new(&design).unwrap();
        let limits = table1_limits(&p);
        assert!(d.scan_bound(&limits) / grid > MAX_SCAN_POINTS as f64);
        let stage = d.smallest_feasible(grid, d.scan_bound(&limits), &limits).unwrap();
        let before = d.design_feasible(stage.dtau - grid, &limits).is_err();
        (stage, before)
    });
    assert!(stage.dtau > 0.23 && stage.dtau <= 0.24 + 1e-12, "{}", stage.dtau);
    assert!(before, "the grid point before {} s is feasible too", stage.dtau);
    assert!(((stage.dtau / grid).round() * grid - stage.dtau).abs() < 1e-12);
}

#[test]
fn row3_through_the_c_functions() {
    init_fails_naming(
        Setup { reals: vec![("dtau_grid", 1e-9)], ..Setup::default() },
        &["dtau_grid", &format!("limit of {MAX_SCAN_POINTS} grid points")],
    );
}

// ---------------------------------------------------------------- row 5: integrator steps

#[test]
fn row5_one_call_over_an_enormous_interval_stops_at_the_step_limit() {
    let (err, t) = within_watchdog("advance_to", || {
        let p = Params::default();
        let plant = Plant::new(Equivalent::new(&p), ModelKind::Nonlinear);
        let drive = Drive::Hold { accel: 0.1, since: 0.0, x: 0.0, v: 0.0 };
        let mut sim = Simulation::new(plant, drive, &[0.0; 4], Tolerances::default()).unwrap();
        let err = sim.advance_to(1e300).unwrap_err();
        (err, sim.time())
    });
    match err {
        SimError::StepLimit { limit, to, reached, .. } => {
            assert_eq!((limit, to), (MAX_STEPS_PER_CALL, 1e300));
            assert!(reached > 0.0 && reached == t && reached < 1e300);
        }
        e => panic!("{e}"),
    }
}

#[test]
fn row5_fmi2_do_step_over_1e300_s_without_stop_time_is_an_error() {
    // a held jib acceleration keeps the pendulum swinging: every step costs work, and one
    // step of 1e300 s must end at the step limit
    let setup = Setup {
        integers: vec![("command", EXTERNAL.1)],
        reals: vec![("u_acc_ext", 0.1)],
        ..Setup::default()
    };
    let (init, step, errors) = through_c(setup, Some((0.0, 1e300)));
    assert_eq!(init, fmi2OK, "{errors:?}");
    assert_eq!(step, Some(fmi2Error), "{errors:?}");
    let msg = errors.join("\n");
    // refused up front by the boundary's longest step, or by the integrator's step limit
    assert!(msg.contains("limit") || msg.contains("a step is at most 1000 s"), "{msg}");
    // after a designed command the damped plant comes to rest exactly (its state underflows
    // to 0 and the step length is free to grow): the step may reach 1e300 s, a correct
    // result, or stop at a limit; either way it returns
    let (init, step, errors) = through_c(Setup::default(), Some((0.0, 1e300)));
    assert_eq!(init, fmi2OK, "{errors:?}");
    match step {
        Some(s) if s == fmi2OK => assert!(errors.is_empty()),
        Some(s) if s == fmi2Error => {
            let msg = errors.join("\n");
            assert!(msg.contains("limit") || msg.contains("a step is at most 1000 s"), "{msg}")
        }
        s => panic!("{s:?}: {errors:?}"),
    }
}

// ---------------------------------------------------------------- row 6: response sizes

const HUGE_RESPONSE: &str = "simulate(crane(), msic(), #{ t_end: 1e9, dt_out: 1e-3 })";

#[test]
fn row6_a_response_too_large_is_refused_before_allocating() {
    let err = within_watchdog("simulate", || eval_str(HUGE_RESPONSE, &quiet()).unwrap_err());
    assert!(
        err.contains(&format!("limit of {MAX_RESPONSE_VALUES} values")) && err.contains("dt_out"),
        "{err}"
    );
    // the same at the limit's edge: 5 values per sample (n = 1), as many samples as fit is fine,
    // one more is not
    let max = MAX_RESPONSE_VALUES / 5;
    let dt = 1e-3;
    let ok_t_end = (max - 1) as f64 * dt;
    let r = within_watchdog("sample", move || {
        let p = Params::default();
        let plant = Plant::new(Equivalent::new(&p), ModelKind::Linear);
        let drive = Drive::Hold { accel: 0.0, since: 0.0, x: 0.0, v: 0.0 };
        let mut sim = Simulation::new(plant, drive, &[0.0; 4], Tolerances::default()).unwrap();
        let over = sim.clone().sample(ok_t_end + dt, dt).map(|_| ());
        // at rest with no input the response is exactly zero: few steps, many samples
        let under = sim.sample(ok_t_end, dt).map(|r| r.len());
        (over, under)
    });
    assert!(matches!(r.0, Err(SimError::Samples { .. })), "{:?}", r.0);
    assert_eq!(r.1, Ok(max));
}

#[test]
fn row6_through_the_c_functions() {
    let dir = scratch("row6");
    let path = script_file(&dir, "huge.rhai", &format!("{HUGE_RESPONSE};\nmove_to(0.6, msic())"));
    // the unit's engine is the maneuver subset: a script cannot ask it for a response at all
    init_fails_naming(Setup { maneuver: Some(path), ..Setup::default() }, &["Function not found: simulate"]);
}

// ---------------------------------------------------------------- row 7: script-built maneuvers

#[test]
fn row7_a_maneuver_of_100000_legs_is_refused_naming_the_leg_limit() {
    for build in [
        "let m = maneuver(); for i in 0..100000 { m = m + dwell(0.001); } m",
        "let m = maneuver(); for i in 0..100000 { m += dwell(0.001); } m",
        "let m = maneuver(); for i in 0..100000 { m.dwell(0.001); } m",
    ] {
        let err = within_watchdog("building legs", move || eval_str(build, &quiet()).unwrap_err());
        assert!(err.contains(&format!("at most {MAX_LEGS} legs")), "{build}: {err}");
    }
}

#[test]
fn row7_a_maneuver_of_the_most_legs_allowed_is_built_and_planned() {
    // MAX_LEGS dwells of 1 ms: the maneuver lasts exactly their sum
    let src = format!("let m = maneuver(); for i in 0..{MAX_LEGS} {{ m = m + dwell(0.001); }} m");
    let legs = within_watchdog("building legs", move || {
        eval_str(&src, &quiet()).unwrap().cast::<crane::script::ScriptManeuver>().legs()
    });
    assert_eq!(legs.len(), MAX_LEGS);
    let s = crane::command::plan_legs(&Params::default(), &legs, 0.0, &[0.0; 4]).unwrap();
    assert!((s.duration() - MAX_LEGS as f64 * 0.001).abs() < 1e-9, "{}", s.duration());
    let mut more = legs.clone();
    more.push(legs[0].clone());
    let err = crane::command::plan_legs(&Params::default(), &more, 0.0, &[0.0; 4]).unwrap_err();
    assert!(err.to_string().contains(&format!("at most {MAX_LEGS} legs")), "{err}");
}

#[test]
fn row7_the_engine_limits_are_set() {
    // an endless loop, an array and a string doubled without end, and endless recursion all
    // end with the engine's error instead of exhausting time, memory or the stack
    for (src, words) in [
        ("let x = 0; loop { x += 1; }", &["Too many operations"][..]),
        ("let a = [1]; loop { a += a; }", &["rray", "too large"][..]),
        ("let s = \"x\"; loop { s += s; }", &["tring", "too large"][..]),
    ] {
        let err = within_watchdog("a script", move || eval_str(src, &quiet()).unwrap_err());
        assert!(words.iter().all(|w| err.contains(w)), "{src}: {err}");
    }
    let err = within_watchdog("a script", || eval_str("fn f(n) { f(n + 1) } f(0)", &quiet()).unwrap_err());
    assert!(
        err.contains("Stack overflow") || err.contains("call levels") || err.contains("nesting"),
        "{err}"
    );
}

#[test]
fn row7_through_the_c_functions() {
    let dir = scratch("row7");
    let path = script_file(
        &dir,
        "legs.rhai",
        "let m = move_to(0.6, msic()); for i in 0..100000 { m = m + dwell(0.001); } m",
    );
    init_fails_naming(
        Setup { maneuver: Some(path), ..Setup::default() },
        &[&format!("at most {MAX_LEGS} legs")],
    );
}

// ---------------------------------------------------------------- row 8: maneuver files

fn fifo(dir: &Path) -> PathBuf {
    let path = dir.join("fifo");
    let _ = std::fs::remove_file(&path);
    let c = CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: `c` is a NUL-terminated CString of the path, alive across the call; mkfifo only reads it.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    path
}

#[test]
fn row8_devices_fifos_and_large_files_are_not_read() {
    let dir = scratch("row8");
    let big = dir.join("big.rhai");
    // a valid script (a comment and a move) larger than the limit
    let text = format!("// {}\nmove_to(0.6, msic())\n", "x".repeat(MAX_SCRIPT_BYTES as usize));
    std::fs::write(&big, text).unwrap();
    let ok = script_file(&dir, "ok.rhai", "move_to(0.6, msic())");
    let cases: Vec<(PathBuf, &str)> = vec![
        (PathBuf::from("/dev/zero"), "character device"),
        (fifo(&dir), "FIFO"),
        (dir.clone(), "directory"),
        (big, "limit of 1048576 bytes"),
    ];
    for (path, word) in cases {
        let p = path.clone();
        let r = within_watchdog("reading a script", move || {
            eval_maneuver(&p, &Params::default(), std::sync::Arc::new(|_: &str| {})).map(|_| ())
        });
        let err = r.unwrap_err();
        assert!(matches!(err, ScriptError::NotAFile { .. } | ScriptError::TooLarge { .. }), "{err}");
        assert!(err.to_string().contains(word), "{}: {err}", path.display());
    }
    // /dev/stdin is whatever the test runner gave: a terminal, /dev/null, a pipe or a file;
    // none is a maneuver, and none blocks
    let r = within_watchdog("reading /dev/stdin", || {
        eval_maneuver(Path::new("/dev/stdin"), &Params::default(), std::sync::Arc::new(|_: &str| {}))
            .map(|_| ())
    });
    assert!(r.is_err());
    // a regular file within the limit is read
    let legs = eval_maneuver(Path::new(&ok), &Params::default(), std::sync::Arc::new(|_: &str| {})).unwrap();
    assert_eq!(legs.len(), 1);
}

#[test]
fn row8_through_the_c_functions() {
    let dir = scratch("row8c");
    for (path, word) in
        [("/dev/zero".to_string(), "character device"), (fifo(&dir).display().to_string(), "FIFO")]
    {
        init_fails_naming(Setup { maneuver: Some(path), ..Setup::default() }, &[word, "not a regular file"]);
    }
}
