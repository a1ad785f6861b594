//! Tests of the unit through its C functions, as an importer calls them:
//! the state machine's rejections, the messages that reach the logger,
//! parameters, FMU states (bit for bit) and independent instances.

#![allow(non_upper_case_globals)]

use super::abi::*;
use super::c_types::*;
use super::description::guid;
use super::variables::reference_of;
use crate::command::{CommandKind, Decel, DesignSpec, ShaperKind, plan};
use crate::model::Params;
use std::ffi::{CStr, CString, c_void};
use std::sync::Mutex;

type Log = Mutex<Vec<(fmi2Status, String, String)>>;

/// The logger an importer gives; FMI's is variadic, which Rust cannot define: a function
/// with the one `%s` argument is ABI-compatible with that call on the targets we build for.
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    message: fmi2String,
) {
    let log = unsafe { &*(env as *const Log) };
    let (format, category, message) = unsafe {
        (
            CStr::from_ptr(format).to_string_lossy(),
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    assert_eq!(format, "%s");
    log.lock().unwrap().push((status, category, message));
}

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        fmi2String,
    );
    let logger = record as Fixed;
    fmi2CallbackFunctions {
        // SAFETY: see `record`.
        logger: unsafe { std::mem::transmute::<Option<Fixed>, fmi2CallbackLogger>(Some(logger)) },
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

/// An instance with its logger, freed on drop.
struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

fn vr(name: &str) -> fmi2ValueReference {
    reference_of(name).unwrap_or_else(|| panic!("no variable {name}"))
}

impl Fmu {
    fn new(logging_on: bool) -> Fmu {
        let log = Box::new(Log::default());
        let cb = Box::new(callbacks(&log));
        let guid = CString::new(guid()).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                c"test".as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///tmp/resources".as_ptr(),
                &*cb,
                fmi2False,
                logging_on as fmi2Boolean,
            )
        };
        assert!(!c.is_null(), "{:?}", log.lock().unwrap());
        Fmu { c, log, _callbacks: cb }
    }

    fn errors(&self) -> Vec<String> {
        self.log.lock().unwrap().iter().filter(|(s, ..)| *s == fmi2Error).map(|(_, _, m)| m.clone()).collect()
    }

    fn last_error(&self) -> String {
        self.errors().pop().unwrap_or_default()
    }

    fn set_real(&self, name: &str, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr(name), 1, &v) }
    }

    fn set_integer(&self, name: &str, v: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr(name), 1, &v) }
    }

    fn real(&self, name: &str) -> f64 {
        let mut v = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr(name), 1, &mut v) };
        assert_eq!(s, fmi2OK, "get {name}: {}", self.last_error());
        v
    }

    fn integer(&self, name: &str) -> i32 {
        let mut v = -1;
        let s = unsafe { fmi2GetInteger(self.c, &vr(name), 1, &mut v) };
        assert_eq!(s, fmi2OK, "get {name}: {}", self.last_error());
        v
    }

    /// SetupExperiment + enter/exit initialization; returns the status of the exit.
    fn initialize(&self) -> fmi2Status {
        assert_eq!(fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
        fmi2ExitInitializationMode(self.c)
    }

    fn step(&self, t: f64, h: f64) -> fmi2Status {
        fmi2DoStep(self.c, t, h, fmi2True)
    }

    /// Every Real output and calculated value, by value reference.
    fn outputs(&self) -> Vec<f64> {
        let vrs: Vec<u32> = (vr("x")..=vr("omega_n[31]")).filter(|&r| r != vr("steps")).collect();
        let mut out = vec![0.0; vrs.len()];
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(s, fmi2OK, "{}", self.last_error());
        out
    }

    /// Steps `k0..k1` of 1 ms from the start, recording the outputs after each.
    fn run(&self, k0: usize, k1: usize) -> Vec<Vec<u64>> {
        (k0..k1)
            .map(|k| {
                assert_eq!(self.step(k as f64 * 1e-3, 1e-3), fmi2OK, "{}", self.last_error());
                self.outputs().iter().map(|x| x.to_bits()).collect()
            })
            .collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        fmi2FreeInstance(self.c);
    }
}

#[test]
fn version_and_platform() {
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }, c"2.0");
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) }, c"default");
}

#[test]
fn instantiate_refuses_another_guid_and_model_exchange() {
    let log = Log::default();
    let cb = callbacks(&log);
    let wrong = c"{00000000-0000-0000-0000-000000000000}";
    let c = unsafe {
        fmi2Instantiate(c"x".as_ptr(), fmi2CoSimulation, wrong.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(c.is_null());
    let guid = CString::new(guid()).unwrap();
    let c = unsafe {
        fmi2Instantiate(c"x".as_ptr(), fmi2ModelExchange, guid.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(c.is_null());
    let msgs: Vec<String> = log.lock().unwrap().iter().map(|m| m.2.clone()).collect();
    assert!(msgs[0].contains("does not match this binary's"), "{msgs:?}");
    assert!(msgs[1].contains("Co-Simulation only"), "{msgs:?}");
    assert!(log.lock().unwrap().iter().all(|m| m.0 == fmi2Error && m.1 == "logStatusError"));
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
    let f = Fmu::new(false);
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
    let f = Fmu::new(false);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2Error);
    assert!(f.last_error().contains("allowed in initialization mode"));
    fmi2Reset(f.c);
    let mut x = 0.0;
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
    assert_eq!(f.real("x"), 0.0);
}

#[test]
fn terminate_keeps_the_values_readable() {
    let f = Fmu::new(false);
    assert_eq!(f.initialize(), fmi2OK);
    f.run(0, 100);
    let before = f.outputs();
    assert_eq!(fmi2Terminate(f.c), fmi2OK);
    assert_eq!(f.outputs(), before);
}

#[test]
fn model_exchange_and_derivative_functions_say_they_are_unsupported() {
    let f = Fmu::new(false);
    assert_eq!(fmi2SetTime(f.c, 1.0), fmi2Error);
    assert!(f.last_error().contains("Co-Simulation only"), "{}", f.last_error());
    fmi2Reset(f.c);
    let r = 0.0;
    let mut out = 0.0;
    let v = vr("x");
    assert_eq!(fmi2GetDirectionalDerivative(f.c, &v, 1, &v, 1, &r, &mut out), fmi2Error);
    assert!(f.last_error().contains("providesDirectionalDerivative"));
}

#[test]
fn fixed_parameters_and_outputs_cannot_be_set_in_step_mode() {
    let f = Fmu::new(false);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.set_real("h", 0.05), fmi2Error);
    assert!(f.last_error().contains("h cannot be set in step mode"), "{}", f.last_error());
    fmi2Reset(f.c);
    assert_eq!(f.set_real("x", 1.0), fmi2Error);
    assert!(f.last_error().contains("it is an output"), "{}", f.last_error());
    fmi2Reset(f.c);
    assert_eq!(f.set_real("T", 1.0), fmi2Error);
    assert!(f.last_error().contains("calculated parameter"), "{}", f.last_error());
}

#[test]
fn wrong_types_and_unknown_references_are_named() {
    let f = Fmu::new(false);
    let bad = 100_000;
    assert_eq!(unsafe { fmi2SetReal(f.c, &bad, 1, &1.0) }, fmi2Error);
    assert!(f.last_error().contains("value reference 100000 does not exist"));
    fmi2Reset(f.c);
    assert_eq!(f.set_real("n_modes", 3.0), fmi2Error);
    assert!(f.last_error().contains("n_modes, an Integer, not a Real"), "{}", f.last_error());
    fmi2Reset(f.c);
    assert_eq!(unsafe { fmi2SetString(f.c, &vr("W"), 1, std::ptr::null()) }, fmi2Error);
    fmi2Reset(f.c);
    assert_eq!(unsafe { fmi2SetReal(f.c, std::ptr::null(), 1, std::ptr::null()) }, fmi2Error);
    assert!(f.last_error().contains("argument vr is NULL"));
    fmi2Reset(f.c);
    assert_eq!(unsafe { fmi2SetReal(f.c, std::ptr::null(), 0, std::ptr::null()) }, fmi2OK);
}

fn init_error(setup: impl Fn(&Fmu)) -> String {
    let f = Fmu::new(false);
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
    let e = init_error(|f| assert_eq!(f.set_integer("command", 14), fmi2OK));
    assert!(e.contains("command = 14") && e.contains("13 (robust)"), "{e}");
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
    let e = init_error(|f| {
        assert_eq!(f.set_integer("command", 1), fmi2OK);
        assert_eq!(f.set_real("d", 0.01), fmi2OK);
    });
    assert!(e.contains("d = 0.01 m") && e.contains("TORB needs d >= v_max²/a_max"), "{e}");
}

#[test]
fn the_table_2_row_through_the_c_functions_is_the_library_s_design() {
    let f = Fmu::new(false);
    assert_eq!(f.set_real("dtau", 0.24), fmi2OK);
    assert_eq!(f.set_integer("decel", 2), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    let spec = DesignSpec { dtau: 0.24, decel: Decel::Mirrored, ..DesignSpec::default() };
    let p = plan(&Params::default(), &spec, &[0.0; 4]).unwrap();
    assert_eq!(f.integer("steps"), 5);
    for (k, a) in p.amplitudes.iter().enumerate() {
        assert_eq!(f.real(&format!("A[{}]", k + 1)), *a);
    }
    assert_eq!(f.real("A[6]"), 0.0);
    assert_eq!(f.real("T"), p.command.duration());
    assert!((f.real("T") - 3.19).abs() < 0.01);
    assert_eq!(f.real("dtau_used"), 0.24);
    assert!((f.real("A[1]") - 0.6544).abs() < 1e-4);
    assert!(f.real("omega_n[1]") > 0.0 && f.real("omega_n[3]") == 0.0);
    f.run(0, 6000);
    assert!((f.real("x") - 0.6).abs() < 1e-12, "x = {}", f.real("x"));
    assert!(f.real("v").abs() < 1e-12);
    assert!((f.real("psi") - 3.53).abs() < 0.05 * 3.53, "psi = {}", f.real("psi"));
}

#[test]
fn a_shaped_command_has_no_steps_and_is_the_library_s_design() {
    let f = Fmu::new(false);
    assert_eq!(f.set_integer("command", 7), fmi2OK);
    assert_eq!(f.set_integer("shaper_modes", 1), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK, "{}", f.last_error());
    let spec =
        DesignSpec { command: CommandKind::Shaped(ShaperKind::Zv), shaper_modes: 1, ..DesignSpec::default() };
    let p = plan(&Params::default(), &spec, &[0.0; 4]).unwrap();
    assert_eq!(f.real("T"), p.command.duration());
    assert_eq!((f.integer("steps"), f.real("dtau_used"), f.real("A[1]")), (0, 0.0, 0.0));
    f.run(0, (p.command.duration() * 1e3).ceil() as usize + 10);
    assert!((f.real("x") - Params::default().distance).abs() < 1e-12, "x = {}", f.real("x"));
    assert!(f.real("v").abs() < 1e-12);
}

#[test]
fn calculated_values_can_be_read_in_initialization_mode() {
    let f = Fmu::new(false);
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    assert!((f.real("dtau_used") - 0.24).abs() < 1e-12);
    assert_eq!(f.real("x"), 0.0);
    // changing a parameter afterwards designs again
    assert_eq!(f.set_real("dtau", 0.30), fmi2OK);
    assert!((f.real("A[1]") - 0.2656).abs() < 1e-4);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
    assert_eq!(f.real("dtau_used"), 0.30);
}

#[test]
fn the_communication_point_must_be_the_instance_time() {
    let f = Fmu::new(false);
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
    let f = Fmu::new(false);
    assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 0.5), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
    assert_eq!(f.step(0.0, 0.5), fmi2OK);
    assert_eq!(f.step(0.5, 0.1), fmi2Error);
    assert!(f.last_error().contains("past the stop time 0.5 s"));
}

#[test]
fn variable_step_sizes_and_a_late_start_time() {
    let a = Fmu::new(false);
    assert_eq!(fmi2SetupExperiment(a.c, 0, 0.0, 10.0, 0, 0.0), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(a.c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(a.c), fmi2OK);
    let b = Fmu::new(false);
    assert_eq!(b.initialize(), fmi2OK);
    // a 0.7 s step from t0 = 10 s: the same state as a 0.7 s step from 0 (up to the rounding
    // of 10.7 - 10), the command starting at t0
    assert_eq!(a.step(10.0, 0.7), fmi2OK);
    assert_eq!(b.step(0.0, 0.7), fmi2OK);
    for (x, y) in a.outputs().iter().zip(b.outputs()) {
        assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{x} {y}");
    }
    assert_eq!(a.step(10.7, 1e-4), fmi2OK);
    let mut t_end = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(a.c, fmi2LastSuccessfulTime, &mut t_end) }, fmi2OK);
    assert_eq!(t_end, 10.7 + 1e-4);
}

#[test]
fn fmu_state_restored_steps_again_bit_for_bit() {
    let f = Fmu::new(false);
    assert_eq!(f.set_integer("n_modes", 3), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    f.run(0, 1100);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, fmi2OK);
    let first = f.run(1100, 1600);
    assert_eq!(fmi2SetFMUstate(f.c, state), fmi2OK);
    let again = f.run(1100, 1600);
    assert_eq!(first, again);
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, fmi2OK);
    assert!(state.is_null());
    // a freed state is refused, not dereferenced
    let stale = 0x1234 as fmi2FMUstate;
    assert_eq!(fmi2SetFMUstate(f.c, stale), fmi2Error);
    assert!(f.last_error().contains("not created by this instance"));
}

#[test]
fn serialized_state_restores_into_a_fresh_instance_bit_for_bit() {
    let a = Fmu::new(false);
    assert_eq!(a.set_real("h", 0.05), fmi2OK);
    assert_eq!(a.set_integer("decel", 2), fmi2OK);
    assert_eq!(a.initialize(), fmi2OK);
    a.run(0, 700);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut state) }, fmi2OK);
    let mut size = 0;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(a.c, state, &mut size) }, fmi2OK);
    let mut bytes = vec![0 as fmi2Byte; size];
    assert_eq!(unsafe { fmi2SerializeFMUstate(a.c, state, bytes.as_mut_ptr(), size - 1) }, fmi2Error);
    fmi2Reset(a.c);
    assert_eq!(unsafe { fmi2SerializeFMUstate(a.c, state, bytes.as_mut_ptr(), size) }, fmi2OK);
    assert_eq!(fmi2SetFMUstate(a.c, state), fmi2OK);
    let expected = a.run(700, 1500);

    let b = Fmu::new(false); // default parameters, never initialized
    let mut restored: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), size, &mut restored) }, fmi2OK);
    assert_eq!(fmi2SetFMUstate(b.c, restored), fmi2OK);
    assert_eq!(b.real("h"), 0.05);
    assert_eq!(b.run(700, 1500), expected);

    let garbage = b"{\"not\": \"a state\"}";
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let st =
        unsafe { fmi2DeSerializeFMUstate(b.c, garbage.as_ptr() as *const fmi2Byte, garbage.len(), &mut s) };
    assert_eq!(st, fmi2Error);
    assert!(b.last_error().contains("cannot be read"), "{}", b.last_error());
}

#[test]
fn two_instances_stepped_alternately_match_each_alone() {
    let make = |h: f64| {
        let f = Fmu::new(false);
        assert_eq!(f.set_real("h", h), fmi2OK);
        assert_eq!(f.initialize(), fmi2OK);
        f
    };
    let (a, b) = (make(0.025), make(0.05));
    let mut ra = Vec::new();
    let mut rb = Vec::new();
    for k in 0..1500 {
        ra.extend(a.run(k, k + 1));
        rb.extend(b.run(k, k + 1));
    }
    assert_eq!(ra, make(0.025).run(0, 1500));
    assert_eq!(rb, make(0.05).run(0, 1500));
    assert_ne!(ra, rb);
}

#[test]
fn external_command_follows_the_input_held_over_each_step() {
    let f = Fmu::new(false);
    assert_eq!(f.set_integer("command", 3), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.real("T"), 0.0);
    assert_eq!(f.integer("steps"), 0);
    assert_eq!(f.set_real("u_acc_ext", 0.5), fmi2OK);
    assert_eq!(f.real("u_acc"), 0.5);
    for k in 0..1000 {
        assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    assert!((f.real("v") - 0.5).abs() < 1e-12);
    assert!((f.real("x") - 0.25).abs() < 1e-12);
    assert!(f.real("theta") < 0.0 || f.real("theta") > 0.0);
    assert!(f.real("psi") > 0.0);
    assert_eq!(f.set_real("u_acc_ext", f64::NAN), fmi2Error);
}

#[test]
fn rtol_is_tunable_in_step_mode() {
    let f = Fmu::new(false);
    assert_eq!(f.initialize(), fmi2OK);
    f.run(0, 100);
    assert_eq!(f.set_real("rtol", 1e-6), fmi2OK);
    assert_eq!(f.real("rtol"), 1e-6);
    f.run(100, 200);
    assert_eq!(f.set_real("rtol", 2.0), fmi2Error);
    assert!(f.last_error().contains("rtol = 2"), "{}", f.last_error());
}

#[test]
fn debug_logging_follows_logging_on_and_set_debug_logging() {
    let quiet = Fmu::new(false);
    assert_eq!(quiet.initialize(), fmi2OK);
    assert!(quiet.log.lock().unwrap().is_empty(), "{:?}", quiet.log.lock().unwrap());

    let loud = Fmu::new(true);
    assert_eq!(loud.initialize(), fmi2OK);
    let events: Vec<String> =
        loud.log.lock().unwrap().iter().filter(|m| m.1 == "logEvents").map(|m| m.2.clone()).collect();
    assert!(events.iter().any(|m| m.contains("command designed")), "{events:?}");

    let unknown = [c"logNoSuchThing".as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(loud.c, 1, 1, unknown.as_ptr()) }, fmi2Error);
    assert!(loud.last_error().contains("logNoSuchThing"));
    assert_eq!(unsafe { fmi2SetDebugLogging(loud.c, 0, 0, std::ptr::null()) }, fmi2OK);
    let n = loud.log.lock().unwrap().len();
    assert_eq!(fmi2Reset(loud.c), fmi2OK);
    assert_eq!(loud.log.lock().unwrap().len(), n, "debug logging is off");
    let events = [c"logEvents".as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(loud.c, 1, 1, events.as_ptr()) }, fmi2OK);
    assert_eq!(loud.initialize(), fmi2OK);
    assert!(loud.log.lock().unwrap().len() > n);
}

#[test]
fn status_queries() {
    let f = Fmu::new(false);
    assert_eq!(f.initialize(), fmi2OK);
    let mut b = 7;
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
        let f = Fmu::new(false);
        assert_eq!(f.set_real("theta_0", 0.02), fmi2OK);
        let b = replan as fmi2Boolean;
        assert_eq!(unsafe { fmi2SetBoolean(f.c, &vr("replan"), 1, &b) }, fmi2OK);
        assert_eq!(f.initialize(), fmi2OK);
        let mut got = -1;
        assert_eq!(unsafe { fmi2GetBoolean(f.c, &vr("replan"), 1, &mut got) }, fmi2OK);
        assert_eq!(got, b);
        assert_eq!(f.real("theta"), 0.02, "the plant starts from theta_0");
        // the re-planned acceleration stage brings the plant to rest at t_a (SPEC §4)
        let t_a = f.real("t_a");
        assert_eq!(fmi2DoStep(f.c, 0.0, t_a, fmi2True), fmi2OK);
        f.real("vib_amp")
    };
    let (kept, cancelled) = (residual(false), residual(true));
    assert!(kept > 0.01, "designed from rest, the initial swing stays: {kept}");
    assert!(cancelled < 0.05 * kept, "re-planned: {cancelled} vs {kept} at t_a");
}
