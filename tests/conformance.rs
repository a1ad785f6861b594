//! Tests of the unit through its C functions, as an importer calls them:
//! the state machine's rejections, the messages that reach the logger,
//! parameters, FMU states (bit for bit) and independent instances.

#![allow(non_upper_case_globals)]

mod common;

use common::logged::{Log, Logged, callbacks, vr};
use crane::command::{CommandKind, Decel, DesignSpec, ShaperKind, plan};
use crane::fmi::abi::*;
use crane::fmi::c_types::*;
use crane::fmi::description::guid;
use crane::model::Params;
use std::ffi::{CStr, CString};

/// Every Real output and calculated value, by value reference.
fn outputs(f: &Logged) -> Vec<f64> {
    let vrs: Vec<u32> = (vr("x")..=vr("omega_n[31]")).filter(|&r| r != vr("steps")).collect();
    let mut out = vec![0.0; vrs.len()];
    // SAFETY: `vrs` and `out` are vectors of the same length `vrs.len()`, alive across the call; `f.c` is
    // the live instance `f` owns.
    let s = unsafe { fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
    assert_eq!(s, fmi2OK, "{}", f.last_error());
    out
}

/// Steps `k0..k1` of 1 ms from the start, recording the outputs after each.
fn run(f: &Logged, k0: usize, k1: usize) -> Vec<Vec<u64>> {
    (k0..k1)
        .map(|k| {
            assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK, "{}", f.last_error());
            outputs(f).iter().map(|x| x.to_bits()).collect()
        })
        .collect()
}

#[test]
fn version_and_platform() {
    // SAFETY: fmi2GetVersion returns a pointer to the unit's static NUL-terminated "2.0" (a C string
    // literal), valid for the whole program.
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }, c"2.0");
    // SAFETY: fmi2GetTypesPlatform returns a pointer to the unit's static NUL-terminated "default", valid
    // for the whole program.
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) }, c"default");
}

#[test]
fn instantiate_refuses_another_guid_and_an_unknown_type() {
    let log = Log::default();
    let cb = callbacks(&log);
    let wrong = c"{00000000-0000-0000-0000-000000000000}";
    // SAFETY: every string is a NUL-terminated C string literal and `cb` a local callback struct whose
    // `log` outlives the call; the resource location may be NULL; the unit returns NULL for the wrong GUID,
    // so no instance keeps `cb`.
    let c = unsafe {
        fmi2Instantiate(c"x".as_ptr(), fmi2CoSimulation, wrong.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(c.is_null());
    let guid = CString::new(guid()).unwrap();
    // SAFETY: every string is a NUL-terminated C string (`guid` a live CString) and `cb` a local callback
    // struct; the unit refuses fmuType 2 and returns NULL, so no instance keeps `cb`.
    let c = unsafe { fmi2Instantiate(c"x".as_ptr(), 2, guid.as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert!(c.is_null());
    let msgs: Vec<String> = log.lock().unwrap().last.iter().map(|m| m.2.clone()).collect();
    assert!(msgs[0].contains("does not match this binary's"), "{msgs:?}");
    assert!(msgs[1].contains("fmuType = 2 is not allowed"), "{msgs:?}");
    assert!(log.lock().unwrap().last.iter().all(|m| m.0 == fmi2Error && m.1 == "logStatusError"));
    // SAFETY: every string is a NUL-terminated C string (`guid` a live CString) and the resource location
    // NULL; `cb` and its `log` are locals that outlive the instance, which this test frees before they
    // drop.
    let c = unsafe {
        fmi2Instantiate(c"x".as_ptr(), fmi2ModelExchange, guid.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(!c.is_null(), "the unit offers Model Exchange");
    fmi2FreeInstance(c);
}

/// A resource location that is not UTF-8 names no path this unit can open: refused, never
/// taken as "no resources" (NULL is that).
#[test]
fn instantiate_refuses_a_resource_location_that_is_not_utf8() {
    let log = Log::default();
    let cb = callbacks(&log);
    let guid = CString::new(guid()).unwrap();
    let bad = c"file:///tmp/\xff\xfe/resources";
    let c =
        // SAFETY: `bad` is a NUL-terminated C string literal (its bytes are not UTF-8, which is the point)
        // and `guid` a live CString; the unit refuses it and returns NULL, so no instance keeps `cb`.
        unsafe { fmi2Instantiate(c"x".as_ptr(), fmi2CoSimulation, guid.as_ptr(), bad.as_ptr(), &cb, 0, 0) };
    assert!(c.is_null());
    let msgs: Vec<String> = log.lock().unwrap().last.iter().map(|m| m.2.clone()).collect();
    assert!(msgs.last().is_some_and(|m| m.contains("fmuResourceLocation is not UTF-8")), "{msgs:?}");
    // SAFETY: every string is a NUL-terminated C string (`guid` a live CString) and the resource location
    // NULL; `cb` and its `log` are locals that outlive the instance, which this test frees before they
    // drop.
    let c = unsafe {
        fmi2Instantiate(c"x".as_ptr(), fmi2CoSimulation, guid.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(!c.is_null(), "NULL: no resources");
    fmi2FreeInstance(c);
}

#[test]
fn a_null_instance_is_an_error_not_a_crash() {
    let null = std::ptr::null_mut();
    assert_eq!(fmi2DoStep(null, 0.0, 1e-3, 1), fmi2Error);
    assert_eq!(fmi2ExitInitializationMode(null), fmi2Error);
    fmi2FreeInstance(null);
}

#[test]
fn do_step_before_initialization_is_refused_until_reset() {
    let f = Logged::logging(false);
    assert_eq!(f.step(0.0, 1e-3), fmi2Error);
    let e = f.last_error();
    assert!(
        e.contains("fmi2DoStep is not allowed in the instantiated state: it is allowed in step mode"),
        "{e}"
    );
    // The error state lets only a few calls through.
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2Error);
    assert!(f.last_error().contains("not allowed in the error state"));
    assert_eq!(fmi2Reset(f.c), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
}

#[test]
fn calls_out_of_order_are_refused() {
    let f = Logged::logging(false);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2Error);
    assert!(f.last_error().contains("allowed in initialization mode"));
    fmi2Reset(f.c);
    let mut x = 0.0;
    // SAFETY: one reference (a temporary alive for the whole statement) and one writable f64 `x`, for `nvr`
    // = 1; `f.c` is the live instance `f` owns.
    assert_eq!(unsafe { fmi2GetReal(f.c, &vr("x"), 1, &mut x) }, fmi2Error, "no get before init");
    fmi2Reset(f.c);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
    fmi2Reset(f.c);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(fmi2CancelStep(f.c), fmi2Error);
    assert!(f.last_error().contains("no state of this FMU"));
    fmi2Reset(f.c);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(fmi2Terminate(f.c), fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2Error);
    // the final values stay readable after the error
    assert_eq!(f.get_real("x"), 0.0);
}

#[test]
fn terminate_keeps_the_values_readable() {
    let f = Logged::logging(false);
    assert_eq!(f.initialize(), fmi2OK);
    run(&f, 0, 100);
    let before = outputs(&f);
    assert_eq!(fmi2Terminate(f.c), fmi2OK);
    assert_eq!(outputs(&f), before);
}

#[test]
fn model_exchange_functions_refuse_a_co_simulation_instance() {
    let f = Logged::logging(false);
    let mut nominals = [0.0; 65];
    // SAFETY: `nominals` has the 65 writable values passed as `nx`; `f.c` is the live instance `f` owns.
    assert_eq!(unsafe { fmi2GetNominalsOfContinuousStates(f.c, nominals.as_mut_ptr(), 65) }, fmi2Error);
    assert!(f.last_error().contains("created for Co-Simulation"), "{}", f.last_error());
    fmi2Reset(f.c);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(fmi2SetTime(f.c, 1.0), fmi2Error);
    assert!(
        f.last_error().contains("fmi2SetTime is not allowed in step mode: it is allowed in event mode"),
        "{}",
        f.last_error()
    );
    fmi2Reset(f.c);
    let r = 0.0;
    let mut out = 0.0;
    let v = vr("x");
    assert_eq!(fmi2GetDirectionalDerivative(f.c, &v, 1, &v, 1, &r, &mut out), fmi2Error);
    assert!(f.last_error().contains("providesDirectionalDerivative"));
}

#[test]
fn fixed_parameters_and_outputs_cannot_be_set_in_step_mode() {
    let f = Logged::logging(false);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.set_real("h", 0.05), fmi2Error);
    assert!(f.last_error().contains("h cannot be set after initialization"), "{}", f.last_error());
    fmi2Reset(f.c);
    assert_eq!(f.set_real("x", 1.0), fmi2Error);
    assert!(f.last_error().contains("it is an output"), "{}", f.last_error());
    fmi2Reset(f.c);
    assert_eq!(f.set_real("T", 1.0), fmi2Error);
    assert!(f.last_error().contains("calculated parameter"), "{}", f.last_error());
}

#[test]
fn wrong_types_and_unknown_references_are_named() {
    let f = Logged::logging(false);
    let bad = 100_000;
    // SAFETY: `bad` is one reference and the literal 1.0 one value, for `nvr` = 1; `f.c` is the live
    // instance `f` owns.
    assert_eq!(unsafe { fmi2SetReal(f.c, &bad, 1, &1.0) }, fmi2Error);
    assert!(f.last_error().contains("value reference 100000 does not exist"));
    fmi2Reset(f.c);
    assert_eq!(f.set_real("n_modes", 3.0), fmi2Error);
    assert!(f.last_error().contains("n_modes, an Integer, not a Real"), "{}", f.last_error());
    fmi2Reset(f.c);
    // SAFETY: `value` is NULL on purpose with `nvr` = 1: the unit refuses a NULL array before it reads one;
    // the reference is a temporary alive for the statement.
    assert_eq!(unsafe { fmi2SetString(f.c, &vr("W"), 1, std::ptr::null()) }, fmi2Error);
    fmi2Reset(f.c);
    // SAFETY: both arrays are NULL on purpose with `nvr` = 1: the unit refuses a NULL array before it reads
    // one.
    assert_eq!(unsafe { fmi2SetReal(f.c, std::ptr::null(), 1, std::ptr::null()) }, fmi2Error);
    assert!(f.last_error().contains("argument vr is NULL"));
    fmi2Reset(f.c);
    // SAFETY: both arrays are NULL with `nvr` = 0, which FMI allows: the unit reads nothing.
    assert_eq!(unsafe { fmi2SetReal(f.c, std::ptr::null(), 0, std::ptr::null()) }, fmi2OK);
}

fn init_error(setup: impl Fn(&Logged)) -> String {
    let f = Logged::logging(false);
    setup(&f);
    assert_eq!(f.initialize(), fmi2Error);
    let e = f.last_error();
    assert!(e.starts_with("fmi2ExitInitializationMode: "), "{e}");
    e
}

#[test]
fn bad_parameters_fail_initialization_with_name_value_and_limit() {
    let e = init_error(|f| assert_eq!(f.set_real("h", 0.6), fmi2OK));
    assert!(e.contains("h = 0.6") && e.contains("H = 0.5"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_real("zeta", -0.1), fmi2OK));
    assert!(e.contains("zeta = -0.1") && e.contains("0 <= zeta < 1"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_integer("n_modes", 31), fmi2OK));
    assert!(e.contains("n_modes = 31") && e.contains("1 to 30"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_integer("n_modes", 0), fmi2OK));
    assert!(e.contains("n_modes = 0"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_integer("command", 17), fmi2OK));
    assert!(e.contains("command = 17") && e.contains("13 (robust)") && e.contains("16 (auto)"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_integer("robust_samples", 0), fmi2OK));
    assert!(e.contains("robust_samples = 0") && e.contains("1 to 25"), "{e}");
    let e = init_error(|f| {
        assert_eq!(f.set_integer("command", 13), fmi2OK);
        assert_eq!(f.set_real("t_a_target", 0.2), fmi2OK);
    });
    assert!(e.contains("t_a_target = 0.2") && e.contains("too short"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_integer("shaper_modes", 32), fmi2OK));
    assert!(e.contains("shaper_modes = 32"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_real("rtol", 0.0), fmi2OK));
    assert!(e.contains("rtol = 0"), "{e}");
    let e = init_error(|f| assert_eq!(f.set_real("dtau", 0.05), fmi2OK));
    assert!(e.contains("dtau = 0.05 s") && e.contains("smallest feasible dtau is 0.24 s"), "{e}");
    // TO ZV's bang–bang stage within [0, v_f] cannot make a 1 cm move (TORB can: triangular)
    let e = init_error(|f| {
        assert_eq!(f.set_integer("command", 6), fmi2OK);
        assert_eq!(f.set_real("d", 0.01), fmi2OK);
    });
    assert!(e.contains("cannot make a move of d = 0.01 m") && e.contains("shortest move"), "{e}");
}

#[test]
fn the_table_2_row_through_the_c_functions_is_the_library_s_design() {
    let f = Logged::logging(false);
    assert_eq!(f.set_real("dtau", 0.24), fmi2OK);
    assert_eq!(f.set_integer("decel", 2), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    let spec = DesignSpec { dtau: 0.24, decel: Decel::Mirrored, ..DesignSpec::default() };
    let p = plan(&Params::default(), &spec, &[0.0; 4]).unwrap();
    assert_eq!(f.get_integer("steps"), 5);
    for (k, a) in p.amplitudes.iter().enumerate() {
        assert_eq!(f.get_real(&format!("A[{}]", k + 1)), *a);
    }
    assert_eq!(f.get_real("A[6]"), 0.0);
    assert_eq!(f.get_real("T"), p.command.duration());
    assert!((f.get_real("T") - 3.19).abs() < 0.01);
    assert_eq!(f.get_real("dtau_used"), 0.24);
    assert!((f.get_real("A[1]") - 0.6544).abs() < 1e-4);
    assert!(f.get_real("omega_n[1]") > 0.0 && f.get_real("omega_n[3]") == 0.0);
    run(&f, 0, 6000);
    assert!((f.get_real("x") - 0.6).abs() < 1e-12, "x = {}", f.get_real("x"));
    assert!(f.get_real("v").abs() < 1e-12);
    assert!((f.get_real("psi") - 3.53).abs() < 0.05 * 3.53, "psi = {}", f.get_real("psi"));
}

#[test]
fn a_shaped_command_has_no_steps_and_is_the_library_s_design() {
    let f = Logged::logging(false);
    assert_eq!(f.set_integer("command", 7), fmi2OK);
    assert_eq!(f.set_integer("shaper_modes", 1), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK, "{}", f.last_error());
    let spec =
        DesignSpec { command: CommandKind::Shaped(ShaperKind::Zv), shaper_modes: 1, ..DesignSpec::default() };
    let p = plan(&Params::default(), &spec, &[0.0; 4]).unwrap();
    assert_eq!(f.get_real("T"), p.command.duration());
    assert_eq!((f.get_integer("steps"), f.get_real("dtau_used"), f.get_real("A[1]")), (0, 0.0, 0.0));
    run(&f, 0, (p.command.duration() * 1e3).ceil() as usize + 10);
    assert!((f.get_real("x") - Params::default().distance).abs() < 1e-12, "x = {}", f.get_real("x"));
    assert!(f.get_real("v").abs() < 1e-12);
}

#[test]
fn calculated_values_can_be_read_in_initialization_mode() {
    let f = Logged::logging(false);
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    assert!((f.get_real("dtau_used") - 0.24).abs() < 1e-12);
    assert_eq!(f.get_real("x"), 0.0);
    // changing a parameter afterwards designs again
    assert_eq!(f.set_real("dtau", 0.30), fmi2OK);
    assert!((f.get_real("A[1]") - 0.2656).abs() < 1e-4);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
    assert_eq!(f.get_real("dtau_used"), 0.30);
}

#[test]
fn the_communication_point_must_be_the_instance_time() {
    let f = Logged::logging(false);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    assert_eq!(f.step(0.002, 1e-3), fmi2Error);
    let e = f.last_error();
    assert!(e.contains("communication point 0.002 s is not the instance's time 0.001 s"), "{e}");
    fmi2Reset(f.c);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.step(0.0, 0.0), fmi2Error);
    assert!(f.last_error().contains("communicationStepSize = 0"));
}

#[test]
fn no_step_past_the_stop_time() {
    let f = Logged::logging(false);
    assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 0.5), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
    assert_eq!(f.step(0.0, 0.5), fmi2OK);
    assert_eq!(f.step(0.5, 0.1), fmi2Error);
    assert!(f.last_error().contains("past the stop time 0.5 s"));
}

#[test]
fn variable_step_sizes_and_a_late_start_time() {
    let a = Logged::logging(false);
    assert_eq!(fmi2SetupExperiment(a.c, 0, 0.0, 10.0, 0, 0.0), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(a.c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(a.c), fmi2OK);
    let b = Logged::logging(false);
    assert_eq!(b.initialize(), fmi2OK);
    // a 0.7 s step from t0 = 10 s: the same state as a 0.7 s step from 0 (up to the rounding
    // of 10.7 - 10), the command starting at t0
    assert_eq!(a.step(10.0, 0.7), fmi2OK);
    assert_eq!(b.step(0.0, 0.7), fmi2OK);
    for (x, y) in outputs(&a).iter().zip(outputs(&b)) {
        assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{x} {y}");
    }
    assert_eq!(a.step(10.7, 1e-4), fmi2OK);
    let mut t_end = 0.0;
    // SAFETY: `t_end` is a writable local f64; `a.c` is the live instance `a` owns.
    assert_eq!(unsafe { fmi2GetRealStatus(a.c, fmi2LastSuccessfulTime, &mut t_end) }, fmi2OK);
    assert_eq!(t_end, 10.7 + 1e-4);
}

#[test]
fn fmu_state_restored_steps_again_bit_for_bit() {
    let f = Logged::logging(false);
    assert_eq!(f.set_integer("n_modes", 3), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    run(&f, 0, 1100);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: `state` is a writable local fmi2FMUstate holding NULL, so the unit makes a new state; `f.c`
    // is the live instance `f` owns.
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, fmi2OK);
    let first = run(&f, 1100, 1600);
    assert_eq!(fmi2SetFMUstate(f.c, state), fmi2OK);
    let again = run(&f, 1100, 1600);
    assert_eq!(first, again);
    // SAFETY: `state` holds the state fmi2GetFMUstate made for `f.c` above, freed only here.
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, fmi2OK);
    assert!(state.is_null());
    // a freed state is refused, not dereferenced
    let stale = 0x1234 as fmi2FMUstate;
    assert_eq!(fmi2SetFMUstate(f.c, stale), fmi2Error);
    assert!(f.last_error().contains("not created by this instance"));
}

/// The linear model's exact steps depend on the step lengths met before (a length met again
/// is stepped by cached maps, which agree with the first step's way to rounding only): a state
/// saved at the start and restored after a run repeats the run bit for bit.
#[test]
fn linear_model_state_saved_at_the_start_repeats_the_run_bit_for_bit() {
    let f = Logged::logging(false);
    assert_eq!(f.set_integer("model", 2), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: `state` is a writable local fmi2FMUstate holding NULL, so the unit makes a new state; `f.c`
    // is the live instance `f` owns.
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, fmi2OK);
    let first = run(&f, 0, 3000);
    assert_eq!(fmi2SetFMUstate(f.c, state), fmi2OK);
    assert_eq!(run(&f, 0, 3000), first);
    // SAFETY: `state` holds the state fmi2GetFMUstate made for `f.c` above, freed only here.
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, fmi2OK);
}

#[test]
fn serialized_state_restores_into_a_fresh_instance_bit_for_bit() {
    let a = Logged::logging(false);
    assert_eq!(a.set_real("h", 0.05), fmi2OK);
    assert_eq!(a.set_integer("decel", 2), fmi2OK);
    assert_eq!(a.initialize(), fmi2OK);
    run(&a, 0, 700);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: `state` is a writable local fmi2FMUstate holding NULL, so the unit makes a new state; `a.c`
    // is the live instance `a` owns.
    assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut state) }, fmi2OK);
    let mut size = 0;
    // SAFETY: `size` is a writable local usize and `state` the state `a` just handed out.
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(a.c, state, &mut size) }, fmi2OK);
    let mut bytes = vec![0 as fmi2Byte; size];
    // SAFETY: `bytes` has `size` bytes, so a buffer declared one byte shorter is within it; the unit
    // refuses it before writing.
    assert_eq!(unsafe { fmi2SerializeFMUstate(a.c, state, bytes.as_mut_ptr(), size - 1) }, fmi2Error);
    fmi2Reset(a.c);
    // SAFETY: `bytes` has exactly `size` bytes, the size fmi2SerializedFMUstateSize gave for `state`.
    assert_eq!(unsafe { fmi2SerializeFMUstate(a.c, state, bytes.as_mut_ptr(), size) }, fmi2OK);
    assert_eq!(fmi2SetFMUstate(a.c, state), fmi2OK);
    let expected = run(&a, 700, 1500);

    let b = Logged::logging(false); // default parameters, never initialized
    let mut restored: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: `bytes` holds `size` readable bytes and `restored` is a writable local fmi2FMUstate; `b.c` is
    // the live instance `b` owns.
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), size, &mut restored) }, fmi2OK);
    assert_eq!(fmi2SetFMUstate(b.c, restored), fmi2OK);
    assert_eq!(b.get_real("h"), 0.05);
    assert_eq!(run(&b, 700, 1500), expected);

    let garbage = b"{\"not\": \"a state\"}";
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let st =
        // SAFETY: `garbage` is a byte string literal of `garbage.len()` bytes and `s` a writable local
        // fmi2FMUstate.
        unsafe { fmi2DeSerializeFMUstate(b.c, garbage.as_ptr() as *const fmi2Byte, garbage.len(), &mut s) };
    assert_eq!(st, fmi2Error);
    assert!(b.last_error().contains("cannot be read"), "{}", b.last_error());
}

#[test]
fn two_instances_stepped_alternately_match_each_alone() {
    let make = |h: f64| {
        let f = Logged::logging(false);
        assert_eq!(f.set_real("h", h), fmi2OK);
        assert_eq!(f.initialize(), fmi2OK);
        f
    };
    let (a, b) = (make(0.025), make(0.05));
    let mut ra = Vec::new();
    let mut rb = Vec::new();
    for k in 0..1500 {
        ra.extend(run(&a, k, k + 1));
        rb.extend(run(&b, k, k + 1));
    }
    assert_eq!(ra, run(&make(0.025), 0, 1500));
    assert_eq!(rb, run(&make(0.05), 0, 1500));
    assert_ne!(ra, rb);
}

#[test]
fn external_command_follows_the_input_held_over_each_step() {
    let f = Logged::logging(false);
    assert_eq!(f.set_integer("command", 3), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.get_real("T"), 0.0);
    assert_eq!(f.get_integer("steps"), 0);
    assert_eq!(f.set_real("u_acc_ext", 0.5), fmi2OK);
    assert_eq!(f.get_real("u_acc"), 0.5);
    for k in 0..1000 {
        assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    assert!((f.get_real("v") - 0.5).abs() < 1e-12);
    assert!((f.get_real("x") - 0.25).abs() < 1e-12);
    assert!(f.get_real("theta") < 0.0 || f.get_real("theta") > 0.0);
    assert!(f.get_real("psi") > 0.0);
    assert_eq!(f.set_real("u_acc_ext", f64::NAN), fmi2Error);
    // the message names the input as an input, not as a parameter
    let err = f.last_error();
    assert!(err.contains("input u_acc_ext = NaN") && !err.contains("parameter"), "{err}");
}

#[test]
fn rtol_is_tunable_in_step_mode() {
    let f = Logged::logging(false);
    assert_eq!(f.initialize(), fmi2OK);
    run(&f, 0, 100);
    assert_eq!(f.set_real("rtol", 1e-6), fmi2OK);
    assert_eq!(f.get_real("rtol"), 1e-6);
    run(&f, 100, 200);
    assert_eq!(f.set_real("rtol", 2.0), fmi2Error);
    assert!(f.last_error().contains("rtol = 2"), "{}", f.last_error());
}

#[test]
fn debug_logging_follows_logging_on_and_set_debug_logging() {
    let quiet = Logged::logging(false);
    assert_eq!(quiet.initialize(), fmi2OK);
    assert_eq!(quiet.message_count(), 0, "{:?}", quiet.log.lock().unwrap().last);

    let loud = Logged::logging(true);
    assert_eq!(loud.initialize(), fmi2OK);
    let events: Vec<String> =
        loud.log.lock().unwrap().last.iter().filter(|m| m.1 == "logEvents").map(|m| m.2.clone()).collect();
    assert!(events.iter().any(|m| m.contains("command designed")), "{events:?}");

    let unknown = [c"logNoSuchThing".as_ptr()];
    // SAFETY: `unknown` is an array of one pointer to a NUL-terminated C string literal, for `nCategories`
    // = 1.
    assert_eq!(unsafe { fmi2SetDebugLogging(loud.c, 1, 1, unknown.as_ptr()) }, fmi2Error);
    assert!(loud.last_error().contains("logNoSuchThing"));
    // SAFETY: no categories (`nCategories` = 0, NULL array), which FMI 2.0 allows: the unit reads nothing.
    assert_eq!(unsafe { fmi2SetDebugLogging(loud.c, 0, 0, std::ptr::null()) }, fmi2OK);
    let n = loud.message_count();
    assert_eq!(fmi2Reset(loud.c), fmi2OK);
    assert_eq!(loud.message_count(), n, "debug logging is off");
    let events = [c"logEvents".as_ptr()];
    // SAFETY: `events` is an array of one pointer to a NUL-terminated C string literal, for `nCategories` =
    // 1.
    assert_eq!(unsafe { fmi2SetDebugLogging(loud.c, 1, 1, events.as_ptr()) }, fmi2OK);
    assert_eq!(loud.initialize(), fmi2OK);
    assert!(loud.message_count() > n);
}

#[test]
fn status_queries() {
    let f = Logged::logging(false);
    assert_eq!(f.initialize(), fmi2OK);
    let mut b = 7;
    // SAFETY: `b` is a writable local fmi2Boolean; `f.c` is the live instance `f` owns.
    assert_eq!(unsafe { fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut b) }, fmi2OK);
    assert_eq!(b, fmi2False);
    let mut s = 0;
    assert_eq!(fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s), fmi2Discard);
    // a discard is not an error: stepping goes on
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
}

#[test]
fn replan_cancels_an_initial_swing() {
    let residual = |replan: bool| {
        let f = Logged::logging(false);
        assert_eq!(f.set_real("theta_0", 0.02), fmi2OK);
        let b = replan as fmi2Boolean;
        // SAFETY: one reference (a temporary alive for the statement) and one value `b`, for `nvr` = 1;
        // `f.c` is the live instance `f` owns.
        assert_eq!(unsafe { fmi2SetBoolean(f.c, &vr("replan"), 1, &b) }, fmi2OK);
        assert_eq!(f.initialize(), fmi2OK);
        let mut got = -1;
        // SAFETY: one reference (a temporary alive for the statement) and one writable fmi2Boolean `got`,
        // for `nvr` = 1.
        assert_eq!(unsafe { fmi2GetBoolean(f.c, &vr("replan"), 1, &mut got) }, fmi2OK);
        assert_eq!(got, b);
        assert_eq!(f.get_real("theta"), 0.02, "the plant starts from theta_0");
        // the re-planned acceleration stage brings the plant to rest at t_a (MODEL.md §4)
        let t_a = f.get_real("t_a");
        assert_eq!(fmi2DoStep(f.c, 0.0, t_a, fmi2True), fmi2OK);
        f.get_real("vib_amp")
    };
    let (kept, cancelled) = (residual(false), residual(true));
    assert!(kept > 0.01, "designed from rest, the initial swing stays: {kept}");
    assert!(cancelled < 0.05 * kept, "re-planned: {cancelled} vs {kept} at t_a");
}

/// A read of several signals gives each one's value as a read of it beside a value that is
/// not a signal does (one by one, with the checks), bit for bit, whether the references are
/// consecutive (one run of the signals in the XML's order, from any of them: one copy),
/// reversed, repeated, or mixed with other values.
#[test]
fn signals_read_together_are_the_signals_read_one_by_one() {
    let f = Logged::initialized(&[("n_modes", 3), ("model", 2)], 0.0, None);
    let first = vr("x");
    let signals: Vec<u32> = (first..first + 9).collect();
    assert_eq!(vr("psi"), first + 8, "the signals are x .. psi");
    let other = vr("T");
    assert!(!signals.contains(&other));
    for k in 0..700 {
        assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK, "{}", f.last_error());
        if k % 97 != 0 {
            continue;
        }
        let alone: Vec<u64> = signals.iter().map(|&r| read(&f, &[r, other])[0]).collect();
        assert!(alone.iter().any(|&b| f64::from_bits(b) != 0.0), "step {k}: the signals move");
        let value = |r: u32| alone[(r - first) as usize];
        let mut asked: Vec<Vec<u32>> = Vec::new();
        for start in 0..9 {
            for len in 1..=9 - start {
                asked.push(signals[start..start + len].to_vec());
            }
        }
        asked.push(signals.iter().rev().copied().collect());
        asked.push(vec![first + 2, first + 2, first + 3]);
        asked.push(vec![first + 1, first + 3, first + 4]);
        for vrs in asked {
            let expected: Vec<u64> = vrs.iter().map(|&r| value(r)).collect();
            assert_eq!(read(&f, &vrs), expected, "step {k}: {vrs:?}");
        }
        let t = read(&f, &[other])[0];
        let mixed = [first + 7, first + 8, other, first];
        assert_eq!(read(&f, &mixed), [value(first + 7), value(first + 8), t, value(first)], "step {k}");
    }
}

/// The values of `vrs`, read in one fmi2GetReal, by their bits.
fn read(f: &Logged, vrs: &[u32]) -> Vec<u64> {
    let mut out = vec![f64::NAN; vrs.len()];
    // SAFETY: `vrs` and `out` have the same length `vrs.len()` and live across the call; `f.c` is the live
    // instance `f` owns.
    let s = unsafe { fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
    assert_eq!(s, fmi2OK, "{}", f.last_error());
    out.iter().map(|x| x.to_bits()).collect()
}

/// Co-Simulation integrates its states itself: fmi2SetReal on one (theta, q[k], the jib's x,
/// psi_integral) is refused in every state, with a message saying why and that Model Exchange
/// sets it; the run goes on unchanged by the refused call (the instance is reset after it).
#[test]
fn a_continuous_state_cannot_be_set_in_co_simulation() {
    let f = Logged::logging(false);
    assert_eq!(f.initialize(), fmi2OK);
    for name in ["theta", "q[1]", "theta_dot", "q_dot[30]", "x", "v", "psi_integral"] {
        assert_eq!(f.set_real(name, 1e-3), fmi2Error, "{name}");
        let e = f.last_error();
        let what = if name == "psi_integral" { "a local variable" } else { "an output" };
        assert!(
            e.starts_with(&format!(
                "fmi2SetReal: {name} cannot be set in Co-Simulation: it is {what} of the \
                 co-simulation, which the FMU integrates itself; in Model Exchange (fmi2Instantiate \
                 with fmuType = fmi2ModelExchange) it is continuous state"
            )) && e.ends_with("which fmi2SetReal sets in continuous-time mode"),
            "{e}"
        );
        assert_eq!(fmi2Reset(f.c), fmi2OK);
        assert_eq!(f.initialize(), fmi2OK);
    }
    assert_eq!(f.step(0.0, 1e-3), fmi2OK, "{}", f.last_error());
    assert_eq!(f.real("theta_dot").map(|x| x.abs() < 1.0), Ok(true));
}

/// A Model Exchange instance of FMI 2.0 `command = external` at rest, in continuous-time mode.
fn model_exchange_at_rest() -> Logged {
    model_exchange_at_rest_with(&[])
}

/// [`model_exchange_at_rest`] with these Integer parameters set first.
fn model_exchange_at_rest_with(integers: &[(&str, i32)]) -> Logged {
    let f = Logged::model_exchange();
    for (name, v) in integers {
        assert_eq!(f.set_integer(name, *v), fmi2OK, "{}", f.last_error());
    }
    assert_eq!(f.set_integer("command", 3), fmi2OK, "{}", f.last_error());
    assert_eq!(f.initialize(), fmi2OK, "{}", f.last_error());
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    // SAFETY: `info` is a writable local fmi2EventInfo; `f.c` is the live Model Exchange instance `f` owns.
    assert_eq!(unsafe { fmi2NewDiscreteStates(f.c, &mut info) }, fmi2OK, "{}", f.last_error());
    assert_eq!(fmi2EnterContinuousTimeMode(f.c), fmi2OK);
    f
}

/// Model Exchange, FMI 2.0 (2.0.4 §3.2.3, condition 5 of the table): fmi2SetReal sets a
/// continuous state in continuous-time mode, as element k of fmi2SetContinuousStates does;
/// the derivatives follow the exact kinematics der(theta) = theta_dot and der(x) = v. In
/// event mode, where FMI 2.0 allows only inputs and tunable parameters, it is refused.
#[test]
fn model_exchange_sets_a_state_with_fmi2_set_real_in_continuous_time_mode() {
    let f = model_exchange_at_rest();
    let der = |name: &str| f.real(name).unwrap_or(f64::NAN);
    assert_eq!(f.set_real("theta_dot", 0.125), fmi2OK, "{}", f.last_error());
    assert_eq!(f.set_real("v", -0.5), fmi2OK, "{}", f.last_error());
    assert_eq!(f.set_real("q[1]", 1e-3), fmi2OK, "{}", f.last_error());
    assert_eq!(der("der(theta)"), 0.125);
    assert_eq!(der("der(x)"), -0.5);
    assert_eq!(f.real("theta_dot"), Ok(0.125));
    let mut x = [f64::NAN; 65];
    // SAFETY: `x` has the 65 writable values passed as `nx`; `f.c` is the live Model Exchange instance `f`
    // owns.
    assert_eq!(unsafe { fmi2GetContinuousStates(f.c, x.as_mut_ptr(), 65) }, fmi2OK);
    assert_eq!((x[31], x[63], x[1]), (0.125, -0.5, 1e-3), "theta_dot, v, q[1] in the state vector");
    assert_eq!(f.set_real("theta", f64::NAN), fmi2Error);
    assert!(f.last_error().contains("continuous state 0 (theta) = NaN is not allowed"), "{}", f.last_error());
    // a derivative is computed, never set
    let f = model_exchange_at_rest();
    assert_eq!(f.set_real("der(theta)", 1.0), fmi2Error);
    assert!(
        f.last_error()
            .contains("der(theta) cannot be set at all: it is the derivative of the continuous state theta"),
        "{}",
        f.last_error()
    );
    // event mode
    let f = model_exchange_at_rest();
    assert_eq!(fmi2EnterEventMode(f.c), fmi2OK);
    assert_eq!(f.set_real("theta", 0.01), fmi2Error);
    assert!(
        f.last_error().starts_with(
            "fmi2SetReal: theta cannot be set in event mode: it is continuous state 0, which FMI 2.0 \
             lets fmi2SetReal set in continuous-time mode only"
        ),
        "{}",
        f.last_error()
    );
}

/// Model Exchange: finite states the importer sets whose outputs or derivatives overflow
/// fail with fmi2Error naming the value; neither is read back as inf. The wall's wave
/// δ = Σ q_i (MODEL.md §3) of three modes at 1.5e308 m each is beyond the largest double, and
/// the slosh rows' −q_i θ̇² at q_1 = 1e10 m, θ̇ = 1e150 rad/s.
#[test]
fn model_exchange_states_whose_outputs_overflow_are_refused() {
    let f = model_exchange_at_rest_with(&[("n_modes", 3)]);
    let mut x = [0.0; 65];
    x[1..4].fill(1.5e308);
    // SAFETY: `x` has the 65 values passed as `nx`, read during the call; `f.c` is the live Model Exchange
    // instance `f` owns.
    assert_eq!(unsafe { fmi2SetContinuousStates(f.c, x.as_ptr(), 65) }, fmi2Error);
    assert!(f.last_error().contains("delta would be inf"), "{}", f.last_error());
    // one mode: the wall force ½ k_1 q_1 (eq. 11, k_1 ≈ 737 N/m at Table 1's h/W = 0.1)
    let f = model_exchange_at_rest();
    assert_eq!(f.set_real("q[1]", 1.5e308), fmi2Error);
    assert!(f.last_error().contains("F_wall would be inf"), "{}", f.last_error());
    let f = model_exchange_at_rest();
    assert_eq!(f.set_real("q[1]", 1e10), fmi2OK, "{}", f.last_error());
    assert_eq!(f.set_real("theta_dot", 1e150), fmi2OK, "{}", f.last_error());
    let mut d = [0.0; 65];
    // SAFETY: `d` has the 65 writable values passed as `nx`; `f.c` is the live Model Exchange instance `f`
    // owns.
    assert_eq!(unsafe { fmi2GetDerivatives(f.c, d.as_mut_ptr(), 65) }, fmi2Error);
    assert!(f.last_error().contains("der(") && f.last_error().contains(" would be "), "{}", f.last_error());
}

/// Model Exchange: the 65 states include the modes beyond n_modes (Table 1: n = 1, so q[2]
/// has no mode). A value set there stays 0 with derivative 0, and the importer is told so
/// once (fmi2Warning), not silently.
#[test]
fn a_state_beyond_n_modes_set_by_the_importer_is_named_once() {
    let f = model_exchange_at_rest();
    assert_eq!(f.set_real("q[2]", 1e-5), fmi2Warning);
    let last = f.log.lock().unwrap().last.last().cloned().map(|(.., m)| m).unwrap_or_default();
    assert!(last.contains("q[2]") && last.contains("beyond n_modes = 1"), "{last}");
    assert_eq!(f.real("q[2]"), Ok(0.0));
    assert_eq!(f.real("der(q[2])"), Ok(0.0));
    assert_eq!(f.set_real("q[3]", 1e-5), fmi2OK, "said once per instance");
    // the plant's own mode is no such state
    assert_eq!(f.set_real("q[1]", 1e-5), fmi2OK);
}
