//! The unit's C functions of either FMI version behind one interface, so that a harness
//! written once (the fuzz) drives FMI 2.0 and FMI 3.0 alike. Statuses are FMI 2.0's numbers,
//! which FMI 3.0 shares up to Fatal. Pointers pass through unchanged (NULL included), so that
//! a caller's wrong arguments reach the unit as they are.
//!
//! Where the two versions differ in kind, not only in spelling, the difference is a method:
//! FMI 2.0's fmi2SetupExperiment is FMI 3.0's arguments of fmi3EnterInitializationMode;
//! FMI 2.0's Integer is FMI 3.0's Int32 for integers and Int64 for enumerations;
//! fmi2Boolean is an int, fmi3Boolean a byte.
#![allow(non_upper_case_globals)]
#![allow(dead_code)]

use super::logged::Logged;
use crane::fmi::abi::*;
use crane::fmi::abi3::*;
use crane::fmi::c_types::*;
use crane::fmi::variables::{Type, by_reference};
use std::ffi::c_void;

/// A status, in FMI 2.0's numbers (fmi3Status has the same up to fmi3Fatal).
pub type Status = u32;
/// An FMU state pointer (the same `void *` in both versions).
pub type State = *mut c_void;

/// ME's event update: (status, nextEventTimeDefined, nextEventTime, newDiscreteStatesNeeded).
pub type EventUpdate = (Status, i32, f64, i32);

/// One FMI version's C functions. Every `unsafe fn` passes its pointers to the unit as
/// given: the caller guarantees what the FMI standard asks of an importer for the ones that
/// are not meant to be wrong.
pub trait Version: 'static {
    /// "FMI 2.0" or "FMI 3.0".
    const NAME: &'static str;
    /// FMI 2.0 sets the experiment in its own call (fmi2SetupExperiment, in the instantiated
    /// state); FMI 3.0 in fmi3EnterInitializationMode.
    const SEPARATE_SETUP: bool;
    /// FMI 3.0.2 lets fmi3Get* read values in the instantiated state (§2.3.1, start values);
    /// FMI 2.0 allows its getters only from initialization mode on.
    const GET_WHEN_INSTANTIATED: bool;

    /// A Co-Simulation or Model Exchange instance (None if refused).
    fn instantiate(name: &str, model_exchange: bool, logging_on: bool) -> Option<Logged>;
    fn free_instance(c: *mut c_void);

    /// FMI 2.0: fmi2SetupExperiment; FMI 3.0: fmi3EnterInitializationMode with the experiment.
    fn experiment(
        c: *mut c_void,
        tol_defined: i32,
        tol: f64,
        start: f64,
        stop_defined: i32,
        stop: f64,
    ) -> Status;
    /// Enters initialization mode (FMI 3.0: with no tolerance, start 0, no stop time).
    fn enter_initialization(c: *mut c_void) -> Status;
    fn exit_initialization(c: *mut c_void) -> Status;
    fn terminate(c: *mut c_void) -> Status;
    fn reset(c: *mut c_void) -> Status;
    /// A step from `t` by `h`; FMI 3.0's out-arguments are checked here (no event handling,
    /// no termination, no early return, and the last successful time is where the step ended).
    fn do_step(c: *mut c_void, t: f64, h: f64) -> Status;

    unsafe fn set_real(c: *mut c_void, vrs: *const u32, n: usize, v: *const f64) -> Status;
    unsafe fn get_real(c: *mut c_void, vrs: *const u32, n: usize, v: *mut f64) -> Status;
    /// Integers and enumerations (FMI 3.0: Int64 when every reference is an enumeration's, else
    /// Int32).
    unsafe fn set_integer(c: *mut c_void, vrs: *const u32, n: usize, v: *const i32) -> Status;
    unsafe fn get_integer(c: *mut c_void, vrs: *const u32, n: usize, v: *mut i32) -> Status;
    /// Booleans as FMI 2.0's ints (FMI 3.0: each int cut to its byte).
    unsafe fn set_boolean(c: *mut c_void, vrs: *const u32, n: usize, v: *const i32) -> Status;
    unsafe fn get_boolean(c: *mut c_void, vrs: *const u32, n: usize, v: *mut i32) -> Status;
    unsafe fn set_string(c: *mut c_void, vrs: *const u32, n: usize, v: *const *const i8) -> Status;
    unsafe fn get_string(c: *mut c_void, vrs: *const u32, n: usize, v: *mut *const i8) -> Status;
    unsafe fn set_debug_logging(c: *mut c_void, on: i32, n: usize, cats: *const *const i8) -> Status;

    unsafe fn get_state(c: *mut c_void, s: *mut State) -> Status;
    fn set_state(c: *mut c_void, s: State) -> Status;
    unsafe fn free_state(c: *mut c_void, s: *mut State) -> Status;
    unsafe fn serialized_size(c: *mut c_void, s: State, size: *mut usize) -> Status;
    unsafe fn serialize(c: *mut c_void, s: State, bytes: *mut u8, size: usize) -> Status;
    unsafe fn deserialize(c: *mut c_void, bytes: *const u8, size: usize, s: *mut State) -> Status;

    // Model Exchange
    fn set_time(c: *mut c_void, t: f64) -> Status;
    unsafe fn set_continuous_states(c: *mut c_void, x: *const f64, n: usize) -> Status;
    unsafe fn get_derivatives(c: *mut c_void, dx: *mut f64, n: usize) -> Status;
    unsafe fn get_continuous_states(c: *mut c_void, x: *mut f64, n: usize) -> Status;
    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates, with NULL out-arguments if `null`.
    fn update_discrete_states(c: *mut c_void, null: bool) -> EventUpdate;
    fn enter_event_mode(c: *mut c_void) -> Status;
    fn enter_continuous_time_mode(c: *mut c_void) -> Status;
    /// (status, enterEventMode, terminateSimulation), with NULL out-arguments if `null`.
    fn completed_integrator_step(c: *mut c_void, null: bool) -> (Status, i32, i32);
}

/// FMI 2.0.
pub struct V2;
/// FMI 3.0.
pub struct V3;

impl Version for V2 {
    const NAME: &'static str = "FMI 2.0";
    const SEPARATE_SETUP: bool = true;
    const GET_WHEN_INSTANTIATED: bool = false;

    fn instantiate(name: &str, model_exchange: bool, logging_on: bool) -> Option<Logged> {
        let kind = if model_exchange { fmi2ModelExchange } else { fmi2CoSimulation };
        Logged::try_of(name, kind, logging_on)
    }
    fn free_instance(c: *mut c_void) {
        fmi2FreeInstance(c)
    }
    fn experiment(
        c: *mut c_void,
        tol_defined: i32,
        tol: f64,
        start: f64,
        stop_defined: i32,
        stop: f64,
    ) -> Status {
        fmi2SetupExperiment(c, tol_defined, tol, start, stop_defined, stop)
    }
    fn enter_initialization(c: *mut c_void) -> Status {
        fmi2EnterInitializationMode(c)
    }
    fn exit_initialization(c: *mut c_void) -> Status {
        fmi2ExitInitializationMode(c)
    }
    fn terminate(c: *mut c_void) -> Status {
        fmi2Terminate(c)
    }
    fn reset(c: *mut c_void) -> Status {
        fmi2Reset(c)
    }
    fn do_step(c: *mut c_void, t: f64, h: f64) -> Status {
        fmi2DoStep(c, t, h, fmi2False)
    }
    unsafe fn set_real(c: *mut c_void, vrs: *const u32, n: usize, v: *const f64) -> Status {
        // SAFETY: the pointers go to fmi2SetReal as this fn's caller passed them, and the trait's contract
        // has the caller guarantee what FMI asks of an importer: `vrs` and `v` are NULL or hold `n`
        // references and `n` values (the unit itself refuses the NULLs).
        unsafe { fmi2SetReal(c, vrs, n, v) }
    }
    unsafe fn get_real(c: *mut c_void, vrs: *const u32, n: usize, v: *mut f64) -> Status {
        // SAFETY: the pointers go to fmi2GetReal as this fn's caller passed them, and the trait's contract
        // has the caller guarantee what FMI asks of an importer: `vrs` is NULL or holds `n` references and
        // `v` NULL or `n` writable values (the unit itself refuses the NULLs).
        unsafe { fmi2GetReal(c, vrs, n, v) }
    }
    unsafe fn set_integer(c: *mut c_void, vrs: *const u32, n: usize, v: *const i32) -> Status {
        // SAFETY: the pointers go to fmi2SetInteger as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` and `v` are NULL or hold
        // `n` references and `n` values (the unit itself refuses the NULLs).
        unsafe { fmi2SetInteger(c, vrs, n, v) }
    }
    unsafe fn get_integer(c: *mut c_void, vrs: *const u32, n: usize, v: *mut i32) -> Status {
        // SAFETY: the pointers go to fmi2GetInteger as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` is NULL or holds `n`
        // references and `v` NULL or `n` writable values (the unit itself refuses the NULLs).
        unsafe { fmi2GetInteger(c, vrs, n, v) }
    }
    unsafe fn set_boolean(c: *mut c_void, vrs: *const u32, n: usize, v: *const i32) -> Status {
        // SAFETY: the pointers go to fmi2SetBoolean as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` and `v` are NULL or hold
        // `n` references and `n` values (the unit itself refuses the NULLs).
        unsafe { fmi2SetBoolean(c, vrs, n, v) }
    }
    unsafe fn get_boolean(c: *mut c_void, vrs: *const u32, n: usize, v: *mut i32) -> Status {
        // SAFETY: the pointers go to fmi2GetBoolean as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` is NULL or holds `n`
        // references and `v` NULL or `n` writable values (the unit itself refuses the NULLs).
        unsafe { fmi2GetBoolean(c, vrs, n, v) }
    }
    unsafe fn set_string(c: *mut c_void, vrs: *const u32, n: usize, v: *const *const i8) -> Status {
        // SAFETY: the pointers go to fmi2SetString as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` and `v` are NULL or hold
        // `n` references and `n` NULL or NUL-terminated strings (the unit itself refuses the NULLs).
        unsafe { fmi2SetString(c, vrs, n, v) }
    }
    unsafe fn get_string(c: *mut c_void, vrs: *const u32, n: usize, v: *mut *const i8) -> Status {
        // SAFETY: the pointers go to fmi2GetString as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` is NULL or holds `n`
        // references and `v` NULL or `n` writable string slots (the unit itself refuses the NULLs).
        unsafe { fmi2GetString(c, vrs, n, v) }
    }
    unsafe fn set_debug_logging(c: *mut c_void, on: i32, n: usize, cats: *const *const i8) -> Status {
        // SAFETY: the pointers go to fmi2SetDebugLogging as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `cats` is NULL or holds `n` NULL
        // or NUL-terminated category names (the unit itself refuses the NULLs).
        unsafe { fmi2SetDebugLogging(c, on, n, cats) }
    }
    unsafe fn get_state(c: *mut c_void, s: *mut State) -> Status {
        // SAFETY: the pointers go to fmi2GetFMUstate as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `s` is NULL or points to a
        // writable state variable (the unit itself refuses the NULLs).
        unsafe { fmi2GetFMUstate(c, s) }
    }
    fn set_state(c: *mut c_void, s: State) -> Status {
        fmi2SetFMUstate(c, s)
    }
    unsafe fn free_state(c: *mut c_void, s: *mut State) -> Status {
        // SAFETY: the pointers go to fmi2FreeFMUstate as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `s` is NULL or points to a state
        // variable holding NULL or a state of `c` (the unit itself refuses the NULLs).
        unsafe { fmi2FreeFMUstate(c, s) }
    }
    unsafe fn serialized_size(c: *mut c_void, s: State, size: *mut usize) -> Status {
        // SAFETY: the pointers go to fmi2SerializedFMUstateSize as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `size` is NULL or points
        // to a writable usize (the unit itself refuses the NULLs).
        unsafe { fmi2SerializedFMUstateSize(c, s, size) }
    }
    unsafe fn serialize(c: *mut c_void, s: State, bytes: *mut u8, size: usize) -> Status {
        // SAFETY: the pointers go to fmi2SerializeFMUstate as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `bytes` is NULL or holds `size`
        // writable bytes (the unit itself refuses the NULLs).
        unsafe { fmi2SerializeFMUstate(c, s, bytes as *mut fmi2Byte, size) }
    }
    unsafe fn deserialize(c: *mut c_void, bytes: *const u8, size: usize, s: *mut State) -> Status {
        // SAFETY: the pointers go to fmi2DeSerializeFMUstate as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `bytes` is NULL or holds
        // `size` readable bytes and `s` NULL or a writable state variable (the unit itself refuses the
        // NULLs).
        unsafe { fmi2DeSerializeFMUstate(c, bytes as *const fmi2Byte, size, s) }
    }
    fn set_time(c: *mut c_void, t: f64) -> Status {
        fmi2SetTime(c, t)
    }
    unsafe fn set_continuous_states(c: *mut c_void, x: *const f64, n: usize) -> Status {
        // SAFETY: the pointers go to fmi2SetContinuousStates as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `x` is NULL or holds `n`
        // values (the unit itself refuses the NULLs).
        unsafe { fmi2SetContinuousStates(c, x, n) }
    }
    unsafe fn get_derivatives(c: *mut c_void, dx: *mut f64, n: usize) -> Status {
        // SAFETY: the pointers go to fmi2GetDerivatives as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `dx` is NULL or holds `n`
        // writable values (the unit itself refuses the NULLs).
        unsafe { fmi2GetDerivatives(c, dx, n) }
    }
    unsafe fn get_continuous_states(c: *mut c_void, x: *mut f64, n: usize) -> Status {
        // SAFETY: the pointers go to fmi2GetContinuousStates as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `x` is NULL or holds `n`
        // writable values (the unit itself refuses the NULLs).
        unsafe { fmi2GetContinuousStates(c, x, n) }
    }
    fn update_discrete_states(c: *mut c_void, null: bool) -> EventUpdate {
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: 7,
            terminateSimulation: 7,
            nominalsOfContinuousStatesChanged: 7,
            valuesOfContinuousStatesChanged: 7,
            nextEventTimeDefined: 7,
            nextEventTime: f64::NAN,
        };
        let p = if null { std::ptr::null_mut() } else { &mut info as *mut fmi2EventInfo };
        // SAFETY: `p` is NULL or points to the local event info.
        let st = unsafe { fmi2NewDiscreteStates(c, p) };
        (st, info.nextEventTimeDefined, info.nextEventTime, info.newDiscreteStatesNeeded)
    }
    fn enter_event_mode(c: *mut c_void) -> Status {
        fmi2EnterEventMode(c)
    }
    fn enter_continuous_time_mode(c: *mut c_void) -> Status {
        fmi2EnterContinuousTimeMode(c)
    }
    fn completed_integrator_step(c: *mut c_void, null: bool) -> (Status, i32, i32) {
        let (mut e, mut term) = (7, 7);
        let (pe, pt) = if null {
            (std::ptr::null_mut(), std::ptr::null_mut())
        } else {
            (&mut e as *mut fmi2Boolean, &mut term as *mut fmi2Boolean)
        };
        // SAFETY: NULL or the two locals.
        let st = unsafe { fmi2CompletedIntegratorStep(c, fmi2True, pe, pt) };
        (st, e, term)
    }
}

/// Whether every one of the `n` references at `vrs` is an enumeration's (FMI 3.0's Int64).
unsafe fn all_enumerations(vrs: *const u32, n: usize) -> bool {
    if vrs.is_null() || n == 0 {
        return false;
    }
    // SAFETY: the caller passes `n` readable references.
    let refs = unsafe { std::slice::from_raw_parts(vrs, n) };
    refs.iter().all(|&r| by_reference(r).is_some_and(|v| matches!(v.ty(), Type::Enumeration(_))))
}

/// `n` values at `v` converted (NULL stays NULL: the unit must refuse it).
unsafe fn converted<A: Copy, B>(v: *const A, n: usize, f: impl Fn(A) -> B) -> Option<Vec<B>> {
    // SAFETY: the caller passes NULL or `n` readable values.
    (!v.is_null()).then(|| unsafe { std::slice::from_raw_parts(v, n) }.iter().map(|&x| f(x)).collect())
}

impl Version for V3 {
    const NAME: &'static str = "FMI 3.0";
    const SEPARATE_SETUP: bool = false;
    const GET_WHEN_INSTANTIATED: bool = true;

    fn instantiate(name: &str, model_exchange: bool, logging_on: bool) -> Option<Logged> {
        Logged::fmi3(name, model_exchange, logging_on)
    }
    fn free_instance(c: *mut c_void) {
        fmi3FreeInstance(c)
    }
    fn experiment(
        c: *mut c_void,
        tol_defined: i32,
        tol: f64,
        start: f64,
        stop_defined: i32,
        stop: f64,
    ) -> Status {
        fmi3EnterInitializationMode(c, tol_defined as u8, tol, start, stop_defined as u8, stop)
    }
    fn enter_initialization(c: *mut c_void) -> Status {
        fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0)
    }
    fn exit_initialization(c: *mut c_void) -> Status {
        fmi3ExitInitializationMode(c)
    }
    fn terminate(c: *mut c_void) -> Status {
        fmi3Terminate(c)
    }
    fn reset(c: *mut c_void) -> Status {
        fmi3Reset(c)
    }
    fn do_step(c: *mut c_void, t: f64, h: f64) -> Status {
        let (mut event, mut terminate, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        // SAFETY: the four out-arguments are locals.
        let st = unsafe { fmi3DoStep(c, t, h, fmi3False, &mut event, &mut terminate, &mut early, &mut last) };
        if st == fmi3OK || st == fmi3Warning {
            assert_eq!(
                (event, terminate, early),
                (fmi3False, fmi3False, fmi3False),
                "fmi3DoStep({t}, {h}): no event mode, no termination, no early return"
            );
            assert!(last.is_finite(), "fmi3DoStep({t}, {h}): lastSuccessfulTime {last}");
        }
        st
    }
    unsafe fn set_real(c: *mut c_void, vrs: *const u32, n: usize, v: *const f64) -> Status {
        // SAFETY: the pointers go to fmi3SetFloat64 as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` and `v` are NULL or hold
        // `n` references and `n` values (the unit itself refuses the NULLs).
        unsafe { fmi3SetFloat64(c, vrs, n, v, n) }
    }
    unsafe fn get_real(c: *mut c_void, vrs: *const u32, n: usize, v: *mut f64) -> Status {
        // SAFETY: the pointers go to fmi3GetFloat64 as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` is NULL or holds `n`
        // references and `v` NULL or `n` writable values (the unit itself refuses the NULLs).
        unsafe { fmi3GetFloat64(c, vrs, n, v, n) }
    }
    unsafe fn set_integer(c: *mut c_void, vrs: *const u32, n: usize, v: *const i32) -> Status {
        // SAFETY: the trait's contract has this fn's caller guarantee what FMI asks of an importer: `vrs`
        // and `v` are NULL or hold `n` references and `n` values; converted() reads the `n` values only
        // when `v` is not NULL, and all_enumerations the `n` references only when `vrs` is not NULL.
        unsafe {
            if all_enumerations(vrs, n) {
                let wide = converted(v, n, i64::from);
                fmi3SetInt64(c, vrs, n, wide.as_ref().map_or(std::ptr::null(), |w| w.as_ptr()), n)
            } else {
                fmi3SetInt32(c, vrs, n, v, n)
            }
        }
    }
    unsafe fn get_integer(c: *mut c_void, vrs: *const u32, n: usize, v: *mut i32) -> Status {
        // SAFETY: the trait's contract has this fn's caller guarantee what FMI asks of an importer: `vrs`
        // is NULL or holds `n` references and `v` NULL or `n` writable values; the `n` values are written
        // through `v` only when it is not NULL, from `wide` of length `n`.
        unsafe {
            if all_enumerations(vrs, n) && !v.is_null() {
                let mut wide = vec![0i64; n];
                let st = fmi3GetInt64(c, vrs, n, wide.as_mut_ptr(), n);
                for (k, w) in wide.iter().enumerate() {
                    // enumeration items are small: the cut is exact
                    *v.add(k) = *w as i32;
                }
                st
            } else {
                fmi3GetInt32(c, vrs, n, v, n)
            }
        }
    }
    unsafe fn set_boolean(c: *mut c_void, vrs: *const u32, n: usize, v: *const i32) -> Status {
        // SAFETY: the trait's contract has this fn's caller guarantee what FMI asks of an importer: `vrs`
        // and `v` are NULL or hold `n` references and `n` values; converted() reads the `n` values only
        // when `v` is not NULL.
        unsafe {
            let bytes = converted(v, n, |x| x as u8);
            fmi3SetBoolean(c, vrs, n, bytes.as_ref().map_or(std::ptr::null(), |b| b.as_ptr()), n)
        }
    }
    unsafe fn get_boolean(c: *mut c_void, vrs: *const u32, n: usize, v: *mut i32) -> Status {
        // SAFETY: the trait's contract has this fn's caller guarantee what FMI asks of an importer: `vrs`
        // is NULL or holds `n` references and `v` NULL or `n` writable values; the `n` values are written
        // through `v` only when it is not NULL (checked first), from `bytes` of length `n`.
        unsafe {
            if v.is_null() {
                return fmi3GetBoolean(c, vrs, n, std::ptr::null_mut(), n);
            }
            let mut bytes = vec![0u8; n];
            let st = fmi3GetBoolean(c, vrs, n, bytes.as_mut_ptr(), n);
            for (k, b) in bytes.iter().enumerate() {
                *v.add(k) = i32::from(*b);
            }
            st
        }
    }
    unsafe fn set_string(c: *mut c_void, vrs: *const u32, n: usize, v: *const *const i8) -> Status {
        // SAFETY: the pointers go to fmi3SetString as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` and `v` are NULL or hold
        // `n` references and `n` NULL or NUL-terminated strings (the unit itself refuses the NULLs).
        unsafe { fmi3SetString(c, vrs, n, v, n) }
    }
    unsafe fn get_string(c: *mut c_void, vrs: *const u32, n: usize, v: *mut *const i8) -> Status {
        // SAFETY: the pointers go to fmi3GetString as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `vrs` is NULL or holds `n`
        // references and `v` NULL or `n` writable string slots (the unit itself refuses the NULLs).
        unsafe { fmi3GetString(c, vrs, n, v, n) }
    }
    unsafe fn set_debug_logging(c: *mut c_void, on: i32, n: usize, cats: *const *const i8) -> Status {
        // SAFETY: the pointers go to fmi3SetDebugLogging as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `cats` is NULL or holds `n` NULL
        // or NUL-terminated category names (the unit itself refuses the NULLs).
        unsafe { fmi3SetDebugLogging(c, on as u8, n, cats) }
    }
    unsafe fn get_state(c: *mut c_void, s: *mut State) -> Status {
        // SAFETY: the pointers go to fmi3GetFMUState as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `s` is NULL or points to a
        // writable state variable (the unit itself refuses the NULLs).
        unsafe { fmi3GetFMUState(c, s) }
    }
    fn set_state(c: *mut c_void, s: State) -> Status {
        fmi3SetFMUState(c, s)
    }
    unsafe fn free_state(c: *mut c_void, s: *mut State) -> Status {
        // SAFETY: the pointers go to fmi3FreeFMUState as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `s` is NULL or points to a state
        // variable holding NULL or a state of `c` (the unit itself refuses the NULLs).
        unsafe { fmi3FreeFMUState(c, s) }
    }
    unsafe fn serialized_size(c: *mut c_void, s: State, size: *mut usize) -> Status {
        // SAFETY: the pointers go to fmi3SerializedFMUStateSize as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `size` is NULL or points
        // to a writable usize (the unit itself refuses the NULLs).
        unsafe { fmi3SerializedFMUStateSize(c, s, size) }
    }
    unsafe fn serialize(c: *mut c_void, s: State, bytes: *mut u8, size: usize) -> Status {
        // SAFETY: the pointers go to fmi3SerializeFMUState as this fn's caller passed them, and the trait's
        // contract has the caller guarantee what FMI asks of an importer: `bytes` is NULL or holds `size`
        // writable bytes (the unit itself refuses the NULLs).
        unsafe { fmi3SerializeFMUState(c, s, bytes, size) }
    }
    unsafe fn deserialize(c: *mut c_void, bytes: *const u8, size: usize, s: *mut State) -> Status {
        // SAFETY: the pointers go to fmi3DeserializeFMUState as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `bytes` is NULL or holds
        // `size` readable bytes and `s` NULL or a writable state variable (the unit itself refuses the
        // NULLs).
        unsafe { fmi3DeserializeFMUState(c, bytes, size, s) }
    }
    fn set_time(c: *mut c_void, t: f64) -> Status {
        fmi3SetTime(c, t)
    }
    unsafe fn set_continuous_states(c: *mut c_void, x: *const f64, n: usize) -> Status {
        // SAFETY: the pointers go to fmi3SetContinuousStates as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `x` is NULL or holds `n`
        // values (the unit itself refuses the NULLs).
        unsafe { fmi3SetContinuousStates(c, x, n) }
    }
    unsafe fn get_derivatives(c: *mut c_void, dx: *mut f64, n: usize) -> Status {
        // SAFETY: the pointers go to fmi3GetContinuousStateDerivatives as this fn's caller passed them, and
        // the trait's contract has the caller guarantee what FMI asks of an importer: `dx` is NULL or holds
        // `n` writable values (the unit itself refuses the NULLs).
        unsafe { fmi3GetContinuousStateDerivatives(c, dx, n) }
    }
    unsafe fn get_continuous_states(c: *mut c_void, x: *mut f64, n: usize) -> Status {
        // SAFETY: the pointers go to fmi3GetContinuousStates as this fn's caller passed them, and the
        // trait's contract has the caller guarantee what FMI asks of an importer: `x` is NULL or holds `n`
        // writable values (the unit itself refuses the NULLs).
        unsafe { fmi3GetContinuousStates(c, x, n) }
    }
    fn update_discrete_states(c: *mut c_void, null: bool) -> EventUpdate {
        let mut flags = [7u8; 5];
        let mut next = f64::NAN;
        let [a, b, cc, d, e] = &mut flags;
        let p = |f: &mut u8| if null { std::ptr::null_mut() } else { f as *mut u8 };
        let (pa, pb, pc, pd, pe) = (p(a), p(b), p(cc), p(d), p(e));
        let pn = if null { std::ptr::null_mut() } else { &mut next as *mut f64 };
        // SAFETY: NULL or locals.
        let st = unsafe { fmi3UpdateDiscreteStates(c, pa, pb, pc, pd, pe, pn) };
        (st, i32::from(flags[4]), next, i32::from(flags[0]))
    }
    fn enter_event_mode(c: *mut c_void) -> Status {
        fmi3EnterEventMode(c)
    }
    fn enter_continuous_time_mode(c: *mut c_void) -> Status {
        fmi3EnterContinuousTimeMode(c)
    }
    fn completed_integrator_step(c: *mut c_void, null: bool) -> (Status, i32, i32) {
        let (mut e, mut term) = (7u8, 7u8);
        let (pe, pt) = if null {
            (std::ptr::null_mut(), std::ptr::null_mut())
        } else {
            (&mut e as *mut u8, &mut term as *mut u8)
        };
        // SAFETY: NULL or the two locals.
        let st = unsafe { fmi3CompletedIntegratorStep(c, fmi3True, pe, pt) };
        (st, i32::from(e), i32::from(term))
    }
}
