//! The FMI 2.0 C functions, all 44 of them (common, Co-Simulation and the
//! Model Exchange ones, which FMPy resolves when it loads the library
//! whatever the capability flags say). Every body is a thin translation of C
//! arguments into Rust slices and strings, run through the one boundary
//! (`super::boundary`); the work is in [`super::instance::Instance`].
//!
//! C enums (`fmi2Status`, `fmi2Type`, `fmi2StatusKind`) are taken and
//! returned as `c_uint`, so that no value an importer passes is undefined
//! behaviour. Functions this FMU does not provide return fmi2Error and log
//! why. The header `include/crane.h` is generated from this file by cbindgen.

#![allow(non_snake_case, non_upper_case_globals)]

use super::boundary::{guard, outside, release};
use super::c_types::*;
use super::description;
use super::error::FmuError;
use super::instance::{Instance, Interface};
use super::logger::Logger;
use super::state_machine::Call;
use std::ffi::{CStr, c_char};
use std::ptr;

/// A slice over a C array of `n` values (empty when `n` is 0, whatever `p` is).
///
/// # Safety
/// `p` is NULL or points to `n` initialized values that stay valid, and are not written through another
/// pointer, for `'a` (in practice: for the FMI call that passed them).
pub(super) unsafe fn slice<'a, T>(p: *const T, n: usize, name: &'static str) -> Result<&'a [T], FmuError> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(FmuError::Null(name))
    } else {
        // SAFETY: the importer passes an array of `n` elements, per the FMI signature.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice over a C array of `n` values.
///
/// # Safety
/// `p` is NULL or points to `n` values the importer gave for writing, which stay valid and are not
/// accessed through another pointer for `'a`.
pub(super) unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    name: &'static str,
) -> Result<&'a mut [T], FmuError> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(FmuError::Null(name))
    } else {
        // SAFETY: as for `slice`, and the importer gives the array for writing.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A C string as `&str` (None for NULL or invalid UTF-8).
///
/// # Safety
/// `s` is NULL or a NUL-terminated string that stays valid and unchanged for `'a`.
pub(super) unsafe fn text<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        // SAFETY: a non-null fmi2String is NUL-terminated, per the FMI contract.
        unsafe { CStr::from_ptr(s) }.to_str().ok()
    }
}

/// A resource location given as a C string: "" for NULL (no resources), refused when it is
/// not UTF-8 (a path this unit cannot name), never read as "" in its place.
///
/// # Safety
/// `s` is NULL or a NUL-terminated string, as the FMI contract requires of the importer.
pub(super) unsafe fn resource_text<'a>(s: *const c_char, what: &str) -> Result<&'a str, FmuError> {
    if s.is_null() {
        return Ok("");
    }
    // SAFETY: non-null, so NUL-terminated per the FMI contract (the caller's guarantee)
    unsafe { text(s) }
        .ok_or_else(|| FmuError::Instantiate(format!("{what} is not UTF-8: give the path in UTF-8")))
}

/// Writes `value` through `out`.
///
/// # Safety
/// `out` is NULL or points to memory the importer gave for writing one `T`.
pub(super) unsafe fn write<T>(out: *mut T, value: T, name: &'static str) -> Result<(), FmuError> {
    if out.is_null() {
        return Err(FmuError::Null(name));
    }
    // SAFETY: non-null output pointer given by the importer for writing one value.
    unsafe { out.write(value) };
    Ok(())
}

fn unsupported(call: Call, why: &'static str) -> Result<(), FmuError> {
    Err(FmuError::Unsupported { call, why })
}

// ---------------------------------------------------------------------------------------------
// Inquire version numbers, instantiate, free, logging
// ---------------------------------------------------------------------------------------------

/// Returns "default": the types of fmi2TypesPlatform.h are used unchanged.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    outside(c"default".as_ptr(), || c"default".as_ptr())
}

/// Returns "2.0", the FMI version of this FMU's functions.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    outside(c"2.0".as_ptr(), || c"2.0".as_ptr())
}

/// Creates an instance. Returns NULL (and logs why through `functions->logger`) when the
/// GUID is not this binary's, when `fmuType` is neither fmi2ModelExchange nor fmi2CoSimulation, or when
/// `instanceName` or `functions` is NULL. The callback struct is copied.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `instanceName` is NULL or a NUL-terminated string;
/// `fmuGUID` is NULL or a NUL-terminated string; `fmuResourceLocation` is NULL or a NUL-terminated
/// string; `functions` is NULL or points to the importer's callback functions, whose logger stays
/// callable with its componentEnvironment until fmi2FreeInstance (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = visible;
    outside(ptr::null_mut(), || {
        // SAFETY: the importer passes valid pointers or NULL, per the FMI contract.
        let functions = unsafe { functions.as_ref() }.copied();
        // SAFETY: `instanceName` is NULL (text gives None, refused below) or a NUL-terminated fmi2String,
        // FMI 2.0 §2.1.5; it is read before this call returns.
        let name = unsafe { text(instanceName) };
        let logger = Logger::new(functions.as_ref(), name.unwrap_or(""), loggingOn != fmi2False);
        let checks = || -> Result<&str, FmuError> {
            if functions.is_none() {
                return Err(FmuError::Null("functions"));
            }
            if name.is_none() {
                return Err(FmuError::Instantiate("instanceName is NULL or not UTF-8".into()));
            }
            if fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange {
                return Err(FmuError::Instantiate(format!(
                    "fmuType = {fmuType} is not allowed: it must be fmi2ModelExchange (0) or \
                     fmi2CoSimulation (1)"
                )));
            }
            // SAFETY: `fmuGUID` is NULL (None, refused as a mismatch) or the NUL-terminated GUID string the
            // importer read from modelDescription.xml (FMI 2.0 §2.1.5).
            let given = unsafe { text(fmuGUID) };
            if given != Some(description::guid()) {
                return Err(FmuError::Instantiate(format!(
                    "GUID {} does not match this binary's {}: modelDescription.xml and \
                     binaries/linux64/crane.so come from different builds",
                    given.unwrap_or("(NULL)"),
                    description::guid()
                )));
            }
            // SAFETY: NULL or NUL-terminated, per the FMI contract
            unsafe { resource_text(fmuResourceLocation, "fmuResourceLocation") }
        };
        match checks() {
            Ok(resources) => {
                let interface = if fmuType == fmi2ModelExchange {
                    Interface::ModelExchange
                } else {
                    Interface::CoSimulation
                };
                let inst = Instance::new(name.unwrap_or(""), resources, logger, interface);
                inst.logger.event(|| format!("instantiated, resources at {resources:?}"));
                Box::into_raw(Box::new(inst)) as fmi2Component
            }
            Err(e) => {
                logger.log(super::logger::Category::StatusError, &format!("fmi2Instantiate: {e}"));
                ptr::null_mut()
            }
        }
    })
}

/// Frees the instance and every FMU state it still holds. `c` may be NULL.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    release(c)
}

/// Switches debug logging: with `nCategories` = 0 for every category, else for the ones named
/// (logEvents, logStatusDiscard, logStatusError). Error messages are always sent.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `categories` is NULL or holds `nCategories`
/// strings, each NULL or NUL-terminated; `c` is NULL or an instance this library returned and has not
/// freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guard(c, Call::SetDebugLogging, |inst| {
        // SAFETY: FMI 2.0 §2.1.5: `categories` holds `nCategories` fmi2Strings (slice refuses NULL for a
        // non-zero count); they are only read during this call.
        let raw = unsafe { slice(categories, nCategories, "categories") }?;
        let mut names = Vec::with_capacity(raw.len());
        for &p in raw {
            // SAFETY: each element of the importer's `categories` array is NULL (refused) or a
            // NUL-terminated category name, FMI 2.0 §2.1.5.
            names.push(unsafe { text(p) }.ok_or(FmuError::Null("categories[i]"))?);
        }
        inst.logger.set_debug_logging(loggingOn != fmi2False, &names)
    })
}

// ---------------------------------------------------------------------------------------------
// Enter and exit initialization mode, terminate and reset
// ---------------------------------------------------------------------------------------------

/// Sets the start time (the command starts there) and the stop time (no step may pass it).
/// A tolerance given here is not used: the parameter `rtol` sets the integrator's.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    guard(c, Call::SetupExperiment, |inst| {
        inst.setup_experiment(
            (toleranceDefined != fmi2False).then_some(tolerance),
            startTime,
            (stopTimeDefined != fmi2False).then_some(stopTime),
        )
    })
}

/// Enters initialization mode.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(c, Call::EnterInitializationMode, Instance::enter_initialization_mode)
}

/// Validates the parameters, designs the command and starts the simulation. Bad parameters
/// or an infeasible design return fmi2Error with a message naming the parameter, its value
/// and the limit.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(c, Call::ExitInitializationMode, Instance::exit_initialization_mode)
}

/// Ends the run; the final values stay readable.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guard(c, Call::Terminate, Instance::terminate)
}

/// Back to the instantiated state with every variable at its start value.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guard(c, Call::Reset, Instance::reset)
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------------

/// Reads Real variables (parameters, the input, outputs, calculated parameters).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` writable `fmi2Real`; `c` is NULL or an instance
/// this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Call::GetReal, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2Real for the results, not
        // aliased by `vr` (another type) and written during this call only.
        let value = unsafe { slice_mut(value, nvr, "value") }?;
        inst.get_real(vr, value)
    })
}

/// Reads Integer and Enumeration variables.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` writable `fmi2Integer`; `c` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, Call::GetInteger, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2Integer for the results,
        // written during this call only.
        let value = unsafe { slice_mut(value, nvr, "value") }?;
        inst.get_integer(vr, value)
    })
}

/// Reads Boolean variables.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` writable `fmi2Boolean`; `c` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, Call::GetBoolean, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2Boolean for the results,
        // written during this call only.
        let value = unsafe { slice_mut(value, nvr, "value") }?;
        for (r, v) in vr.iter().zip(value.iter_mut()) {
            let mut b = [false];
            inst.get_boolean(std::slice::from_ref(r), &mut b)?;
            *v = if b[0] { fmi2True } else { fmi2False };
        }
        Ok(())
    })
}

/// Reads String parameters (`maneuver`); the strings stay valid until the next call of the instance.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` writable `fmi2String`; `c` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    guard(c, Call::GetString, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2String slots, written during
        // this call only (the strings written stay the instance's).
        let value = unsafe { slice_mut(value, nvr, "value") }?;
        let strings = inst.get_string(vr)?;
        for (v, s) in value.iter_mut().zip(strings) {
            *v = s.as_ptr();
        }
        Ok(())
    })
}

/// Sets Real parameters (before the end of initialization; `rtol` also in step mode), the
/// input `u_acc_ext` and, in Model Exchange's continuous-time mode, a continuous state (as
/// that element of fmi2SetContinuousStates).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` readable `fmi2Real`; `c` is NULL or an instance
/// this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    guard(c, Call::SetReal, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2Real to set, read during
        // this call only.
        let value = unsafe { slice(value, nvr, "value") }?;
        inst.set_real(vr, value)
    })
}

/// Sets Integer and Enumeration parameters (before the end of initialization).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` readable `fmi2Integer`; `c` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    guard(c, Call::SetInteger, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2Integer to set, read during
        // this call only.
        let value = unsafe { slice(value, nvr, "value") }?;
        inst.set_integer(vr, value)
    })
}

/// Sets Boolean parameters (before the end of initialization).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` readable `fmi2Boolean`; `c` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    guard(c, Call::SetBoolean, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2Boolean to set, read during
        // this call only.
        let value = unsafe { slice(value, nvr, "value") }?;
        for (r, &v) in vr.iter().zip(value) {
            inst.set_boolean(std::slice::from_ref(r), &[v != fmi2False])?;
        }
        Ok(())
    })
}

/// Sets String parameters (`maneuver`) before the end of initialization.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `vr` is NULL or holds `nvr` readable
/// `fmi2ValueReference`; `value` is NULL or holds `nvr` strings, each NULL or NUL-terminated; `c` is
/// NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    guard(c, Call::SetString, |inst| {
        // SAFETY: FMI 2.0 §2.1.7: `vr` is an array of `nvr` value references, read during this call only;
        // slice refuses NULL when `nvr` > 0.
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        // SAFETY: FMI 2.0 §2.1.7: `value` is the importer's array of `nvr` fmi2String to set, read during
        // this call only.
        let value = unsafe { slice(value, nvr, "value") }?;
        let texts = value
            .iter()
            // SAFETY: each fmi2String of `value` is NULL (refused) or NUL-terminated, FMI 2.0 §2.1.2;
            // set_string copies what it keeps.
            .map(|&p| unsafe { text(p) }.ok_or(FmuError::Null("value (a NULL or non-UTF-8 string)")))
            .collect::<Result<Vec<&str>, FmuError>>()?;
        inst.set_string(vr, &texts)
    })
}

// ---------------------------------------------------------------------------------------------
// FMU states
// ---------------------------------------------------------------------------------------------

/// Saves the complete state into a new FMU state (`*FMUstate` NULL) or overwrites the one
/// `*FMUstate` points to. Restoring it and stepping again reproduces the outputs bit for bit.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `FMUstate` is NULL or points to one writable
/// `fmi2FMUstate`; `c` is NULL or an instance this library returned and has not freed (each valid for
/// the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, Call::GetFMUstate, |inst| {
        if FMUstate.is_null() {
            return Err(FmuError::Null("FMUstate"));
        }
        // SAFETY: non-null pointer to the importer's fmi2FMUstate variable.
        let existing = unsafe { *FMUstate };
        let state = inst.get_fmu_state(existing)?;
        // SAFETY: `FMUstate` was checked non-null above and points to the importer's fmi2FMUstate variable
        // (FMI 2.0 §2.1.8).
        unsafe { write(FMUstate, state, "FMUstate") }
    })
}

/// Restores a state saved by fmi2GetFMUstate or read by fmi2DeSerializeFMUstate.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    guard(c, Call::SetFMUstate, |inst| inst.set_fmu_state(FMUstate))
}

/// Frees an FMU state and sets `*FMUstate` to NULL.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `FMUstate` is NULL or points to one writable
/// `fmi2FMUstate`; `c` is NULL or an instance this library returned and has not freed (each valid for
/// the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, Call::FreeFMUstate, |inst| {
        if FMUstate.is_null() {
            return Ok(());
        }
        // SAFETY: non-null pointer to the importer's fmi2FMUstate variable.
        let state = unsafe { *FMUstate };
        inst.free_fmu_state(state)?;
        // SAFETY: `FMUstate` was checked non-null above and points to the importer's fmi2FMUstate variable
        // (FMI 2.0 §2.1.8).
        unsafe { write(FMUstate, ptr::null_mut(), "FMUstate") }
    })
}

/// Size in bytes of the serialized form of an FMU state.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `size` is NULL or points to one writable `usize`;
/// `c` is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guard(c, Call::SerializedFMUstateSize, |inst| {
        let n = inst.serialize_fmu_state(FMUstate)?.len();
        // SAFETY: FMI 2.0 §2.1.8: `size` points to the importer's size_t for the answer; write refuses
        // NULL.
        unsafe { write(size, n, "size") }
    })
}

/// Serializes an FMU state into `serializedState` (`size` bytes, at least
/// fmi2SerializedFMUstateSize's).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `serializedState` is NULL or holds `size` writable
/// `fmi2Byte`; `c` is NULL or an instance this library returned and has not freed (each valid for the
/// call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guard(c, Call::SerializeFMUstate, |inst| {
        let bytes = inst.serialize_fmu_state(FMUstate)?;
        if size < bytes.len() {
            return Err(FmuError::Serialization(format!(
                "the buffer has {size} bytes, the state needs {} (fmi2SerializedFMUstateSize)",
                bytes.len()
            )));
        }
        // SAFETY: `size` >= bytes.len() was checked above, and FMI 2.0 §2.1.8 makes `serializedState` an
        // array of `size` bytes for writing; slice_mut refuses NULL.
        let out = unsafe { slice_mut(serializedState as *mut u8, bytes.len(), "serializedState") }?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// Reads a serialized FMU state (from this FMU, any instance) into a new FMU state.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `serializedState` is NULL or holds `size` readable
/// `fmi2Byte`; `FMUstate` is NULL or points to one writable `fmi2FMUstate`; `c` is NULL or an instance
/// this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    guard(c, Call::DeSerializeFMUstate, |inst| {
        if FMUstate.is_null() {
            return Err(FmuError::Null("FMUstate"));
        }
        // SAFETY: FMI 2.0 §2.1.8: `serializedState` is an array of `size` bytes, read during this call
        // only; slice refuses NULL for a non-zero size.
        let bytes = unsafe { slice(serializedState as *const u8, size, "serializedState") }?;
        let state = inst.deserialize_fmu_state(bytes)?;
        // SAFETY: `FMUstate` was checked non-null above and points to the importer's fmi2FMUstate variable
        // (FMI 2.0 §2.1.8).
        unsafe { write(FMUstate, state, "FMUstate") }
    })
}

/// Not provided (providesDirectionalDerivative = false): returns fmi2Error.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
    guard(c, Call::GetDirectionalDerivative, |_| {
        unsupported(
            Call::GetDirectionalDerivative,
            "providesDirectionalDerivative is false in the modelDescription",
        )
    })
}

// ---------------------------------------------------------------------------------------------
// Model Exchange (instances created with fmuType = fmi2ModelExchange)
// ---------------------------------------------------------------------------------------------

/// Enters event mode (from continuous-time mode, at a time event or a step event).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    guard(c, Call::EnterEventMode, Instance::enter_event_mode)
}

/// Handles the event at the current time and reports the next time event (a switch time of
/// the command or a level change of the maneuver). No discrete state or continuous state
/// jumps, so `newDiscreteStatesNeeded` and `valuesOfContinuousStatesChanged` are false.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `fmi2eventInfo` is NULL or points to one writable
/// `fmi2EventInfo`; `c` is NULL or an instance this library returned and has not freed (each valid for
/// the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    fmi2eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    guard(c, Call::NewDiscreteStates, |inst| {
        if fmi2eventInfo.is_null() {
            return Err(FmuError::Null("fmi2eventInfo"));
        }
        let info = inst.new_discrete_states()?;
        let event_info = fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2False,
            terminateSimulation: fmi2False,
            nominalsOfContinuousStatesChanged: fmi2False,
            valuesOfContinuousStatesChanged: fmi2False,
            nextEventTimeDefined: if info.next_event_time.is_some() { fmi2True } else { fmi2False },
            nextEventTime: info.next_event_time.unwrap_or(0.0),
        };
        // SAFETY: FMI 2.0 §3.2 (Model Exchange): `fmi2eventInfo` points to the importer's fmi2EventInfo struct for
        // writing; write refuses NULL.
        unsafe { write(fmi2eventInfo, event_info, "fmi2eventInfo") }
    })
}

/// Enters continuous-time mode.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    guard(c, Call::EnterContinuousTimeMode, Instance::enter_continuous_time_mode)
}

/// An integrator step is complete: this unit has no state events and no dynamic state
/// selection, so it never asks for event mode and never terminates.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `enterEventMode` is NULL or points to one writable
/// `fmi2Boolean`; `terminateSimulation` is NULL or points to one writable `fmi2Boolean`; `c` is NULL or
/// an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard(c, Call::CompletedIntegratorStep, |inst| {
        inst.completed_integrator_step()?;
        // SAFETY: FMI 2.0 §3.2 (Model Exchange): `enterEventMode` points to the importer's fmi2Boolean for the answer;
        // write refuses NULL.
        unsafe { write(enterEventMode, fmi2False, "enterEventMode") }?;
        // SAFETY: FMI 2.0 §3.2 (Model Exchange): `terminateSimulation` points to the importer's fmi2Boolean for the
        // answer; write refuses NULL.
        unsafe { write(terminateSimulation, fmi2False, "terminateSimulation") }
    })
}

/// Sets the time of the importer's integrator.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    guard(c, Call::SetTime, |inst| inst.set_time(time))
}

/// Sets the continuous states (`nx` = 65, in the order of the XML's `<Derivatives>`).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `x` is NULL or holds `nx` readable `fmi2Real`; `c`
/// is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::SetContinuousStates, |inst| {
        // SAFETY: FMI 2.0 §3.2 (Model Exchange): `x` is an array of `nx` fmi2Real, read during this call only; slice
        // refuses NULL for `nx` > 0.
        let x = unsafe { slice(x, nx, "x") }?;
        inst.set_continuous_states(x)
    })
}

/// The derivatives of the continuous states (`nx` = 65).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `derivatives` is NULL or holds `nx` writable
/// `fmi2Real`; `c` is NULL or an instance this library returned and has not freed (each valid for the
/// call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::GetDerivatives, |inst| {
        // SAFETY: FMI 2.0 §3.2 (Model Exchange): `derivatives` is the importer's array of `nx` fmi2Real for writing;
        // slice_mut refuses NULL for `nx` > 0.
        let out = unsafe { slice_mut(derivatives, nx, "derivatives") }?;
        inst.get_derivatives(out)
    })
}

/// This unit has no event indicators (numberOfEventIndicators = 0): `ni` must be 0.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    let _ = eventIndicators;
    guard(c, Call::GetEventIndicators, |inst| inst.get_event_indicators(ni))
}

/// The continuous states (`nx` = 65).
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `x` is NULL or holds `nx` writable `fmi2Real`; `c`
/// is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::GetContinuousStates, |inst| {
        // SAFETY: FMI 2.0 §3.2 (Model Exchange): `x` is the importer's array of `nx` fmi2Real for writing; slice_mut
        // refuses NULL for `nx` > 0.
        let out = unsafe { slice_mut(x, nx, "x") }?;
        inst.get_continuous_states(out)
    })
}

/// The nominal values of the continuous states (`nx` = 65): 1, and 1e-6 for `psi_integral`.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `x_nominal` is NULL or holds `nx` writable
/// `fmi2Real`; `c` is NULL or an instance this library returned and has not freed (each valid for the
/// call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::GetNominalsOfContinuousStates, |inst| {
        // SAFETY: FMI 2.0 §3.2 (Model Exchange): `x_nominal` is the importer's array of `nx` fmi2Real for writing;
        // slice_mut refuses NULL for `nx` > 0.
        let out = unsafe { slice_mut(x_nominal, nx, "x_nominal") }?;
        inst.get_nominals(out)
    })
}

// ---------------------------------------------------------------------------------------------
// Co-Simulation
// ---------------------------------------------------------------------------------------------

/// Not provided (canInterpolateInputs = false: the input is held over each step).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    guard(c, Call::SetRealInputDerivatives, |_| {
        unsupported(
            Call::SetRealInputDerivatives,
            "canInterpolateInputs is false: u_acc_ext is held constant over each step",
        )
    })
}

/// Not provided (maxOutputDerivativeOrder = 0).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    guard(c, Call::GetRealOutputDerivatives, |_| {
        unsupported(Call::GetRealOutputDerivatives, "maxOutputDerivativeOrder is 0 in the modelDescription")
    })
}

/// Integrates from `currentCommunicationPoint` (which must be the end of the previous step,
/// within 1e-9·max(1, |t|)) to `currentCommunicationPoint + communicationStepSize`, stopping
/// at every switch time of the command inside the step. Allocates nothing.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard(c, Call::DoStep, |inst| inst.do_step(currentCommunicationPoint, communicationStepSize))
}

/// Never allowed: fmi2DoStep never returns fmi2Pending, so there is no step to cancel.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guard(c, Call::CancelStep, |_| Ok(()))
}

const NO_ASYNC: &str = "fmi2DoStep never returns fmi2Pending: there is no asynchronous step to report on";

/// Returns fmi2Discard: there is never an asynchronous step whose status could be asked.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    let _ = (s, value);
    guard(c, Call::GetStatus, |_| Err(FmuError::Discard(NO_ASYNC.into())))
}

/// fmi2LastSuccessfulTime: the end of the last step; other kinds return fmi2Discard.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `value` is NULL or points to one writable
/// `fmi2Real`; `c` is NULL or an instance this library returned and has not freed (each valid for the
/// call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Call::GetRealStatus, |inst| match s {
        // SAFETY: FMI 2.0 §4.2 (Co-Simulation): `value` points to the importer's fmi2Real for the answer; write refuses
        // NULL.
        fmi2LastSuccessfulTime => unsafe { write(value, inst.last_successful_time(), "value") },
        _ => Err(FmuError::Discard(format!(
            "fmi2GetRealStatus answers only fmi2LastSuccessfulTime (2), not {s}"
        ))),
    })
}

/// Returns fmi2Discard: no Integer status exists.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let _ = (s, value);
    guard(c, Call::GetIntegerStatus, |_| Err(FmuError::Discard("FMI 2.0 defines no Integer status".into())))
}

/// fmi2Terminated: always false (the FMU never asks to stop); other kinds return fmi2Discard.
///
/// # Safety
/// The caller does what FMI 2.0 asks of an importer: `value` is NULL or points to one writable
/// `fmi2Boolean`; `c` is NULL or an instance this library returned and has not freed (each valid for
/// the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, Call::GetBooleanStatus, |_| match s {
        // SAFETY: FMI 2.0 §4.2 (Co-Simulation): `value` points to the importer's fmi2Boolean for the answer; write
        // refuses NULL.
        fmi2Terminated => unsafe { write(value, fmi2False, "value") },
        _ => Err(FmuError::Discard(format!("fmi2GetBooleanStatus answers only fmi2Terminated (3), not {s}"))),
    })
}

/// Returns fmi2Discard: there is never a pending step to describe.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    let _ = (s, value);
    guard(c, Call::GetStringStatus, |_| Err(FmuError::Discard(NO_ASYNC.into())))
}
