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

#![allow(non_snake_case, non_upper_case_globals, clippy::missing_safety_doc)]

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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guard(c, Call::SetDebugLogging, |inst| {
        let raw = unsafe { slice(categories, nCategories, "categories") }?;
        let mut names = Vec::with_capacity(raw.len());
        for &p in raw {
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Call::GetReal, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        let value = unsafe { slice_mut(value, nvr, "value") }?;
        inst.get_real(vr, value)
    })
}

/// Reads Integer and Enumeration variables.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, Call::GetInteger, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        let value = unsafe { slice_mut(value, nvr, "value") }?;
        inst.get_integer(vr, value)
    })
}

/// Reads Boolean variables.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, Call::GetBoolean, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    guard(c, Call::GetString, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    guard(c, Call::SetReal, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        let value = unsafe { slice(value, nvr, "value") }?;
        inst.set_real(vr, value)
    })
}

/// Sets Integer and Enumeration parameters (before the end of initialization).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    guard(c, Call::SetInteger, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        let value = unsafe { slice(value, nvr, "value") }?;
        inst.set_integer(vr, value)
    })
}

/// Sets Boolean parameters (before the end of initialization).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    guard(c, Call::SetBoolean, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        let value = unsafe { slice(value, nvr, "value") }?;
        for (r, &v) in vr.iter().zip(value) {
            inst.set_boolean(std::slice::from_ref(r), &[v != fmi2False])?;
        }
        Ok(())
    })
}

/// Sets String parameters (`maneuver`) before the end of initialization.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    guard(c, Call::SetString, |inst| {
        let vr = unsafe { slice(vr, nvr, "vr") }?;
        let value = unsafe { slice(value, nvr, "value") }?;
        let texts = value
            .iter()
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, Call::GetFMUstate, |inst| {
        if FMUstate.is_null() {
            return Err(FmuError::Null("FMUstate"));
        }
        // SAFETY: non-null pointer to the importer's fmi2FMUstate variable.
        let existing = unsafe { *FMUstate };
        let state = inst.get_fmu_state(existing)?;
        unsafe { write(FMUstate, state, "FMUstate") }
    })
}

/// Restores a state saved by fmi2GetFMUstate or read by fmi2DeSerializeFMUstate.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    guard(c, Call::SetFMUstate, |inst| inst.set_fmu_state(FMUstate))
}

/// Frees an FMU state and sets `*FMUstate` to NULL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, Call::FreeFMUstate, |inst| {
        if FMUstate.is_null() {
            return Ok(());
        }
        // SAFETY: non-null pointer to the importer's fmi2FMUstate variable.
        let state = unsafe { *FMUstate };
        inst.free_fmu_state(state)?;
        unsafe { write(FMUstate, ptr::null_mut(), "FMUstate") }
    })
}

/// Size in bytes of the serialized form of an FMU state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guard(c, Call::SerializedFMUstateSize, |inst| {
        let n = inst.serialize_fmu_state(FMUstate)?.len();
        unsafe { write(size, n, "size") }
    })
}

/// Serializes an FMU state into `serializedState` (`size` bytes, at least
/// fmi2SerializedFMUstateSize's).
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
        let out = unsafe { slice_mut(serializedState as *mut u8, bytes.len(), "serializedState") }?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// Reads a serialized FMU state (from this FMU, any instance) into a new FMU state.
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
        let bytes = unsafe { slice(serializedState as *const u8, size, "serializedState") }?;
        let state = inst.deserialize_fmu_state(bytes)?;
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
        unsafe { write(enterEventMode, fmi2False, "enterEventMode") }?;
        unsafe { write(terminateSimulation, fmi2False, "terminateSimulation") }
    })
}

/// Sets the time of the importer's integrator.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    guard(c, Call::SetTime, |inst| inst.set_time(time))
}

/// Sets the continuous states (`nx` = 65, in the order of the XML's `<Derivatives>`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::SetContinuousStates, |inst| {
        let x = unsafe { slice(x, nx, "x") }?;
        inst.set_continuous_states(x)
    })
}

/// The derivatives of the continuous states (`nx` = 65).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::GetDerivatives, |inst| {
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::GetContinuousStates, |inst| {
        let out = unsafe { slice_mut(x, nx, "x") }?;
        inst.get_continuous_states(out)
    })
}

/// The nominal values of the continuous states (`nx` = 65): 1, and 1e-6 for `psi_integral`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    guard(c, Call::GetNominalsOfContinuousStates, |inst| {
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Call::GetRealStatus, |inst| match s {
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, Call::GetBooleanStatus, |_| match s {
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
