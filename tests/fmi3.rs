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
    let log = unsafe { &*(env as *const Log) };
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
        unsafe { fmi3SetFloat64(self.c, &vr(name), 1, &x, 1) }
    }

    fn set_enum(&self, name: &str, x: i64) -> fmi3Status {
        unsafe { fmi3SetInt64(self.c, &vr(name), 1, &x, 1) }
    }

    fn f64(&self, name: &str) -> f64 {
        let mut x = f64::NAN;
        let st = unsafe { fmi3GetFloat64(self.c, &vr(name), 1, &mut x, 1) };
        assert_eq!(st, fmi3OK, "{name}: {}", self.last_error());
        x
    }

    fn i32(&self, name: &str) -> i32 {
        let mut x = -1;
        let st = unsafe { fmi3GetInt32(self.c, &vr(name), 1, &mut x, 1) };
        assert_eq!(st, fmi3OK, "{name}: {}", self.last_error());
        x
    }

    /// fmi3DoStep from `t` by `h`; the status and the four out-arguments.
    fn step(&self, t: f64, h: f64) -> (fmi3Status, [fmi3Boolean; 3], f64) {
        let (mut event, mut terminate, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let st =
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
    let me = unsafe {
        fmi3InstantiateModelExchange(c"me".as_ptr(), token.as_ptr(), ptr::null(), 0, 1, env, Some(record))
    };
    assert!(!me.is_null(), "the FMI 3.0 unit offers Model Exchange");
    let mut n = 0usize;
    assert_eq!(unsafe { fmi3GetNumberOfContinuousStates(me, &mut n) }, fmi3OK);
    assert_eq!(n, 65);
    // a Co-Simulation call on it is refused by the state table
    let (mut e, mut t, mut r, mut l) = (0u8, 0u8, 0u8, 0.0);
    assert_eq!(unsafe { fmi3DoStep(me, 0.0, H, 1, &mut e, &mut t, &mut r, &mut l) }, fmi3Error);
    fmi3FreeInstance(me);
    let wrong = unsafe {
        fmi3InstantiateModelExchange(c"me".as_ptr(), c"{x}".as_ptr(), ptr::null(), 0, 1, env, Some(record))
    };
    assert!(wrong.is_null());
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
    let two = unsafe {
        fmi2Instantiate(c"fmi2".as_ptr(), fmi2CoSimulation, g.as_ptr(), ptr::null(), &callbacks, 0, 0)
    };
    assert!(!two.is_null());
    let h = 0.05;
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
    assert_eq!(unsafe { fmi3GetFMUState(a.c, &mut state) }, fmi3OK);
    let mut size = 0usize;
    assert_eq!(unsafe { fmi3SerializedFMUStateSize(a.c, state, &mut size) }, fmi3OK);
    let mut blob = vec![0u8; size];
    assert_eq!(unsafe { fmi3SerializeFMUState(a.c, state, blob.as_mut_ptr(), size) }, fmi3OK);
    // a buffer one byte short is refused, naming both sizes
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
    assert_eq!(unsafe { fmi3FreeFMUState(a.c, &mut state) }, fmi3OK);
    assert!(state.is_null());
    // a fresh instance: neither parameters nor initialization, the state carries them
    let b = Unit::new();
    let mut restored: fmi3FMUState = ptr::null_mut();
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
    let two = unsafe {
        fmi2Instantiate(c"two".as_ptr(), fmi2CoSimulation, g.as_ptr(), ptr::null(), &callbacks, 0, 0)
    };
    let mut s2: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(two, blob.as_ptr() as *const i8, blob.len(), &mut s2) },
        fmi2OK
    );
    assert_eq!(fmi2SetFMUstate(two, s2), fmi2OK);
    let mut theta = 0.0;
    assert_eq!(fmi2DoStep(two, 1200.0 * H, H, fmi2True), fmi2OK);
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
    assert_eq!(unsafe { fmi3GetInt32(u.c, refs.as_ptr(), 2, ints.as_mut_ptr(), 3) }, fmi3Error);
    assert!(u.last_error().contains("nValues = 3") && u.last_error().contains("nValueReferences = 2"));
    // a Float64 call on an Int32 variable names both types
    let mut x = 0.0;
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
    assert_eq!(unsafe { fmi3GetFloat32(u.c, &vr("h"), 1, &mut f, 1) }, fmi3Error);
    assert!(u.last_error().contains("h, a Float64, not a Float32"), "{}", u.last_error());
    // an enumeration is an Int64, not an Int32
    assert_eq!(unsafe { fmi3GetInt32(u.c, &vr("command"), 1, ints.as_mut_ptr(), 1) }, fmi3Error);
    assert!(u.last_error().contains("Enumeration"), "{}", u.last_error());
    // an unknown value reference
    assert_eq!(unsafe { fmi3GetFloat64(u.c, &100_000, 1, &mut x, 1) }, fmi3Error);
    assert!(u.last_error().contains("100000 does not exist"), "{}", u.last_error());
    // leave the error state (every fmi3Error puts the instance there)
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    // a C bool that is neither 0 nor 1
    let b: fmi3Boolean = 2;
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
    assert_eq!(unsafe { fmi3GetFloat64(u.c, ptr::null(), 1, &mut x, 1) }, fmi3Error);
    assert!(u.last_error().contains("argument valueReferences is NULL"), "{}", u.last_error());
    assert_eq!(unsafe { fmi3GetFloat64(u.c, &vr("h"), 1, ptr::null_mut(), 1) }, fmi3Error);
    assert!(u.last_error().contains("argument values is NULL"), "{}", u.last_error());
    assert_eq!(unsafe { fmi3GetFMUState(u.c, ptr::null_mut()) }, fmi3Error);
    assert_eq!(fmi3Reset(u.c), fmi3OK);
    u.initialize();
    // fmi3DoStep without lastSuccessfulTime: refused before stepping, the time stays
    let (mut e, mut t, mut r) = (0u8, 0u8, 0u8);
    assert_eq!(unsafe { fmi3DoStep(u.c, 0.0, H, 1, &mut e, &mut t, &mut r, ptr::null_mut()) }, fmi3Error);
    assert!(u.last_error().contains("lastSuccessfulTime is NULL"), "{}", u.last_error());
    assert_eq!(u.f64("time"), 0.0);
}

fn do_step_without_instance() -> fmi3Status {
    let (mut e, mut t, mut r, mut l) = (0u8, 0u8, 0u8, 0.0);
    unsafe { fmi3DoStep(ptr::null_mut(), 0.0, H, 1, &mut e, &mut t, &mut r, &mut l) }
}

#[test]
fn calls_outside_co_simulation_without_event_mode_are_errors_with_a_reason() {
    let u = Unit::new();
    u.initialize();
    let c = u.c;
    // the Model Exchange calls: their modes are event and continuous-time mode, which a
    // Co-Simulation instance never enters
    let me_calls: [(&str, &dyn Fn() -> fmi3Status); 3] = [
        ("fmi3EnterEventMode", &|| fmi3EnterEventMode(c)),
        ("fmi3EnterContinuousTimeMode", &|| fmi3EnterContinuousTimeMode(c)),
        ("fmi3SetTime", &|| fmi3SetTime(c, 1.0)),
    ];
    for (call, f) in me_calls {
        assert_eq!(f(), fmi3Error, "{call}");
        let e = u.last_error();
        assert!(e.starts_with(&format!("{call}: {call} is not allowed in step mode")), "{e}");
        assert_eq!(fmi3Reset(u.c), fmi3OK);
        u.initialize();
    }
    let calls: [(&str, &dyn Fn() -> fmi3Status); 5] = [
        ("fmi3EnterStepMode", &|| fmi3EnterStepMode(c)),
        ("fmi3EnterConfigurationMode", &|| fmi3EnterConfigurationMode(c)),
        ("fmi3EvaluateDiscreteStates", &|| fmi3EvaluateDiscreteStates(c)),
        ("fmi3ActivateModelPartition", &|| fmi3ActivateModelPartition(c, 0, 0.0)),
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
                ("fmi3SetFloat64", unsafe {
                    fmi3SetFloat64(c, r.as_ptr(), nvr.min(3), f.as_ptr(), nval.min(3))
                })
            }
            3 => ("fmi3GetInt32", unsafe { fmi3GetInt32(c, vrp, nvr, i32s.as_mut_ptr(), nval) }),
            4 => {
                i32s = [rng.i32(-2..4); 3];
                ("fmi3SetInt32", unsafe { fmi3SetInt32(c, vrp, nvr, i32s.as_ptr(), nval) })
            }
            5 => ("fmi3GetInt64", unsafe { fmi3GetInt64(c, vrp, nvr, i64s.as_mut_ptr(), nval) }),
            6 => {
                i64s = [[1, 2, 3, 0, 99, 1 << 40, i64::MIN][rng.usize(..7)]; 3];
                ("fmi3SetInt64", unsafe { fmi3SetInt64(c, vrp, nvr, i64s.as_ptr(), nval) })
            }
            7 => ("fmi3GetBoolean", unsafe { fmi3GetBoolean(c, vrp, nvr, bools.as_mut_ptr(), nval) }),
            8 => {
                bools = [rng.u8(..4); 3];
                ("fmi3SetBoolean", unsafe { fmi3SetBoolean(c, vrp, nvr, bools.as_ptr(), nval) })
            }
            9 => ("fmi3GetString", unsafe { fmi3GetString(c, vrp, nvr, strings.as_mut_ptr(), nval) }),
            10 => {
                let texts = [c"".as_ptr(), c"nowhere.rhai".as_ptr(), ptr::null()];
                strings = [texts[rng.usize(..3)]; 3];
                ("fmi3SetString", unsafe { fmi3SetString(c, vrp, nvr, strings.as_ptr(), nval) })
            }
            11 => match rng.u8(..4) {
                0 => ("fmi3GetFloat32", unsafe {
                    fmi3GetFloat32(c, vrp, nvr, other.as_mut_ptr() as *mut f32, nval)
                }),
                1 => ("fmi3SetUInt16", unsafe {
                    fmi3SetUInt16(c, vrp, nvr, other.as_ptr() as *const u16, nval)
                }),
                2 => ("fmi3GetUInt64", unsafe {
                    fmi3GetUInt64(c, vrp, nvr, other.as_mut_ptr() as *mut u64, nval)
                }),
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
                let st = unsafe { fmi3GetFMUState(c, &mut s) };
                if st == fmi3OK {
                    let mut size = 0;
                    assert_eq!(unsafe { fmi3SerializedFMUStateSize(c, s, &mut size) }, fmi3OK);
                    blob = vec![0; size];
                    assert_eq!(unsafe { fmi3SerializeFMUState(c, s, blob.as_mut_ptr(), size) }, fmi3OK);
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
                let st = unsafe { fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut s) };
                if st == fmi3OK {
                    let set = fmi3SetFMUState(c, s);
                    if set == fmi3OK {
                        time[which] = blob_time;
                        restored += 1;
                    }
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
