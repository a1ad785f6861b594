//! The FMI 3.0 C functions called directly, as an FMI 3.0 importer calls them: instantiation
//! and its refusals, a Co-Simulation run held against MODEL.md §7 and against the FMI 2.0
//! functions of the same library (the same code: the outputs agree bit for bit), FMU states,
//! and wrong calls, each of which must return fmi3Error with a logged message naming what was
//! wrong, and never crash.
#![allow(non_upper_case_globals)]

use crane::fmi::abi::*;
use crane::fmi::abi3::*;
use crane::fmi::c_types::*;
use crane::fmi::description::{guid, instantiation_token};
use crane::fmi::variables::reference_of;
use std::ffi::{CStr, CString, c_void};
use std::ptr;
use std::sync::Mutex;

/// What the FMI 3.0 logger received: (status, category, message).
type Log = Mutex<Vec<(fmi3Status, String, String)>>;

unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the unit passes back the instanceEnvironment it was given, always the `&Log` of a boxed log
    // that its test keeps alive until the instance is freed.
    let log = unsafe { &*(env as *const Log) };
    // SAFETY: the unit calls fmi3LogMessageCallback with the category and the message as NUL-terminated
    // strings that live for the call.
    let (category, message) = unsafe {
        (
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    log.lock().unwrap_or_else(|e| e.into_inner()).push((status, category, message));
}

fn vr(name: &str) -> fmi3ValueReference {
    reference_of(name).unwrap_or_else(|| panic!("no variable {name}"))
}

/// An FMI 3.0 Co-Simulation instance with its log, freed on drop.
struct Unit {
    c: fmi3Instance,
    log: Box<Log>,
}

/// fmi3InstantiateCoSimulation with these flags and token; the instance (maybe NULL) and its log.
fn instantiate(token: &str, event_mode: bool, early_return: bool) -> (fmi3Instance, Box<Log>) {
    let log = Box::new(Log::default());
    let token = CString::new(token).unwrap();
    // SAFETY: the name, resource path and `token` are NUL-terminated C strings alive across the call, no
    // required intermediate variables (NULL, 0), and the environment is the boxed `log` returned with the
    // instance, so it lives as long as the Unit that frees it.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"fmi3".as_ptr(),
            token.as_ptr(),
            c"/nonexistent/resources/".as_ptr(),
            fmi3False,
            fmi3True,
            event_mode as fmi3Boolean,
            early_return as fmi3Boolean,
            ptr::null(),
            0,
            &*log as *const Log as *mut c_void,
            Some(record),
            None,
        )
    };
    (c, log)
}

impl Unit {
    fn new() -> Unit {
        let (c, log) = instantiate(instantiation_token(), false, false);
        assert!(!c.is_null(), "fmi3InstantiateCoSimulation: {:?}", log.lock().unwrap());
        Unit { c, log }
    }

    fn errors(&self) -> Vec<String> {
        let log = self.log.lock().unwrap();
        log.iter().filter(|(s, ..)| *s == fmi3Error).map(|(.., m)| m.clone()).collect()
    }

    fn last_error(&self) -> String {
        self.errors().pop().unwrap_or_default()
    }

    fn enter_init(&self) {
        assert_eq!(fmi3EnterInitializationMode(self.c, fmi3False, 0.0, 0.0, fmi3False, 0.0), fmi3OK);
    }

    fn initialize(&self) {
        self.enter_init();
        assert_eq!(fmi3ExitInitializationMode(self.c), fmi3OK, "{}", self.last_error());
    }

    fn set_f64(&self, name: &str, x: f64) -> fmi3Status {
        // SAFETY: one reference (a temporary alive inside the call) and one value `x`, for
        // `nValueReferences` = `nValues` = 1; `self.c` is this Unit's live instance.
        unsafe { fmi3SetFloat64(self.c, &vr(name), 1, &x, 1) }
    }

    fn set_enum(&self, name: &str, x: i64) -> fmi3Status {
        // SAFETY: one reference (a temporary alive inside the call) and one value `x`, for
        // `nValueReferences` = `nValues` = 1; `self.c` is this Unit's live instance.
        unsafe { fmi3SetInt64(self.c, &vr(name), 1, &x, 1) }
    }

    fn f64(&self, name: &str) -> f64 {
        let mut x = f64::NAN;
        // SAFETY: one reference (a temporary alive inside the call) and one writable f64 `x`, for counts of
        // 1; `self.c` is this Unit's live instance.
        let st = unsafe { fmi3GetFloat64(self.c, &vr(name), 1, &mut x, 1) };
        assert_eq!(st, fmi3OK, "{name}: {}", self.last_error());
        x
    }

    fn i32(&self, name: &str) -> i32 {
        let mut x = -1;
        // SAFETY: one reference (a temporary alive inside the call) and one writable i32 `x`, for counts of
        // 1; `self.c` is this Unit's live instance.
        let st = unsafe { fmi3GetInt32(self.c, &vr(name), 1, &mut x, 1) };
        assert_eq!(st, fmi3OK, "{name}: {}", self.last_error());
        x
    }

    /// fmi3DoStep from `t` by `h`; the status and the four out-arguments.
    fn step(&self, t: f64, h: f64) -> (fmi3Status, [fmi3Boolean; 3], f64) {
        let (mut event, mut terminate, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let st =
            // SAFETY: the four out-arguments are writable locals of the types fmi3DoStep writes; `self.c`
            // is this Unit's live instance.
            unsafe { fmi3DoStep(self.c, t, h, fmi3True, &mut event, &mut terminate, &mut early, &mut last) };
        (st, [event, terminate, early], last)
    }
}

impl Drop for Unit {
    fn drop(&mut self) {
        fmi3FreeInstance(self.c);
    }
}

const D: f64 = 0.6; // m, Table 1
const H: f64 = 1e-3; // s, the communication step

#[test]
fn version_and_instantiation_token() {
    // SAFETY: fmi3GetVersion returns a pointer to the unit's static NUL-terminated "3.0" (a C string
    // literal), valid for the whole program.
    assert_eq!(unsafe { CStr::from_ptr(fmi3GetVersion()) }.to_str(), Ok("3.0"));
    assert_ne!(instantiation_token(), guid(), "the FMI 3.0 document has its own token");
    let u = Unit::new();
    assert!(u.errors().is_empty());
}

#[test]
fn a_wrong_token_event_mode_or_early_return_is_refused_with_a_message() {
    for (token, event, early, named) in [
        ("{00000000-0000-0000-0000-000000000000}", false, false, "instantiationToken"),
        (guid(), false, false, "instantiationToken"),
        (instantiation_token(), true, false, "eventModeUsed"),
        (instantiation_token(), false, true, "earlyReturnAllowed"),
    ] {
        let (c, log) = instantiate(token, event, early);
        assert!(c.is_null(), "{named}");
        let log = log.lock().unwrap();
        assert!(
            log.iter().any(|(s, cat, m)| *s == fmi3Error && cat == "logStatusError" && m.contains(named)),
            "{named}: {log:?}"
        );
    }
    // no logger and no name: still NULL, no crash
    let token = CString::new(instantiation_token()).unwrap();
    // SAFETY: NULL name, resource path and environment and no logger on purpose, all of which the unit
    // checks before use; `token` is a live CString; the call returns NULL, so nothing is kept.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            ptr::null(),
            token.as_ptr(),
            ptr::null(),
            0,
            0,
            0,
            0,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(c.is_null());
}

#[test]
fn model_exchange_is_made_and_scheduled_execution_refused_with_a_message() {
    let log = Box::new(Log::default());
    let env = &*log as *const Log as *mut c_void;
    let token = CString::new(instantiation_token()).unwrap();
    // SAFETY: the name and `token` are NUL-terminated C strings alive across the call and `env` the boxed
    // `log`, which outlives the instance (freed below, before `log` drops).
    let me = unsafe {
        fmi3InstantiateModelExchange(c"me".as_ptr(), token.as_ptr(), ptr::null(), 0, 1, env, Some(record))
    };
    assert!(!me.is_null(), "the FMI 3.0 unit offers Model Exchange");
    let mut n = 0usize;
    // SAFETY: `n` is a writable local usize; `me` is the live instance made above.
    assert_eq!(unsafe { fmi3GetNumberOfContinuousStates(me, &mut n) }, fmi3OK);
    assert_eq!(n, 65);
    // a Co-Simulation call on it is refused by the state table
    let (mut e, mut t, mut r, mut l) = (0u8, 0u8, 0u8, 0.0);
    // SAFETY: the four out-arguments are writable locals of the types fmi3DoStep writes; `me` is the live
    // instance made above.
    assert_eq!(unsafe { fmi3DoStep(me, 0.0, H, 1, &mut e, &mut t, &mut r, &mut l) }, fmi3Error);
    fmi3FreeInstance(me);
    // SAFETY: the name and the wrong token are NUL-terminated C string literals and `env` the live boxed
    // `log`; the unit returns NULL, so nothing keeps `env`.
    let wrong = unsafe {
        fmi3InstantiateModelExchange(c"me".as_ptr(), c"{x}".as_ptr(), ptr::null(), 0, 1, env, Some(record))
    };
    assert!(wrong.is_null());
    // SAFETY: the name and `token` are NUL-terminated C strings alive across the call and `env` the live
    // boxed `log`; Scheduled Execution is refused and NULL returned, so nothing keeps `env`.
    let se = unsafe {
        fmi3InstantiateScheduledExecution(
            c"se".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            1,
            env,
            Some(record),
            None,
            None,
            None,
        )
    };
    assert!(se.is_null());
    let log = log.lock().unwrap();
    assert!(
        log.iter().any(|(s, _, m)| *s == fmi3Error
            && m.contains("fmi3InstantiateModelExchange: instantiationToken {x} does not match")),
        "{log:?}"
    );
    assert!(log.iter().any(|(s, _, m)| *s == fmi3Error && m.contains("Scheduled Execution")), "{log:?}");
}

/// MODEL.md §7, Table 3, h/W = 0.1 (h = 0.025 m) with the smallest feasible Δτ = 0.24 s and the
/// mirrored deceleration: A_1..A_5, T, Ψ, and the jib at rest at x = d after T.
#[test]
fn table3_first_row_through_fmi3_co_simulation() {
    let u = Unit::new();
    assert_eq!(u.set_f64("h", 0.025), fmi3OK);
    assert_eq!(u.set_f64("dtau", 0.0), fmi3OK);
    assert_eq!(u.set_enum("decel", 2), fmi3OK, "{}", u.last_error());
    u.initialize();
    assert_eq!(u.i32("steps"), 5);
    assert!((u.f64("dtau_used") - 0.24).abs() < 1e-12);
    for (k, want) in [0.6544, -0.4807, 0.8958, -0.4412, 0.6218].into_iter().enumerate() {
        let a = u.f64(&format!("A[{}]", k + 1));
        assert!((a - want).abs() < 1e-4, "A[{}] = {a}, MODEL.md {want}", k + 1);
    }
    let t_total = u.f64("T");
    assert!((t_total - 3.19).abs() < 0.01, "T = {t_total}");
    let n = (4.0 / H).round() as usize;
    for k in 0..n {
        let (st, flags, last) = u.step(k as f64 * H, H);
        assert_eq!(st, fmi3OK, "step {k}: {}", u.last_error());
        assert_eq!(flags, [fmi3False; 3], "no event handling, no termination, no early return");
        assert_eq!(last, k as f64 * H + H, "lastSuccessfulTime is the end of the step");
    }
    assert_eq!(u.f64("time"), (n - 1) as f64 * H + H);
    let psi = u.f64("psi");
    assert!((psi - 3.53).abs() <= 0.05 * 3.53, "psi = {psi} mm");
    assert!((u.f64("x") - D).abs() < 1e-9, "x = {}", u.f64("x"));
    assert!(u.f64("v").abs() < 1e-9);
    assert_eq!(u.f64("u_acc"), 0.0);
    assert_eq!(fmi3Terminate(u.c), fmi3OK);
}

/// The FMI 3.0 and the FMI 2.0 functions drive the same code: stepped alike, every output
/// agrees bit for bit.
#[test]
fn fmi3_and_fmi2_runs_agree_bit_for_bit() {
    let three = Unit::new();
    assert_eq!(three.set_f64("h", 0.05), fmi3OK);
    let n_modes: i32 = 3;
    // SAFETY: one reference (a temporary alive inside the call) and one value `n_modes`, for counts of 1;
    // `three.c` is the live instance `three` owns.
    assert_eq!(unsafe { fmi3SetInt32(three.c, &vr("n_modes"), 1, &n_modes, 1) }, fmi3OK);
    three.initialize();

    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let g = CString::new(guid()).unwrap();
    // SAFETY: the name and `g` are NUL-terminated C strings alive across the call; `callbacks` lives to the
    // end of the test, after fmi2FreeInstance(two), as FMI 2.0 requires.
    let two = unsafe {
        fmi2Instantiate(c"fmi2".as_ptr(), fmi2CoSimulation, g.as_ptr(), ptr::null(), &callbacks, 0, 0)
    };
    assert!(!two.is_null());
    let h = 0.05;
    // SAFETY: one reference (a temporary alive inside each call) and one value, `h` and `n_modes`, for
    // `nvr` = 1 each; `two` is the live instance made above.
    unsafe {
        assert_eq!(fmi2SetReal(two, &vr("h"), 1, &h), fmi2OK);
        assert_eq!(fmi2SetInteger(two, &vr("n_modes"), 1, &n_modes), fmi2OK);
    }
    assert_eq!(fmi2SetupExperiment(two, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(two), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(two), fmi2OK);
    let names =
        ["x", "v", "theta", "theta_dot", "q[1]", "q[3]", "q_dot[2]", "delta", "F_wall", "psi", "vib_amp"];
    let refs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    for k in 0..3000 {
        let t = k as f64 * H;
        assert_eq!(three.step(t, H).0, fmi3OK);
        assert_eq!(fmi2DoStep(two, t, H, fmi2True), fmi2OK);
        if k % 100 == 99 {
            let (mut a, mut b) = (vec![0.0; refs.len()], vec![0.0; refs.len()]);
            // SAFETY: `refs`, `a` and `b` all have `refs.len()` elements and live across the calls;
            // `three.c` and `two` are live instances.
            unsafe {
                assert_eq!(
                    fmi3GetFloat64(three.c, refs.as_ptr(), refs.len(), a.as_mut_ptr(), a.len()),
                    fmi3OK
                );
                assert_eq!(fmi2GetReal(two, refs.as_ptr(), refs.len(), b.as_mut_ptr()), fmi2OK);
            }
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "t = {}", t + H);
        }
    }
    fmi2FreeInstance(two);
}

#[test]
fn a_serialized_state_restores_bit_for_bit_in_a_fresh_instance_and_across_versions() {
    let a = Unit::new();
    assert_eq!(a.set_f64("h", 0.05), fmi3OK);
    a.initialize();
    for k in 0..1200 {
        assert_eq!(a.step(k as f64 * H, H).0, fmi3OK);
    }
    let mut state: fmi3FMUState = ptr::null_mut();
    // SAFETY: `state` is a writable local holding NULL, so the unit makes a new state; `a.c` is the live
    // instance `a` owns.
    assert_eq!(unsafe { fmi3GetFMUState(a.c, &mut state) }, fmi3OK);
    let mut size = 0usize;
    // SAFETY: `size` is a writable local usize and `state` the state `a` just handed out.
    assert_eq!(unsafe { fmi3SerializedFMUStateSize(a.c, state, &mut size) }, fmi3OK);
    let mut blob = vec![0u8; size];
    // SAFETY: `blob` has exactly `size` bytes, the size fmi3SerializedFMUStateSize gave for `state`.
    assert_eq!(unsafe { fmi3SerializeFMUState(a.c, state, blob.as_mut_ptr(), size) }, fmi3OK);
    // a buffer one byte short is refused, naming both sizes
    // SAFETY: `blob` has `size` bytes, so a buffer declared one byte shorter is within it; the unit refuses
    // it before writing.
    assert_eq!(unsafe { fmi3SerializeFMUState(a.c, state, blob.as_mut_ptr(), size - 1) }, fmi3Error);
    assert!(a.last_error().contains(&format!("needs {size}")), "{}", a.last_error());
    assert_eq!(fmi3SetFMUState(a.c, state), fmi3OK, "the error state is left by restoring");
    let run = |u: &Unit| -> Vec<u64> {
        (1200..2500)
            .flat_map(|k| {
                assert_eq!(u.step(k as f64 * H, H).0, fmi3OK, "{}", u.last_error());
                [u.f64("theta").to_bits(), u.f64("q[1]").to_bits(), u.f64("x").to_bits()]
            })
            .collect()
    };
    let first = run(&a);
    // the same instance, restored
    assert_eq!(fmi3SetFMUState(a.c, state), fmi3OK);
    assert_eq!(run(&a), first);
    // SAFETY: `state` holds the state fmi3GetFMUState made for `a.c` above, freed only here.
    assert_eq!(unsafe { fmi3FreeFMUState(a.c, &mut state) }, fmi3OK);
    assert!(state.is_null());
    // a fresh instance: neither parameters nor initialization, the state carries them
    let b = Unit::new();
    let mut restored: fmi3FMUState = ptr::null_mut();
    // SAFETY: `blob` holds `blob.len()` readable bytes and `restored` is a writable local; `b.c` is the
    // live instance `b` owns.
    assert_eq!(unsafe { fmi3DeserializeFMUState(b.c, blob.as_ptr(), blob.len(), &mut restored) }, fmi3OK);
    assert_eq!(fmi3SetFMUState(b.c, restored), fmi3OK, "{}", b.last_error());
    assert_eq!(b.f64("h"), 0.05);
    assert_eq!(run(&b), first);
    // the FMI 2.0 functions read the same blob (one FMU state format for both)
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let g = CString::new(guid()).unwrap();
    // SAFETY: the name and `g` are NUL-terminated C strings alive across the call; `callbacks` lives to the
    // end of the test, after fmi2FreeInstance(two), as FMI 2.0 requires.
    let two = unsafe {
        fmi2Instantiate(c"two".as_ptr(), fmi2CoSimulation, g.as_ptr(), ptr::null(), &callbacks, 0, 0)
    };
    let mut s2: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        // SAFETY: `blob` holds `blob.len()` readable bytes (read as fmi2Byte, the same size) and `s2` is a
        // writable local; `two` is the live instance made above.
        unsafe { fmi2DeSerializeFMUstate(two, blob.as_ptr() as *const i8, blob.len(), &mut s2) },
        fmi2OK
    );
    assert_eq!(fmi2SetFMUstate(two, s2), fmi2OK);
    let mut theta = 0.0;
    assert_eq!(fmi2DoStep(two, 1200.0 * H, H, fmi2True), fmi2OK);
    // SAFETY: one reference (a temporary alive inside the call) and one writable f64 `theta`, for `nvr` =
    // 1; `two` is the live instance made above.
    assert_eq!(unsafe { fmi2GetReal(two, &vr("theta"), 1, &mut theta) }, fmi2OK);
    assert_eq!(theta.to_bits(), first[0]);
    fmi2FreeInstance(two);
}

#[test]
fn wrong_counts_types_and_values_are_errors_naming_them() {
    let u = Unit::new();
    u.enter_init();
    let refs = [vr("n_modes"), vr("n_design")];
    let mut ints = [0i32; 3];
    // nValues != nValueReferences
    // SAFETY: `refs` holds the 2 references counted and `ints` 3 writable values, so the unit may read or
    // write as many as it is told; it refuses the unequal counts before either.
    assert_eq!(unsafe { fmi3GetInt32(u.c, refs.as_ptr(), 2, ints.as_mut_ptr(), 3) }, fmi3Error);
    assert!(u.last_error().contains("nValues = 3") && u.last_error().contains("nValueReferences = 2"));
    // a Float64 call on an Int32 variable names both types
    let mut x = 0.0;
    // SAFETY: one reference (a temporary alive inside the call) and one writable f64 `x`, for counts of 1;
    // `u.c` is the live instance `u` owns.
    assert_eq!(unsafe { fmi3GetFloat64(u.c, &vr("n_modes"), 1, &mut x, 1) }, fmi3Error);
    let e = u.last_error();
    assert!(
        e.starts_with("fmi3GetFloat64:")
            && e.contains("n_modes")
            && e.contains("an Int32")
            && e.contains("Float64"),
        "{e}"
    );
    // a type no variable has (Float32) names the variable's own type
    let mut f = 0f32;
    // SAFETY: one reference (a temporary alive inside the call) and one writable f32 `f`, for counts of 1;
    // `u.c` is the live instance `u` owns.
    assert_eq!(unsafe { fmi3GetFloat32(u.c, &vr("h"), 1, &mut f, 1) }, fmi3Error);
    assert!(u.last_error().contains("h, a Float64, not a Float32"), "{}", u.last_error());
    // an enumeration is an Int64, not an Int32
    // SAFETY: one reference (a temporary alive inside the call) and `ints` with 3 writable values, for
    // counts of 1.
    assert_eq!(unsafe { fmi3GetInt32(u.c, &vr("command"), 1, ints.as_mut_ptr(), 1) }, fmi3Error);
    assert!(u.last_error().contains("Enumeration"), "{}", u.last_error());
    // an unknown value reference
    // SAFETY: one reference (a temporary literal alive inside the call) and one writable f64 `x`, for
    // counts of 1.
    assert_eq!(unsafe { fmi3GetFloat64(u.c, &100_000, 1, &mut x, 1) }, fmi3Error);
    assert!(u.last_error().contains("100000 does not exist"), "{}", u.last_error());
    // leave the error state (every fmi3Error puts the instance there)
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    // a C bool that is neither 0 nor 1
    let b: fmi3Boolean = 2;
    // SAFETY: one reference (a temporary alive inside the call) and one fmi3Boolean byte `b` (the value 2
    // is the point: the unit reads the byte as u8, so no invalid bool arises), for counts of 1.
    assert_eq!(unsafe { fmi3SetBoolean(u.c, &vr("replan"), 1, &b, 1) }, fmi3Error);
    assert!(
        u.last_error().contains("replan = 2") && u.last_error().contains("fmi3True (1)"),
        "{}",
        u.last_error()
    );
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    // an enumeration value beyond 32 bits is no item
    assert_eq!(u.set_enum("command", 1 << 40), fmi3Error);
    assert!(u.last_error().contains("command = 1099511627776"), "{}", u.last_error());
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    // within 32 bits, a value that is no item fails initialization naming the items
    assert_eq!(u.set_enum("command", 99), fmi3OK);
    u.enter_init();
    assert_eq!(fmi3ExitInitializationMode(u.c), fmi3Error);
    assert!(u.last_error().contains("torb"), "{}", u.last_error());
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    // the time is read-only
    assert_eq!(u.set_f64("time", 1.0), fmi3Error);
    assert!(u.last_error().contains("independent variable"), "{}", u.last_error());
}

#[test]
fn null_pointers_are_errors_and_change_nothing() {
    // no instance: the status is all there is
    assert_eq!(do_step_without_instance(), fmi3Error);
    assert_eq!(fmi3EnterInitializationMode(ptr::null_mut(), 0, 0.0, 0.0, 0, 0.0), fmi3Error);
    fmi3FreeInstance(ptr::null_mut());
    let u = Unit::new();
    u.enter_init();
    let mut x = 0.0;
    // SAFETY: a NULL `valueReferences` on purpose with a count of 1, refused before any read; `x` is a
    // writable local.
    assert_eq!(unsafe { fmi3GetFloat64(u.c, ptr::null(), 1, &mut x, 1) }, fmi3Error);
    assert!(u.last_error().contains("argument valueReferences is NULL"), "{}", u.last_error());
    // SAFETY: a NULL `values` on purpose with a count of 1, refused before any write; the reference is a
    // temporary alive inside the call.
    assert_eq!(unsafe { fmi3GetFloat64(u.c, &vr("h"), 1, ptr::null_mut(), 1) }, fmi3Error);
    assert!(u.last_error().contains("argument values is NULL"), "{}", u.last_error());
    // SAFETY: a NULL out-pointer on purpose: the unit refuses it before writing.
    assert_eq!(unsafe { fmi3GetFMUState(u.c, ptr::null_mut()) }, fmi3Error);
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    u.initialize();
    // fmi3DoStep without lastSuccessfulTime: refused before stepping, the time stays
    let (mut e, mut t, mut r) = (0u8, 0u8, 0u8);
    // SAFETY: `lastSuccessfulTime` NULL on purpose, refused before the step; the other three are writable
    // local bytes.
    assert_eq!(unsafe { fmi3DoStep(u.c, 0.0, H, 1, &mut e, &mut t, &mut r, ptr::null_mut()) }, fmi3Error);
    assert!(u.last_error().contains("lastSuccessfulTime is NULL"), "{}", u.last_error());
    assert_eq!(u.f64("time"), 0.0);
}

fn do_step_without_instance() -> fmi3Status {
    let (mut e, mut t, mut r, mut l) = (0u8, 0u8, 0u8, 0.0);
    // SAFETY: a NULL instance on purpose, refused before anything is used; the four out-arguments are
    // writable locals anyway.
    unsafe { fmi3DoStep(ptr::null_mut(), 0.0, H, 1, &mut e, &mut t, &mut r, &mut l) }
}

#[test]
fn calls_outside_co_simulation_without_event_mode_are_errors_with_a_reason() {
    let u = Unit::new();
    u.initialize();
    let c = u.c;
    // the Model Exchange calls: their modes are event and continuous-time mode, which a
    // Co-Simulation instance never enters
    // (fmi3EnterStepMode and fmi3EvaluateDiscreteStates belong to event mode,
    // fmi3ActivateModelPartition to Scheduled Execution's clock activation mode)
    let me_calls: [(&str, &dyn Fn() -> fmi3Status); 6] = [
        ("fmi3EnterEventMode", &|| fmi3EnterEventMode(c)),
        ("fmi3EnterContinuousTimeMode", &|| fmi3EnterContinuousTimeMode(c)),
        ("fmi3SetTime", &|| fmi3SetTime(c, 1.0)),
        ("fmi3EnterStepMode", &|| fmi3EnterStepMode(c)),
        ("fmi3EvaluateDiscreteStates", &|| fmi3EvaluateDiscreteStates(c)),
        ("fmi3ActivateModelPartition", &|| fmi3ActivateModelPartition(c, 0, 0.0)),
    ];
    for (call, f) in me_calls {
        assert_eq!(f(), fmi3Error, "{call}");
        let e = u.last_error();
        assert!(e.starts_with(&format!("{call}: {call} is not allowed in step mode")), "{e}");
        assert_eq!(fmi3Reset(u.c), fmi3OK);
        u.initialize();
    }
    let calls: [(&str, &dyn Fn() -> fmi3Status); 2] = [
        ("fmi3EnterConfigurationMode", &|| fmi3EnterConfigurationMode(c)),
        // SAFETY: every array is NULL with a count of 0, which the unit refuses as an unsupported call
        // without reading any of them; `c` is the live instance `u` owns.
        ("fmi3GetDirectionalDerivative", &|| unsafe {
            fmi3GetDirectionalDerivative(
                c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null_mut(),
                0,
            )
        }),
    ];
    for (call, f) in calls {
        assert_eq!(f(), fmi3Error, "{call}");
        let e = u.last_error();
        assert!(e.starts_with(&format!("{call}: {call} is not supported: ")), "{e}");
        assert_eq!(fmi3Reset(u.c), fmi3OK);
        u.initialize();
    }
    // a call in the wrong state names the states it is allowed in
    assert_eq!(fmi3ExitInitializationMode(u.c), fmi3Error);
    assert!(
        u.last_error().contains("fmi3ExitInitializationMode is not allowed in step mode"),
        "{}",
        u.last_error()
    );
}

#[test]
fn a_fixed_parameter_cannot_change_in_step_mode_but_rtol_can() {
    let u = Unit::new();
    u.initialize();
    assert_eq!(u.set_f64("rtol", 1e-8), fmi3OK, "{}", u.last_error());
    assert_eq!(u.f64("rtol"), 1e-8);
    assert_eq!(u.set_f64("h", 0.05), fmi3Error);
    assert!(
        u.last_error().starts_with("fmi3SetFloat64: h cannot be set after initialization"),
        "{}",
        u.last_error()
    );
}

/// Seeded random FMI 3.0 calls on two instances, as a careless importer makes them: every
/// type's Get and Set with real and made-up value references, counts that agree or not, NULL
/// arrays, C bools outside 0/1, experiments and steps with NaN, ±inf and huge values, the
/// state functions with random blobs, and the calls this FMU does not provide. Checked after
/// every call: the status is fmi3OK, fmi3Discard or fmi3Error (never a crash, a panic
/// reaching the importer, a warning or fmi3Fatal), and every fmi3Error was logged with a
/// message that starts with the function's name. Settings are drawn so that designs stay
/// cheap (the start value of a Float64 parameter or a value initialization must refuse; the
/// commands torb, msic, external; small counts); `tests/fuzz.rs` covers the FMI 2.0 side.
#[test]
fn random_fmi3_calls_are_answered_and_every_error_is_logged() {
    use crane::fmi::variables::{Type, table};
    let calls: usize = std::env::var("FUZZ3_CALLS").ok().and_then(|v| v.parse().ok()).unwrap_or(20_000);
    let mut rng = fastrand::Rng::with_seed(0xf3f3_0003);
    let mut units = [Unit::new(), Unit::new()];
    let vars = table();
    let floats: Vec<&_> = vars.iter().filter(|v| matches!(v.ty(), Type::Real(_))).collect();
    let mut time = [0.0f64; 2];
    // the state each instance should be in: i(nstantiated), (i)n(itialization), s(tep),
    // t(erminated), e(rror), x (not known: after a restore)
    let mut mode = ['i'; 2];
    // the last serialized state and the time of the instance that saved it
    let (mut blob, mut blob_time): (Vec<u8>, f64) = (Vec::new(), 0.0);
    let (mut steps_taken, mut errors, mut restored) = (0usize, 0usize, 0usize);
    for n in 0..calls {
        let which = rng.usize(..2);
        if rng.u16(..500) == 0 {
            // now and then a fresh instance
            units[which] = Unit::new();
            time[which] = 0.0;
            mode[which] = 'i';
        }
        let u = &units[which];
        let c = u.c;
        let before = u.log.lock().unwrap().len();
        // mostly a call that fits the state the instance is in (as the harness reads the
        // statuses), so that runs get to step mode; sometimes any call
        let case = match (rng.u8(..4), mode[which]) {
            (0, _) | (_, 'x') => rng.u8(..24),
            (_, 'i') => [1, 2, 4, 6, 8, 10, 12, 12, 12][rng.usize(..9)],
            (_, 'n') => [0, 1, 3, 5, 7, 9, 14, 14, 14][rng.usize(..9)],
            (_, 's') => [0, 16, 16, 17, 18, 19, 19, 22, 23, 21][rng.usize(..10)],
            (_, _) => [20, 20, 23][rng.usize(..3)],
        };
        // a value reference: mostly a variable of the type the case reads or writes, else any
        // variable's, one in the hole 205..=270, or any number
        let of_type = |t: fn(Type) -> bool, rng: &mut fastrand::Rng| {
            let fitting: Vec<u32> = vars.iter().filter(|v| t(v.ty())).map(|v| v.vr).collect();
            fitting[rng.usize(..fitting.len())]
        };
        let vr = match (rng.u8(..16), case) {
            (0, _) => rng.u32(..),
            (1, _) => 205 + rng.u32(..66),
            (2, _) => vars[rng.usize(..vars.len())].vr,
            (_, 0) => of_type(|t| matches!(t, Type::Real(_)), &mut rng),
            (_, 3 | 4) => of_type(|t| matches!(t, Type::Integer { .. }), &mut rng),
            (_, 5 | 6) => of_type(|t| matches!(t, Type::Enumeration(_)), &mut rng),
            (_, 7 | 8) => of_type(|t| matches!(t, Type::Boolean), &mut rng),
            (_, 9 | 10) => of_type(|t| matches!(t, Type::String), &mut rng),
            _ => vars[rng.usize(..vars.len())].vr,
        };
        let nvr = if rng.u8(..16) == 0 { rng.usize(..3) } else { 1 };
        let nval = if rng.u8(..16) == 0 { rng.usize(..3) } else { nvr };
        let vrs = [vr, vr, vr];
        let vrp = if rng.u8(..30) == 0 { ptr::null() } else { vrs.as_ptr() };
        let mut f = [0.0f64; 3];
        let mut i32s = [0i32; 3];
        let mut i64s = [0i64; 3];
        let mut bools = [0u8; 3];
        let mut other = [0u8; 24];
        let mut strings: [fmi3String; 3] = [ptr::null(); 3];
        let null_values = rng.u8(..30) == 0;
        let weird = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, 0.0, 1e300, -1e-300];
        let (name, status) = match case {
            // SAFETY: `vrp` is NULL (refused) or `vrs` and the values NULL (refused) or `f`, each holding 3
            // elements, and both counts are at most 3 (min(3)); `c` is the live instance `u` owns.
            0 => ("fmi3GetFloat64", unsafe {
                fmi3GetFloat64(
                    c,
                    vrp,
                    nvr.min(3),
                    if null_values { ptr::null_mut() } else { f.as_mut_ptr() },
                    nval.min(3),
                )
            }),
            1 | 2 => {
                // a parameter's own start value (cheap to design) or one initialization refuses
                let v = floats[rng.usize(..floats.len())];
                let x = match (rng.bool(), v.start()) {
                    (true, Some(crane::fmi::variables::Start::Real(x))) => x,
                    _ => weird[rng.usize(..weird.len())],
                };
                f = [x; 3];
                let r = [v.vr; 3];
                // SAFETY: `r` and `f` hold 3 elements each and both counts are at most 3 (min(3)); `c` is
                // the live instance `u` owns.
                ("fmi3SetFloat64", unsafe {
                    fmi3SetFloat64(c, r.as_ptr(), nvr.min(3), f.as_ptr(), nval.min(3))
                })
            }
            // SAFETY: `vrp` is NULL (refused) or `vrs`, and `i32s` holds 3 values; both counts are at most
            // 2, within the arrays.
            3 => ("fmi3GetInt32", unsafe { fmi3GetInt32(c, vrp, nvr, i32s.as_mut_ptr(), nval) }),
            4 => {
                i32s = [rng.i32(-2..4); 3];
                // SAFETY: `vrp` is NULL (refused) or `vrs`, and `i32s` holds 3 values; both counts are at
                // most 2, within the arrays.
                ("fmi3SetInt32", unsafe { fmi3SetInt32(c, vrp, nvr, i32s.as_ptr(), nval) })
            }
            // SAFETY: `vrp` is NULL (refused) or `vrs`, and `i64s` holds 3 values; both counts are at most
            // 2, within the arrays.
            5 => ("fmi3GetInt64", unsafe { fmi3GetInt64(c, vrp, nvr, i64s.as_mut_ptr(), nval) }),
            6 => {
                i64s = [[1, 2, 3, 0, 99, 1 << 40, i64::MIN][rng.usize(..7)]; 3];
                // SAFETY: `vrp` is NULL (refused) or `vrs`, and `i64s` holds 3 values; both counts are at
                // most 2, within the arrays.
                ("fmi3SetInt64", unsafe { fmi3SetInt64(c, vrp, nvr, i64s.as_ptr(), nval) })
            }
            // SAFETY: `vrp` is NULL (refused) or `vrs`, and `bools` holds 3 bytes; both counts are at most
            // 2, within the arrays.
            7 => ("fmi3GetBoolean", unsafe { fmi3GetBoolean(c, vrp, nvr, bools.as_mut_ptr(), nval) }),
            8 => {
                bools = [rng.u8(..4); 3];
                // SAFETY: `vrp` is NULL (refused) or `vrs`, and `bools` holds 3 bytes, read as u8 (not as
                // Rust bool); both counts are at most 2.
                ("fmi3SetBoolean", unsafe { fmi3SetBoolean(c, vrp, nvr, bools.as_ptr(), nval) })
            }
            // SAFETY: `vrp` is NULL (refused) or `vrs`, and `strings` holds 3 writable string slots; both
            // counts are at most 2.
            9 => ("fmi3GetString", unsafe { fmi3GetString(c, vrp, nvr, strings.as_mut_ptr(), nval) }),
            10 => {
                let texts = [c"".as_ptr(), c"nowhere.rhai".as_ptr(), ptr::null()];
                strings = [texts[rng.usize(..3)]; 3];
                // SAFETY: `vrp` is NULL (refused) or `vrs`, and `strings` holds 3 pointers, each NULL
                // (refused) or a NUL-terminated C string literal; both counts are at most 2.
                ("fmi3SetString", unsafe { fmi3SetString(c, vrp, nvr, strings.as_ptr(), nval) })
            }
            11 => match rng.u8(..4) {
                // SAFETY: `vrp` is NULL (refused) or `vrs`; `other` (24 bytes, maybe misaligned for f32) is
                // only passed: no variable is a Float32, so the unit never touches the values.
                0 => ("fmi3GetFloat32", unsafe {
                    fmi3GetFloat32(c, vrp, nvr, other.as_mut_ptr() as *mut f32, nval)
                }),
                // SAFETY: `vrp` is NULL (refused) or `vrs`; `other` (24 bytes, maybe misaligned for u16) is
                // only passed: no variable is a UInt16, so the unit never touches the values.
                1 => ("fmi3SetUInt16", unsafe {
                    fmi3SetUInt16(c, vrp, nvr, other.as_ptr() as *const u16, nval)
                }),
                // SAFETY: `vrp` is NULL (refused) or `vrs`; `other` (24 bytes, maybe misaligned for u64) is
                // only passed: no variable is a UInt64, so the unit never touches the values.
                2 => ("fmi3GetUInt64", unsafe {
                    fmi3GetUInt64(c, vrp, nvr, other.as_mut_ptr() as *mut u64, nval)
                }),
                // SAFETY: `vrp` is NULL (refused) or `vrs`; `other` is only passed: no variable is a clock,
                // so the unit never touches it.
                _ => ("fmi3GetClock", unsafe { fmi3GetClock(c, vrp, nvr, other.as_mut_ptr()) }),
            },
            12 | 13 => {
                let start = if rng.u8(..6) == 0 { weird[rng.usize(..weird.len())] } else { 0.0 };
                let stop = [0.5, 10.0, f64::NAN, -1.0][rng.usize(..4)];
                time[which] = start;
                (
                    "fmi3EnterInitializationMode",
                    fmi3EnterInitializationMode(c, rng.u8(..3), 1e-6, start, rng.u8(..3), stop),
                )
            }
            14 | 15 => ("fmi3ExitInitializationMode", fmi3ExitInitializationMode(c)),
            16..=19 => {
                let h = if rng.u8(..8) == 0 {
                    weird[rng.usize(..weird.len())]
                } else {
                    [1e-3, 0.01, 0.1][rng.usize(..3)]
                };
                let t = if rng.u8(..8) == 0 { rng.f64() } else { time[which] };
                let (st, _, last) = u.step(t, h);
                if st == fmi3OK {
                    assert!(last.is_finite() && last > time[which], "the time moves forward: {last}");
                    time[which] = last;
                    steps_taken += 1;
                }
                ("fmi3DoStep", st)
            }
            20 => ("fmi3Reset", fmi3Reset(c)),
            21 => ("fmi3Terminate", fmi3Terminate(c)),
            22 => {
                let mut s: fmi3FMUState = ptr::null_mut();
                // SAFETY: `s` is a writable local holding NULL, so the unit makes a new state; `c` is the
                // live instance `u` owns.
                let st = unsafe { fmi3GetFMUState(c, &mut s) };
                if st == fmi3OK {
                    let mut size = 0;
                    // SAFETY: `size` is a writable local and `s` the state `c` just handed out.
                    assert_eq!(unsafe { fmi3SerializedFMUStateSize(c, s, &mut size) }, fmi3OK);
                    blob = vec![0; size];
                    // SAFETY: `blob` has exactly `size` bytes, the size fmi3SerializedFMUStateSize gave for
                    // `s`.
                    assert_eq!(unsafe { fmi3SerializeFMUState(c, s, blob.as_mut_ptr(), size) }, fmi3OK);
                    // SAFETY: `s` holds the state fmi3GetFMUState made for `c` above, freed once here.
                    assert_eq!(unsafe { fmi3FreeFMUState(c, &mut s) }, fmi3OK);
                    blob_time = time[which];
                }
                ("fmi3GetFMUState", st)
            }
            _ => {
                // a serialized state, kept, cut or edited, restored
                let mut bytes = blob.clone();
                match rng.u8(..3) {
                    0 if !bytes.is_empty() => bytes.truncate(rng.usize(..bytes.len())),
                    1 if !bytes.is_empty() => {
                        let at = rng.usize(..bytes.len());
                        bytes[at] ^= 1 << rng.u8(..8);
                    }
                    _ => {}
                }
                let mut s: fmi3FMUState = ptr::null_mut();
                // SAFETY: `bytes` holds `bytes.len()` readable bytes and `s` is a writable local holding
                // NULL.
                let st = unsafe { fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut s) };
                if st == fmi3OK {
                    let set = fmi3SetFMUState(c, s);
                    if set == fmi3OK {
                        time[which] = blob_time;
                        restored += 1;
                    }
                    // SAFETY: `s` holds the state fmi3DeserializeFMUState just made for `c`, freed once
                    // here.
                    assert_eq!(unsafe { fmi3FreeFMUState(c, &mut s) }, fmi3OK);
                    ("fmi3SetFMUState", set)
                } else {
                    ("fmi3DeserializeFMUState", st)
                }
            }
        };
        assert!(matches!(status, fmi3OK | fmi3Discard | fmi3Error), "call {n}: {name} returned {status}");
        mode[which] = match (status, name) {
            (fmi3Error, _) => 'e',
            (fmi3OK, "fmi3EnterInitializationMode") => 'n',
            (fmi3OK, "fmi3ExitInitializationMode") => 's',
            (fmi3OK, "fmi3Reset") => 'i',
            (fmi3OK, "fmi3Terminate") => 't',
            (fmi3OK, "fmi3SetFMUState") => 'x',
            _ => mode[which],
        };
        if status == fmi3Error {
            errors += 1;
            if std::env::var_os("FUZZ3_DEBUG").is_some() {
                eprintln!(
                    "E {name} {}",
                    u.log.lock().unwrap().last().map(|x| x.2.clone()).unwrap_or_default()
                );
            }
            let log = u.log.lock().unwrap();
            assert!(log.len() > before, "call {n}: {name} returned fmi3Error and logged nothing");
            let (s, cat, m) = log.last().expect("a message");
            assert!(*s == fmi3Error && cat == "logStatusError", "call {n}: {name}: {m}");
            assert!(m.starts_with(name) || m.starts_with("fmi3"), "call {n}: {name} logged {m:?}");
        }
        if status == fmi3Error && rng.bool() {
            // the importer recovers: back to the instantiated state
            assert_eq!(fmi3Reset(c), fmi3OK);
            time[which] = 0.0;
            mode[which] = 'i';
        }
        // keep the logs short
        let mut log = u.log.lock().unwrap();
        if log.len() > 64 {
            log.clear();
        }
    }
    // the run reached the stepping and the restoring, and the refusals
    println!("{calls} calls: {steps_taken} steps taken, {restored} states restored, {errors} errors");
    assert!(steps_taken > calls / 50 && restored > calls / 1000 && errors > calls / 20);
}

/// A Model Exchange instance of the FMI 3.0 functions, with its log (freed on drop by `Unit`).
fn model_exchange_unit() -> Unit {
    let log = Box::new(Log::default());
    let token = CString::new(instantiation_token()).unwrap();
    let env = &*log as *const Log as *mut c_void;
    // SAFETY: the name and `token` are NUL-terminated C strings alive across the call and `env` the boxed
    // `log`, returned with the instance in the Unit, which frees the instance on drop before its log drops.
    let c = unsafe {
        fmi3InstantiateModelExchange(c"me3".as_ptr(), token.as_ptr(), ptr::null(), 0, 1, env, Some(record))
    };
    assert!(!c.is_null(), "fmi3InstantiateModelExchange: {:?}", log.lock().unwrap());
    Unit { c, log }
}

/// The states of the table: an instance brought there, and the column of the table it is.
#[derive(Clone, Copy, Debug)]
enum At {
    /// Instantiated (column I), a Model Exchange and a Co-Simulation instance.
    InstantiatedMe,
    InstantiatedCs,
    /// Initialization Mode (N).
    InitializationMe,
    InitializationCs,
    /// Event Mode (E), Model Exchange after fmi3ExitInitializationMode.
    Event,
    /// Continuous-Time Mode (C).
    ContinuousTime,
    /// Step Mode (S), Co-Simulation without event mode.
    Step,
    /// Terminated (T) after fmi3Terminate, and after a call that returned fmi3Error.
    TerminatedMe,
    TerminatedCs,
    AfterErrorMe,
    AfterErrorCs,
}

impl At {
    const ALL: [At; 11] = [
        At::InstantiatedMe,
        At::InstantiatedCs,
        At::InitializationMe,
        At::InitializationCs,
        At::Event,
        At::ContinuousTime,
        At::Step,
        At::TerminatedMe,
        At::TerminatedCs,
        At::AfterErrorMe,
        At::AfterErrorCs,
    ];

    fn column(self) -> char {
        match self {
            At::InstantiatedMe | At::InstantiatedCs => 'I',
            At::InitializationMe | At::InitializationCs => 'N',
            At::Event => 'E',
            At::ContinuousTime => 'C',
            At::Step => 'S',
            At::TerminatedMe | At::TerminatedCs | At::AfterErrorMe | At::AfterErrorCs => 'T',
        }
    }

    /// A fresh instance in this state (`command = external`: initialization designs nothing).
    fn unit(self) -> Unit {
        let me = matches!(
            self,
            At::InstantiatedMe
                | At::InitializationMe
                | At::Event
                | At::ContinuousTime
                | At::TerminatedMe
                | At::AfterErrorMe
        );
        let u = if me { model_exchange_unit() } else { Unit::new() };
        assert_eq!(u.set_enum("command", 3), fmi3OK, "{}", u.last_error());
        if matches!(self, At::InstantiatedMe | At::InstantiatedCs) {
            return u;
        }
        u.enter_init();
        if matches!(self, At::InitializationMe | At::InitializationCs) {
            return u;
        }
        assert_eq!(fmi3ExitInitializationMode(u.c), fmi3OK, "{}", u.last_error());
        if me && !matches!(self, At::Event) {
            assert_eq!(fmi3EnterContinuousTimeMode(u.c), fmi3OK, "{}", u.last_error());
        }
        match self {
            At::TerminatedMe | At::TerminatedCs => assert_eq!(fmi3Terminate(u.c), fmi3OK),
            // a value reference no variable has: fmi3Error, and FMI 3.0's Terminated
            At::AfterErrorMe | At::AfterErrorCs => assert_eq!(u.set_f64_vr(100_000, 1.0), fmi3Error),
            _ => {}
        }
        u.log.lock().unwrap().clear();
        u
    }
}

impl Unit {
    fn set_f64_vr(&self, vr: fmi3ValueReference, x: f64) -> fmi3Status {
        // SAFETY: one reference `vr` and one value `x`, locals for counts of 1; `self.c` is this Unit's
        // live instance.
        unsafe { fmi3SetFloat64(self.c, &vr, 1, &x, 1) }
    }
}

/// Calls the FMI 3.0 function `name` on `c` with arguments it accepts where they matter (the
/// start value of a variable of the function's type, buffers for every out-argument).
fn call_fmi3(name: &str, c: fmi3Instance) -> fmi3Status {
    let (h, n_modes, command, replan, maneuver) =
        (vr("h"), vr("n_modes"), vr("command"), vr("replan"), vr("maneuver"));
    let mut f = [0.0f64; 65];
    let (mut i32s, mut i64s, mut b, mut s) = ([0i32; 1], [0i64; 1], [0u8; 1], [ptr::null(); 1]);
    let (mut u8s, mut i8s, mut u16s, mut i16s, mut u32s, mut u64s, mut f32s) =
        ([0u8; 1], [0i8; 1], [0u16; 1], [0i16; 1], [0u32; 1], [0u64; 1], [0f32; 1]);
    let (mut o1, mut o2, mut o3, mut o4, mut o5) = (0u8, 0u8, 0u8, 0u8, 0u8);
    let (mut t, mut size, mut state): (f64, usize, fmi3FMUState) = (0.0, 0, ptr::null_mut());
    let mut binary: [fmi3Binary; 1] = [ptr::null()];
    let zero = 0u32;
    let start = h;
    let x = 0.025;
    // SAFETY: every pointer is NULL with a count of 0, or to a live local holding at least as many elements
    // as the count passed (one for each one-value call, `f` 65 for the continuous states, `u8s` one byte
    // for the 1-byte buffers), of the type the function writes; `c` is the caller's live instance.
    unsafe {
        match name {
            "fmi3SetDebugLogging" => fmi3SetDebugLogging(c, 1, 0, ptr::null()),
            "fmi3EnterInitializationMode" => fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi3ExitInitializationMode" => fmi3ExitInitializationMode(c),
            "fmi3Terminate" => fmi3Terminate(c),
            "fmi3Reset" => fmi3Reset(c),
            "fmi3GetFloat64" => fmi3GetFloat64(c, &start, 1, f.as_mut_ptr(), 1),
            "fmi3GetInt32" => fmi3GetInt32(c, &n_modes, 1, i32s.as_mut_ptr(), 1),
            "fmi3GetInt64" => fmi3GetInt64(c, &command, 1, i64s.as_mut_ptr(), 1),
            "fmi3GetBoolean" => fmi3GetBoolean(c, &replan, 1, b.as_mut_ptr(), 1),
            "fmi3GetString" => fmi3GetString(c, &maneuver, 1, s.as_mut_ptr(), 1),
            "fmi3SetFloat64" => fmi3SetFloat64(c, &start, 1, &x, 1),
            "fmi3SetInt32" => fmi3SetInt32(c, &n_modes, 1, [1].as_ptr(), 1),
            "fmi3SetInt64" => fmi3SetInt64(c, &command, 1, [3].as_ptr(), 1),
            "fmi3SetBoolean" => fmi3SetBoolean(c, &replan, 1, [0].as_ptr(), 1),
            "fmi3SetString" => fmi3SetString(c, &maneuver, 1, [c"".as_ptr()].as_ptr(), 1),
            "fmi3GetFloat32" => fmi3GetFloat32(c, &zero, 1, f32s.as_mut_ptr(), 1),
            "fmi3SetFloat32" => fmi3SetFloat32(c, &zero, 1, f32s.as_ptr(), 1),
            "fmi3GetInt8" => fmi3GetInt8(c, &zero, 1, i8s.as_mut_ptr(), 1),
            "fmi3SetInt8" => fmi3SetInt8(c, &zero, 1, i8s.as_ptr(), 1),
            "fmi3GetUInt8" => fmi3GetUInt8(c, &zero, 1, u8s.as_mut_ptr(), 1),
            "fmi3SetUInt8" => fmi3SetUInt8(c, &zero, 1, u8s.as_ptr(), 1),
            "fmi3GetInt16" => fmi3GetInt16(c, &zero, 1, i16s.as_mut_ptr(), 1),
            "fmi3SetInt16" => fmi3SetInt16(c, &zero, 1, i16s.as_ptr(), 1),
            "fmi3GetUInt16" => fmi3GetUInt16(c, &zero, 1, u16s.as_mut_ptr(), 1),
            "fmi3SetUInt16" => fmi3SetUInt16(c, &zero, 1, u16s.as_ptr(), 1),
            "fmi3GetUInt32" => fmi3GetUInt32(c, &zero, 1, u32s.as_mut_ptr(), 1),
            "fmi3SetUInt32" => fmi3SetUInt32(c, &zero, 1, u32s.as_ptr(), 1),
            "fmi3GetUInt64" => fmi3GetUInt64(c, &zero, 1, u64s.as_mut_ptr(), 1),
            "fmi3SetUInt64" => fmi3SetUInt64(c, &zero, 1, u64s.as_ptr(), 1),
            "fmi3GetBinary" => fmi3GetBinary(c, &zero, 1, &mut size, binary.as_mut_ptr(), 1),
            "fmi3SetBinary" => fmi3SetBinary(c, &zero, 1, &size, binary.as_ptr(), 1),
            "fmi3GetClock" => fmi3GetClock(c, &zero, 1, b.as_mut_ptr()),
            "fmi3SetClock" => fmi3SetClock(c, &zero, 1, b.as_ptr()),
            "fmi3GetNumberOfVariableDependencies" => fmi3GetNumberOfVariableDependencies(c, zero, &mut size),
            "fmi3GetVariableDependencies" => fmi3GetVariableDependencies(
                c,
                zero,
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                0,
            ),
            "fmi3GetFMUState" => {
                let st = fmi3GetFMUState(c, &mut state);
                fmi3FreeFMUState(c, &mut state);
                st
            }
            "fmi3SetFMUState" => fmi3SetFMUState(c, state),
            "fmi3FreeFMUState" => fmi3FreeFMUState(c, &mut state),
            "fmi3SerializedFMUStateSize" => fmi3SerializedFMUStateSize(c, state, &mut size),
            "fmi3SerializeFMUState" => fmi3SerializeFMUState(c, state, u8s.as_mut_ptr(), 1),
            "fmi3DeserializeFMUState" => fmi3DeserializeFMUState(c, u8s.as_ptr(), 1, &mut state),
            "fmi3GetDirectionalDerivative" => fmi3GetDirectionalDerivative(
                c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null_mut(),
                0,
            ),
            "fmi3GetAdjointDerivative" => fmi3GetAdjointDerivative(
                c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null_mut(),
                0,
            ),
            "fmi3EnterConfigurationMode" => fmi3EnterConfigurationMode(c),
            "fmi3ExitConfigurationMode" => fmi3ExitConfigurationMode(c),
            "fmi3GetIntervalDecimal" => fmi3GetIntervalDecimal(c, &zero, 1, f.as_mut_ptr(), ptr::null_mut()),
            "fmi3GetIntervalFraction" => {
                fmi3GetIntervalFraction(c, &zero, 1, u64s.as_mut_ptr(), u64s.as_mut_ptr(), ptr::null_mut())
            }
            "fmi3GetShiftDecimal" => fmi3GetShiftDecimal(c, &zero, 1, f.as_mut_ptr()),
            "fmi3GetShiftFraction" => fmi3GetShiftFraction(c, &zero, 1, u64s.as_mut_ptr(), u64s.as_mut_ptr()),
            "fmi3SetIntervalDecimal" => fmi3SetIntervalDecimal(c, &zero, 1, f.as_ptr()),
            "fmi3SetIntervalFraction" => fmi3SetIntervalFraction(c, &zero, 1, u64s.as_ptr(), u64s.as_ptr()),
            "fmi3SetShiftDecimal" => fmi3SetShiftDecimal(c, &zero, 1, f.as_ptr()),
            "fmi3SetShiftFraction" => fmi3SetShiftFraction(c, &zero, 1, u64s.as_ptr(), u64s.as_ptr()),
            "fmi3EvaluateDiscreteStates" => fmi3EvaluateDiscreteStates(c),
            "fmi3UpdateDiscreteStates" => {
                fmi3UpdateDiscreteStates(c, &mut o1, &mut o2, &mut o3, &mut o4, &mut o5, &mut t)
            }
            "fmi3EnterEventMode" => fmi3EnterEventMode(c),
            "fmi3EnterContinuousTimeMode" => fmi3EnterContinuousTimeMode(c),
            "fmi3CompletedIntegratorStep" => fmi3CompletedIntegratorStep(c, 1, &mut o1, &mut o2),
            "fmi3SetTime" => fmi3SetTime(c, 0.0),
            "fmi3SetContinuousStates" => fmi3SetContinuousStates(c, f.as_ptr(), 65),
            "fmi3GetContinuousStateDerivatives" => fmi3GetContinuousStateDerivatives(c, f.as_mut_ptr(), 65),
            "fmi3GetEventIndicators" => fmi3GetEventIndicators(c, ptr::null_mut(), 0),
            "fmi3GetContinuousStates" => fmi3GetContinuousStates(c, f.as_mut_ptr(), 65),
            "fmi3GetNominalsOfContinuousStates" => fmi3GetNominalsOfContinuousStates(c, f.as_mut_ptr(), 65),
            "fmi3GetNumberOfEventIndicators" => fmi3GetNumberOfEventIndicators(c, &mut size),
            "fmi3GetNumberOfContinuousStates" => fmi3GetNumberOfContinuousStates(c, &mut size),
            "fmi3EnterStepMode" => fmi3EnterStepMode(c),
            "fmi3GetOutputDerivatives" => {
                fmi3GetOutputDerivatives(c, &zero, 1, i32s.as_ptr(), f.as_mut_ptr(), 1)
            }
            "fmi3DoStep" => fmi3DoStep(c, 0.0, H, 1, &mut o1, &mut o2, &mut o3, &mut t),
            "fmi3ActivateModelPartition" => fmi3ActivateModelPartition(c, 0, 0.0),
            other => panic!("no call for {other}"),
        }
    }
}

/// The FMI 3.0.2 state machine, function by function: the states in which the standard
/// allows the function, from each state's "Allowed Function Calls" — §2.3.1 (super state FMU
/// State Settable: every state), §2.3.2 Instantiated (I; its table also lists
/// fmi3Get{VariableType} for the start values), §2.3.3 Initialization Mode (N), §2.3.4 (super
/// state Initialized: event, continuous-time and step mode), §2.3.5 Event Mode (E), §2.3.8
/// Terminated (T, also entered when a call returns fmi3Error, §2.3.1), §3.2.1 Continuous-Time
/// Mode (C, with fmi3SetFloat64 for continuous-time states, fmi-standard #1956), §4.2.1 Step
/// Mode (S; fmi3EnterEventMode only with eventModeUsed, which this FMU refuses). Functions of
/// configuration and reconfiguration mode and of Scheduled Execution's clock activation mode,
/// states this FMU never enters, have no letter. fmi3FreeInstance (every state) is left out:
/// it ends the instance.
const FMI3_STATES: &[(&str, &str)] = &[
    ("fmi3SetDebugLogging", "INECST"),
    ("fmi3EnterInitializationMode", "I"),
    ("fmi3ExitInitializationMode", "N"),
    ("fmi3Terminate", "ECS"),
    ("fmi3Reset", "INECST"),
    ("fmi3GetFloat64", "INECST"),
    ("fmi3GetInt32", "INECST"),
    ("fmi3GetInt64", "INECST"),
    ("fmi3GetBoolean", "INECST"),
    ("fmi3GetString", "INECST"),
    ("fmi3GetFloat32", "INECST"),
    ("fmi3GetInt8", "INECST"),
    ("fmi3GetUInt8", "INECST"),
    ("fmi3GetInt16", "INECST"),
    ("fmi3GetUInt16", "INECST"),
    ("fmi3GetUInt32", "INECST"),
    ("fmi3GetUInt64", "INECST"),
    ("fmi3GetBinary", "INECST"),
    ("fmi3SetFloat64", "INECS"),
    ("fmi3SetFloat32", "INECS"),
    ("fmi3SetInt32", "INES"),
    ("fmi3SetInt64", "INES"),
    ("fmi3SetBoolean", "INES"),
    ("fmi3SetString", "INES"),
    ("fmi3SetInt8", "INES"),
    ("fmi3SetUInt8", "INES"),
    ("fmi3SetInt16", "INES"),
    ("fmi3SetUInt16", "INES"),
    ("fmi3SetUInt32", "INES"),
    ("fmi3SetUInt64", "INES"),
    ("fmi3SetBinary", "INES"),
    ("fmi3GetClock", "E"),
    ("fmi3SetClock", "E"),
    ("fmi3GetNumberOfVariableDependencies", "INECST"),
    ("fmi3GetVariableDependencies", "INECST"),
    ("fmi3GetFMUState", "INECST"),
    ("fmi3SetFMUState", "INECST"),
    ("fmi3FreeFMUState", "INECST"),
    ("fmi3SerializedFMUStateSize", "INECST"),
    ("fmi3SerializeFMUState", "INECST"),
    ("fmi3DeserializeFMUState", "INECST"),
    ("fmi3GetDirectionalDerivative", "NECST"),
    ("fmi3GetAdjointDerivative", "NECST"),
    ("fmi3EnterConfigurationMode", "IES"),
    ("fmi3ExitConfigurationMode", ""),
    ("fmi3GetIntervalDecimal", "NE"),
    ("fmi3GetIntervalFraction", "NE"),
    ("fmi3GetShiftDecimal", "N"),
    ("fmi3GetShiftFraction", "N"),
    ("fmi3SetIntervalDecimal", "N"),
    ("fmi3SetIntervalFraction", "N"),
    ("fmi3SetShiftDecimal", "N"),
    ("fmi3SetShiftFraction", "N"),
    ("fmi3EvaluateDiscreteStates", "E"),
    ("fmi3UpdateDiscreteStates", "E"),
    ("fmi3EnterEventMode", "C"),
    ("fmi3EnterContinuousTimeMode", "E"),
    ("fmi3CompletedIntegratorStep", "C"),
    ("fmi3SetTime", "C"),
    ("fmi3SetContinuousStates", "C"),
    ("fmi3GetContinuousStateDerivatives", "NECT"),
    ("fmi3GetEventIndicators", "NECT"),
    ("fmi3GetContinuousStates", "NECT"),
    ("fmi3GetNominalsOfContinuousStates", "NECT"),
    ("fmi3GetNumberOfEventIndicators", "IE"),
    ("fmi3GetNumberOfContinuousStates", "IE"),
    ("fmi3EnterStepMode", "E"),
    ("fmi3GetOutputDerivatives", "ST"),
    ("fmi3DoStep", "S"),
    ("fmi3ActivateModelPartition", ""),
];

/// Every FMI 3.0 function (but fmi3FreeInstance) called in every state this FMU has:
/// refused with "… is not allowed in …" exactly where [`FMI3_STATES`] says the standard does
/// not allow it. Where it is allowed, the call may still fail for its own reason (a function
/// this FMU does not provide, a Co-Simulation instance asked for Model Exchange's states, a
/// variable of no such type), never for the state.
#[test]
fn every_fmi3_function_is_allowed_exactly_in_the_states_of_the_fmi3_state_machine() {
    assert_eq!(
        FMI3_STATES.len() + 5,
        75,
        "every function but fmi3GetVersion, fmi3Instantiate* and fmi3FreeInstance"
    );
    let mut wrong = Vec::new();
    for &(name, letters) in FMI3_STATES {
        for at in At::ALL {
            let u = at.unit();
            let status = call_fmi3(name, u.c);
            let refused_for_state =
                u.errors().iter().any(|e| e.starts_with(&format!("{name}: {name} is not allowed in ")));
            let allowed = letters.contains(at.column());
            if allowed == refused_for_state || (refused_for_state && status != fmi3Error) {
                wrong.push(format!(
                    "{name} in {at:?}: the standard {} it; got {status} {:?}",
                    if allowed { "allows" } else { "forbids" },
                    u.errors()
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "{} differences from FMI 3.0.2:\n{}", wrong.len(), wrong.join("\n"));
}

/// The messages of an FMI 3.0 instance name FMI 3.0's functions: a stop time before the
/// move's end (the warning of a default MSIC run stopped at 0.1 s, T = 3.0 s), a step past
/// it, a fixed parameter in step mode, an output read before initialization, the live
/// command `target` in Model Exchange, a Model Exchange function on a Co-Simulation
/// instance, a time outside the run, a state set in Co-Simulation and in initialization
/// mode, and a read after a failed initialization. None of them says "fmi2".
#[test]
fn fmi3_messages_name_fmi3_functions_only() {
    let mut all = Vec::new();
    let mut expect = |log: &Log, wanted: &str| {
        let log = log.lock().unwrap();
        let messages: Vec<&str> = log.iter().map(|(.., m)| m.as_str()).collect();
        assert!(messages.iter().any(|m| m.contains(wanted)), "{wanted:?} in {messages:#?}");
        all.extend(messages.iter().map(|m| m.to_string()));
    };
    // the stop time's warning, then the step past it
    let u = Unit::new();
    assert_eq!(fmi3EnterInitializationMode(u.c, fmi3False, 0.0, 0.0, fmi3True, 0.1), fmi3OK);
    assert!(matches!(fmi3ExitInitializationMode(u.c), fmi3OK | fmi3Warning), "{}", u.last_error());
    expect(&u.log, "stop time 0.1 s (fmi3EnterInitializationMode's stopTime) ends before the move does");
    assert!(u.f64("T") > 0.1);
    assert_eq!(u.step(0.0, 0.2).0, fmi3Error);
    expect(&u.log, "goes past the stop time 0.1 s given in fmi3EnterInitializationMode");
    // a fixed parameter after initialization
    let u = Unit::new();
    u.initialize();
    assert_eq!(u.set_f64("h", 0.05), fmi3Error);
    expect(
        &u.log,
        "it is a fixed parameter, set before fmi3ExitInitializationMode (call fmi3Reset to change it)",
    );
    // a state of a Co-Simulation instance
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    u.initialize();
    assert_eq!(u.set_f64("theta", 0.01), fmi3Error);
    expect(
        &u.log,
        "in Model Exchange (fmi3InstantiateModelExchange) it is continuous state 0, which fmi3SetFloat64 sets in event mode or continuous-time mode",
    );
    // an output before initialization
    let u = Unit::new();
    let mut x = 0.0;
    // SAFETY: one reference (a temporary alive inside the call) and one writable f64 `x`, for counts of 1;
    // `u.c` is the live instance `u` owns.
    assert_eq!(unsafe { fmi3GetFloat64(u.c, &vr("theta"), 1, &mut x, 1) }, fmi3Error);
    expect(
        &u.log,
        "theta has no value before initialization: the FMU computes it when initialization ends (fmi3ExitInitializationMode)",
    );
    // a Model Exchange function on a Co-Simulation instance
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    u.enter_init();
    let mut states = [0.0; 65];
    // SAFETY: `states` holds the 65 writable values passed as the count; `u.c` is the live instance `u`
    // owns.
    assert_eq!(unsafe { fmi3GetContinuousStates(u.c, states.as_mut_ptr(), 65) }, fmi3Error);
    expect(&u.log, "(fmi3InstantiateModelExchange creates a Model Exchange instance)");
    // the live command target needs Co-Simulation
    let me = model_exchange_unit();
    assert_eq!(me.set_enum("command", 14), fmi3OK);
    me.enter_init();
    assert_eq!(fmi3ExitInitializationMode(me.c), fmi3Error);
    expect(&me.log, "so they need Co-Simulation (fmi3InstantiateCoSimulation)");
    // after the failed initialization, a read
    // SAFETY: one reference (a temporary alive inside the call) and one writable f64 `x`, for counts of 1;
    // `me.c` is the live instance `me` owns.
    assert_eq!(unsafe { fmi3GetFloat64(me.c, &vr("x"), 1, &mut x, 1) }, fmi3Error);
    expect(
        &me.log,
        "x has no value yet: initialization did not succeed (call fmi3Reset and initialize again)",
    );
    // a state in initialization mode, a time outside the run
    let me = model_exchange_unit();
    assert_eq!(me.set_enum("command", 3), fmi3OK);
    me.enter_init();
    assert_eq!(me.set_f64("q[1]", 1e-3), fmi3Error);
    expect(&me.log, "which FMI 3.0 lets fmi3SetFloat64 set in event mode or continuous-time mode only");
    let me = model_exchange_unit();
    me.initialize();
    assert_eq!(fmi3EnterContinuousTimeMode(me.c), fmi3OK);
    assert_eq!(fmi3SetTime(me.c, f64::INFINITY), fmi3Error);
    expect(&me.log, "fmi3SetTime(inf s) is not allowed");
    let fmi2: Vec<&String> = all.iter().filter(|m| m.contains("fmi2")).collect();
    assert!(fmi2.is_empty(), "FMI 3.0 messages naming FMI 2.0: {fmi2:#?}");
}

/// Model Exchange, FMI 3.0.2 (§2.3.5 and §3.2.1): fmi3SetFloat64 sets a continuous state in
/// event mode and in continuous-time mode, as element k of fmi3SetContinuousStates does; the
/// derivatives follow (der(q[1]) = q_dot[1], der(x) = v, exactly).
#[test]
fn fmi3_model_exchange_sets_a_state_in_event_and_continuous_time_mode() {
    let me = model_exchange_unit();
    assert_eq!(me.set_enum("command", 3), fmi3OK);
    me.initialize();
    assert_eq!(me.set_f64("q_dot[1]", 0.25), fmi3OK, "{}", me.last_error());
    assert_eq!(me.f64("der(q[1])"), 0.25);
    assert_eq!(fmi3EnterContinuousTimeMode(me.c), fmi3OK);
    assert_eq!(me.set_f64("v", 0.75), fmi3OK, "{}", me.last_error());
    assert_eq!(me.f64("der(x)"), 0.75);
    let mut x = [f64::NAN; 65];
    // SAFETY: `x` holds the 65 writable values passed as the count; `me.c` is the live Model Exchange
    // instance `me` owns.
    assert_eq!(unsafe { fmi3GetContinuousStates(me.c, x.as_mut_ptr(), 65) }, fmi3OK);
    assert_eq!((x[32], x[63]), (0.25, 0.75));
}
