//! The design work bounds (MODEL.md, "Work bounds"; `command::bounds`) and the outputs that are
//! never non-finite with fmi2OK, through the FMI 2.0 C functions in process: each case a
//! setting a seeded random importer found aborting the host (an allocation of 0.5–1 GB), holding
//! a call for more than 5 s, or handing back `T = inf` or `vib_amp = inf` with fmi2OK. Each is
//! refused with fmi2Error and a message naming the setting, or designed fast and finite where
//! that is the physics. Every call runs under a 60 s watchdog (a hang fails; the speed itself is
//! not asserted).

#![allow(non_upper_case_globals)]

mod common;

use common::logged::Logged;
use crane::command::{CommandKind, MAX_MOVE_SECONDS, MAX_TOZV_MODES};
use crane::fmi::c_types::*;
use std::sync::mpsc;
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

/// What an importer sets before initialization.
#[derive(Clone, Default)]
struct Setup {
    reals: Vec<(&'static str, f64)>,
    integers: Vec<(&'static str, i32)>,
}

fn command(kind: CommandKind) -> (&'static str, i32) {
    ("command", kind.entry().value)
}

/// An instance with `setup` applied, in initialization mode.
fn in_initialization(setup: &Setup) -> Logged {
    let f = Logged::try_new("bounds", false).expect("fmi2Instantiate");
    for (n, v) in &setup.reals {
        assert_eq!(f.set_real(n, *v), fmi2OK, "{n} = {v}");
    }
    for (n, v) in &setup.integers {
        assert_eq!(f.set_integer(n, *v), fmi2OK, "{n} = {v}");
    }
    use crane::fmi::abi::*;
    assert_eq!(fmi2SetupExperiment(f.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    f
}

/// fmi2ExitInitializationMode's status and the errors logged.
fn exit_initialization(setup: Setup) -> (fmi2Status, String) {
    within_watchdog("fmi2ExitInitializationMode", move || {
        let f = in_initialization(&setup);
        let status = crane::fmi::abi::fmi2ExitInitializationMode(f.c);
        (status, f.errors().join("\n"))
    })
}

/// fmi2GetReal of the calculated parameter `name` in initialization mode (which designs the
/// command there): the status, the value, the errors logged, and whether the instance then
/// refuses fmi2ExitInitializationMode as the error state must.
fn get_in_initialization(setup: Setup, name: &'static str) -> (fmi2Status, f64, String, fmi2Status) {
    within_watchdog("fmi2GetReal in initialization mode", move || {
        let f = in_initialization(&setup);
        let (status, value) = match f.real(name) {
            Ok(v) => (fmi2OK, v),
            Err(s) => (s, f64::NAN),
        };
        let errors = f.errors().join("\n");
        let after = crane::fmi::abi::fmi2ExitInitializationMode(f.c);
        (status, value, errors, after)
    })
}

fn assert_names(msg: &str, words: &[&str]) {
    for w in words {
        assert!(msg.contains(w), "{w:?} not in {msg}");
    }
}

// ---------------------------------------------------------------- item 1: memory

#[test]
fn robust_with_a_max_1e_9_is_refused_before_it_allocates() {
    // t_a >= min(v_max/a_max, sqrt(d/a_max)) = sqrt(0.6/1e-9) s = 24 495 s: 2.4e6 steps of
    // 0.01 s for 8 plants of 4 values is 0.6 GB of maps alone
    let setup = Setup { reals: vec![("a_max", 1e-9)], integers: vec![command(CommandKind::Robust)] };
    let (status, msg) = exit_initialization(setup);
    assert_eq!(status, fmi2Error, "{msg}");
    let t_a = (0.6f64 / 1e-9).sqrt();
    assert_names(&msg, &["robust", "a_max = 0.000000001", &format!("{:.4e}", t_a), "MiB", "256 MiB bound"]);
    assert_names(&msg, &["dtau_grid", "steps fit"]);
}

#[test]
fn robust_with_g_1e_9_is_refused_before_it_allocates() {
    // the swing period 2π/√(g/L) is about 1.1e5 s: the fastest search tries stages up to two
    // periods, 2e7 steps of 0.01 s
    let setup = Setup { reals: vec![("g", 1e-9)], integers: vec![command(CommandKind::Robust)] };
    let (status, msg) = exit_initialization(setup);
    assert_eq!(status, fmi2Error, "{msg}");
    assert_names(&msg, &["robust", "swing period", "g = 0.000000001", "256 MiB bound", "dtau_grid"]);
}

// ---------------------------------------------------------------- item 2: time

#[test]
fn tozv_with_24_and_30_modes_is_refused_up_front_at_the_getter() {
    for n in [24, 30] {
        for name in ["A[1]", "omega_n[1]"] {
            let setup =
                Setup { integers: vec![command(CommandKind::ToZv), ("n_modes", n)], ..Setup::default() };
            let (status, _, msg, after) = get_in_initialization(setup, name);
            assert_eq!(status, fmi2Error, "n_modes = {n}, {name}: {msg}");
            assert_names(
                &msg,
                &[
                    "tozv",
                    &format!("{} coupled modes", n + 1),
                    &format!("{MAX_TOZV_MODES}-mode bound"),
                    "shaper_modes",
                ],
            );
            // the instance is in the error state
            assert_eq!(after, fmi2Error);
        }
    }
}

#[test]
fn tozv_on_the_most_modes_it_takes_is_designed() {
    // the bound's edge is designed (the paper's Table 1 crane with MAX_TOZV_MODES − 1 slosh modes)
    let setup = Setup {
        integers: vec![command(CommandKind::ToZv), ("n_modes", MAX_TOZV_MODES as i32 - 1)],
        ..Setup::default()
    };
    let (status, t, msg, after) = get_in_initialization(setup, "T");
    assert_eq!((status, after), (fmi2OK, fmi2OK), "{msg}");
    // TO ZV is bang–bang at a_max from rest to v_max and back: at least 2 v_max/a_max + the cruise
    assert!(t.is_finite() && t >= 0.6 / 0.3, "T = {t}");
}

#[test]
fn sine_with_d_at_the_largest_double_is_refused_by_the_move_bound() {
    let setup = Setup { reals: vec![("d", f64::MAX)], integers: vec![command(CommandKind::Sine)] };
    let (status, _, msg, after) = get_in_initialization(setup, "A[1]");
    assert_eq!((status, after), (fmi2Error, fmi2Error), "{msg}");
    // the cruise alone lasts d/v_max = 6e308 s: beyond any double, and beyond the 1e9 s bound
    assert_names(
        &msg,
        &["sine", "d = ", "v_max = 0.3", &format!("{MAX_MOVE_SECONDS:e} s"), "at most d = 3.0000e8 m"],
    );
}

#[test]
fn msic_with_30_modes_and_m_c_17_8_is_designed_fast_and_finite() {
    // the MSIC on 30 modes: 63 steps found in a few points of the scan; the correct physics is
    // a design, the swing frequency √(g_eff/L) finite and positive
    let setup = Setup { reals: vec![("m_c", 17.8)], integers: vec![("n_modes", 30)] };
    let (status, omega, msg, after) = get_in_initialization(setup.clone(), "omega_n[1]");
    assert_eq!((status, after), (fmi2OK, fmi2OK), "{msg}");
    assert!(omega.is_finite() && omega > 0.0, "{omega}");
    let (status, t, msg, _) = get_in_initialization(setup, "T");
    // T = 2 t_a + cruise >= d/v_max
    assert_eq!(status, fmi2OK, "{msg}");
    assert!(t.is_finite() && t >= 0.6 / 0.3, "T = {t}");
}

#[test]
fn tozv_on_a_short_move_with_many_modes_stops_its_speed_scan_at_the_work_bound() {
    // 6 coupled modes on d = 0.05 m: the stage at v_max does not fit, and the scan of lower
    // cruise speeds (up to 90 searches, 19 s before) stops at its bound
    let setup =
        Setup { reals: vec![("d", 0.05)], integers: vec![command(CommandKind::ToZv), ("n_modes", 5)] };
    let (status, msg) = exit_initialization(setup);
    assert_eq!(status, fmi2Error, "{msg}");
    assert_names(
        &msg,
        &["tozv", "d = 0.05 m", "Newton starts", &format!("{:e} bound", crane::command::MAX_TOZV_WORK)],
    );
}

// ---------------------------------------------------------------- item 3: non-finite outputs

#[test]
fn a_move_whose_duration_overflows_is_refused_instead_of_t_inf() {
    // TORB over d = f64::MAX at v_max = 0.3 m/s: T = d/v_max overflows to inf
    let setup = Setup { reals: vec![("d", f64::MAX)], integers: vec![command(CommandKind::Torb)] };
    let (status, msg) = exit_initialization(setup);
    assert_eq!(status, fmi2Error, "{msg}");
    assert_names(&msg, &["torb", "d/v_max", &format!("{MAX_MOVE_SECONDS:e} s")]);
}

#[test]
fn a_cruise_velocity_so_low_that_t_overflows_is_refused_instead_of_t_inf() {
    // v_max = 5e-324 m/s (the smallest double): d/v_max = inf
    let setup = Setup { reals: vec![("v_max", 5e-324)], integers: vec![command(CommandKind::Torb)] };
    let (status, msg) = exit_initialization(setup);
    assert_eq!(status, fmi2Error, "{msg}");
    assert_names(&msg, &["torb", "v_max = 0.000", "d/v_max", "inf s"]);
}

#[test]
fn an_initial_rate_whose_vib_amp_overflows_fails_initialization_instead_of_vib_amp_inf() {
    // θ̇_0 = 1e160 rad/s is finite, but vib_amp = √(θ² + (θ̇/ω_1)²) squares 1e160/ω_1: inf
    let (status, value, msg, after) =
        get_in_initialization(Setup { reals: vec![("theta_dot_0", 1e160)], ..Setup::default() }, "vib_amp");
    assert_eq!((status, after), (fmi2Error, fmi2Error), "vib_amp = {value}: {msg}");
    assert_names(&msg, &["vib_amp would be inf", "the initial state"]);
    let (status, msg) =
        exit_initialization(Setup { reals: vec![("theta_dot_0", 1e160)], ..Setup::default() });
    assert_eq!(status, fmi2Error, "{msg}");
    assert_names(&msg, &["vib_amp would be inf"]);
}

#[test]
fn an_initial_rate_below_the_overflow_is_simulated_with_finite_outputs() {
    // θ̇_0 = 1e-9 rad/s with a communication step of 3.97 s: every output finite, fmi2OK
    let status = within_watchdog("a step", || {
        let f = in_initialization(&Setup { reals: vec![("theta_dot_0", 1e-9)], ..Setup::default() });
        assert_eq!(crane::fmi::abi::fmi2ExitInitializationMode(f.c), fmi2OK);
        let s = f.step(0.0, 3.97);
        for name in ["vib_amp", "T", "x", "v", "theta", "psi"] {
            let v = f.get_real(name);
            assert!(v.is_finite(), "{name} = {v}");
        }
        s
    });
    assert_eq!(status, fmi2OK);
}
