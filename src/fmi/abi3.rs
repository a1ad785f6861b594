//! The FMI 3.0 C functions, all 75 of `fmi3Functions.h`, exported from the same library as
//! the FMI 2.0 ones ([`super::abi`]): FMPy resolves every symbol it knows when it loads
//! `binaries/x86_64-linux/crane.so`. Every body is the same thin translation as in FMI 2.0,
//! through the same boundary (`super::boundary`), state table
//! ([`super::state_machine::Call`]'s `Fmi3…` calls) and [`super::instance::Instance`]
//! methods, with the same error messages ([`FmuError`]).
//!
//! Types: Float64 is FMI 2.0's Real, Int32 its Integer, an Enumeration is read and written
//! as Int64 (as FMI 3.0 says), Boolean and String as in FMI 2.0. A call of a type no variable
//! has (Float32, Int8, …, Binary, Clock) fails naming the variable's type. Every variable is
//! a scalar, so `nValues` must equal `nValueReferences`.
//!
//! Co-Simulation without event mode and without early return (`hasEventMode="false"`,
//! `canReturnEarlyAfterIntermediateUpdate="false"`): fmi3InstantiateCoSimulation refuses
//! `eventModeUsed` or `earlyReturnAllowed`, and initialization mode leads straight to step
//! mode. fmi3EnterInitializationMode carries the experiment FMI 2.0 sets in
//! fmi2SetupExperiment. Model Exchange is FMI 2.0's (the same continuous states, derivatives
//! and time events, [`super::model_exchange`]); Scheduled Execution instances are refused.
//!
//! `fmi3Boolean` is C `bool`: it is taken as its byte ([`fmi3Boolean`] = `u8`) and a byte
//! other than 0 or 1 is refused where it is a value (fmi3SetBoolean), so that no argument is
//! undefined behaviour on the Rust side. C enums are `c_uint`, as in FMI 2.0.

#![allow(non_snake_case, non_upper_case_globals, clippy::too_many_arguments)]

use super::abi::{resource_text, slice, slice_mut, text, write};
use super::boundary::{guard, outside, release};
use super::c_types::*;
use super::description;
use super::error::FmuError;
use super::instance::{Instance, Interface};
use super::logger::{Category, Logger};
use super::model_exchange::STATES;
use super::resources;
use super::state_machine::Call;
use super::variables::{LAST_REFERENCE, Type, by_reference};
use std::ffi::c_char;
use std::ptr;

fn unsupported(call: Call, why: &'static str) -> Result<(), FmuError> {
    Err(FmuError::Unsupported { call, why })
}

/// Every variable is a scalar: one value per value reference.
fn counts(references: usize, values: usize) -> Result<(), FmuError> {
    if references == values { Ok(()) } else { Err(FmuError::ValueCount { references, values }) }
}

/// Checks that every value reference exists and is of a type `accepts`, naming the variable's
/// FMI 3.0 type when it is not.
fn check_types(vrs: &[u32], accepts: fn(Type) -> bool, requested: &'static str) -> Result<(), FmuError> {
    for &vr in vrs {
        let v = by_reference(vr).ok_or(FmuError::UnknownReference { vr, last: LAST_REFERENCE as usize })?;
        if !accepts(v.ty()) {
            return Err(FmuError::WrongType {
                vr,
                name: v.name.into(),
                actual: v.ty().fmi3_name(),
                requested,
            });
        }
    }
    Ok(())
}

/// The body of a Get or Set of a type no variable of this FMU has.
///
/// # Safety
/// `vr` is NULL or an array of `nvr` value references, valid for this call.
unsafe fn no_variable_of_type(
    vr: *const fmi3ValueReference,
    nvr: usize,
    n_values: usize,
    requested: &'static str,
) -> Result<(), FmuError> {
    // SAFETY: the caller's contract (this fn's `# Safety`): `vr` is NULL or an array of `nvr` value
    // references; slice refuses NULL for a non-zero `nvr`.
    let vr = unsafe { slice(vr, nvr, "valueReferences") }?;
    counts(nvr, n_values)?;
    check_types(vr, |_| false, requested)
}

/// The body of a clock, interval or shift function: no variable is a clock.
///
/// # Safety
/// `vr` is NULL or an array of `nvr` value references, valid for this call.
unsafe fn no_clock(vr: *const fmi3ValueReference, nvr: usize) -> Result<(), FmuError> {
    // SAFETY: the caller's contract (this fn's `# Safety`): `vr` is NULL or an array of `nvr` value
    // references; slice refuses NULL for a non-zero `nvr`.
    let vr = unsafe { slice(vr, nvr, "valueReferences") }?;
    check_types(vr, |_| false, "Clock")
}

const NO_CLOCKS: &str = "this FMU has no clocks";

fn flag(b: fmi3Boolean) -> bool {
    b != fmi3False
}

/// FMI 3.0 passes the resources folder as a native path (with a trailing separator), FMI 2.0
/// as a `file://` URI: the instance keeps the URI, so the path becomes the URI that names it
/// (`C:\x\resources\` is `file:///C:/x/resources/` on Windows).
fn resource_uri(path: &str) -> String {
    resources::uri_of_path(path, resources::Host::NATIVE)
}

fn refused(logger: &Logger, call: &str, e: &FmuError) -> fmi3Instance {
    logger.log(Category::StatusError, &format!("{call}: {e}"));
    ptr::null_mut()
}

// ---------------------------------------------------------------------------------------------
// Inquire version numbers, instantiate, free, logging
// ---------------------------------------------------------------------------------------------

/// Returns "3.0", the FMI version of these functions.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    outside(c"3.0".as_ptr(), || c"3.0".as_ptr())
}

/// Switches debug logging: with `nCategories` = 0 for every category, else for the ones named
/// (logEvents, logStatusDiscard, logStatusError, logScript). Error messages are always sent.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `categories` is NULL or holds `nCategories`
/// strings, each NULL or NUL-terminated; `instance` is NULL or an instance this library returned and
/// has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    guard(instance, Call::Fmi3SetDebugLogging, |inst| {
        // SAFETY: FMI 3.0 (fmi3SetDebugLogging): `categories` holds `nCategories` fmi3Strings, read during
        // this call only; slice refuses NULL for a non-zero count.
        let raw = unsafe { slice(categories, nCategories, "categories") }?;
        let mut names = Vec::with_capacity(raw.len());
        for &p in raw {
            // SAFETY: each element of the importer's `categories` array is NULL (refused) or a
            // NUL-terminated category name (FMI 3.0).
            names.push(unsafe { text(p) }.ok_or(FmuError::Null("categories[i]"))?);
        }
        inst.logger.set_debug_logging(flag(loggingOn), &names)
    })
}

/// Creates a Model Exchange instance. Returns NULL (and logs why through `logMessage`) when
/// the instantiation token is not this binary's or `instanceName` is NULL.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `instanceName` is NULL or a NUL-terminated string;
/// `instantiationToken` is NULL or a NUL-terminated string; `resourcePath` is NULL or a NUL-terminated
/// string; `logMessage` is None or a function that may be called with `instanceEnvironment` until
/// fmi3FreeInstance (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = visible;
    outside(ptr::null_mut(), || {
        // SAFETY: the importer passes valid NUL-terminated strings or NULL, per the FMI contract.
        let name = unsafe { text(instanceName) };
        let logger = Logger::new_fmi3(logMessage, instanceEnvironment, name.unwrap_or(""), flag(loggingOn));
        let checks = || -> Result<&str, FmuError> {
            if name.is_none() {
                return Err(FmuError::Instantiate("instanceName is NULL or not UTF-8".into()));
            }
            // SAFETY: `instantiationToken` is NULL (refused by check_token) or the NUL-terminated token
            // from modelDescription.xml (FMI 3.0, fmi3InstantiateModelExchange).
            check_token(unsafe { text(instantiationToken) })?;
            // SAFETY: NULL or NUL-terminated, per the FMI contract
            unsafe { resource_text(resourcePath, "resourcePath") }
        };
        match checks() {
            Ok(resources) => {
                let inst = Instance::new(
                    name.unwrap_or(""),
                    &resource_uri(resources),
                    logger,
                    Interface::ModelExchange,
                );
                inst.logger
                    .event(|| format!("instantiated (FMI 3.0 Model Exchange), resources at {resources:?}"));
                Box::into_raw(Box::new(inst)) as fmi3Instance
            }
            Err(e) => refused(&logger, "fmi3InstantiateModelExchange", &e),
        }
    })
}

/// The instantiation token check of both fmi3Instantiate functions.
fn check_token(given: Option<&str>) -> Result<(), FmuError> {
    if given == Some(description::instantiation_token()) {
        return Ok(());
    }
    Err(FmuError::Instantiate(format!(
        "instantiationToken {} does not match this binary's {}: modelDescription.xml and \
         binaries/x86_64-linux/crane.so come from different builds",
        given.unwrap_or("(NULL)"),
        description::instantiation_token()
    )))
}

/// Creates a Co-Simulation instance. Returns NULL (and logs why through `logMessage`) when the
/// instantiation token is not this binary's, when `eventModeUsed` or `earlyReturnAllowed` is
/// true (the unit declares hasEventMode and canReturnEarlyAfterIntermediateUpdate false), or
/// when `instanceName` is NULL. `intermediateUpdate` is never called.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `instanceName` is NULL or a NUL-terminated string;
/// `instantiationToken` is NULL or a NUL-terminated string; `resourcePath` is NULL or a NUL-terminated
/// string; `requiredIntermediateVariables` is NULL or holds `nRequiredIntermediateVariables` readable
/// `fmi3ValueReference`; `logMessage` is None or a function that may be called with
/// `instanceEnvironment` until fmi3FreeInstance (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let _ = (visible, requiredIntermediateVariables, intermediateUpdate);
    outside(ptr::null_mut(), || {
        // SAFETY: the importer passes valid NUL-terminated strings or NULL, per the FMI contract.
        let name = unsafe { text(instanceName) };
        let logger = Logger::new_fmi3(logMessage, instanceEnvironment, name.unwrap_or(""), flag(loggingOn));
        let checks = || -> Result<&str, FmuError> {
            if name.is_none() {
                return Err(FmuError::Instantiate("instanceName is NULL or not UTF-8".into()));
            }
            // SAFETY: `instantiationToken` is NULL (refused by check_token) or the NUL-terminated token
            // from modelDescription.xml (FMI 3.0, fmi3InstantiateCoSimulation).
            check_token(unsafe { text(instantiationToken) })?;
            if flag(eventModeUsed) {
                return Err(FmuError::Instantiate(
                    "eventModeUsed = true is not supported: this FMU declares hasEventMode=\"false\" \
                     (pass eventModeUsed = false; the instance then goes from initialization mode to \
                     step mode)"
                        .into(),
                ));
            }
            if flag(earlyReturnAllowed) {
                return Err(FmuError::Instantiate(
                    "earlyReturnAllowed = true is not supported: this FMU declares \
                     canReturnEarlyAfterIntermediateUpdate=\"false\" (pass earlyReturnAllowed = false)"
                        .into(),
                ));
            }
            if nRequiredIntermediateVariables > 0 {
                return Err(FmuError::Instantiate(format!(
                    "nRequiredIntermediateVariables = {nRequiredIntermediateVariables} is not supported: \
                     this FMU declares providesIntermediateUpdate=\"false\" (pass 0)"
                )));
            }
            // SAFETY: NULL or NUL-terminated, per the FMI contract
            unsafe { resource_text(resourcePath, "resourcePath") }
        };
        match checks() {
            Ok(resources) => {
                let inst = Instance::new(
                    name.unwrap_or(""),
                    &resource_uri(resources),
                    logger,
                    Interface::CoSimulation,
                );
                inst.logger
                    .event(|| format!("instantiated (FMI 3.0 Co-Simulation), resources at {resources:?}"));
                Box::into_raw(Box::new(inst)) as fmi3Instance
            }
            Err(e) => refused(&logger, "fmi3InstantiateCoSimulation", &e),
        }
    })
}

/// Refused: Scheduled Execution is not offered. Returns NULL and logs why.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `instanceName` is NULL or a NUL-terminated string;
/// `instantiationToken` is NULL or a NUL-terminated string; `resourcePath` is NULL or a NUL-terminated
/// string; `logMessage` is None or a function that may be called with `instanceEnvironment` until
/// fmi3FreeInstance (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = (instantiationToken, resourcePath, visible, clockUpdate, lockPreemption, unlockPreemption);
    outside(ptr::null_mut(), || {
        // SAFETY: `instanceName` is NULL (read as "") or a NUL-terminated fmi3String (FMI 3.0), only read
        // for the log message before this call returns.
        let name = unsafe { text(instanceName) }.unwrap_or("");
        let logger = Logger::new_fmi3(logMessage, instanceEnvironment, name, flag(loggingOn));
        let e = FmuError::Instantiate(
            "Scheduled Execution is not offered by crane-fmi3.fmu (its modelDescription.xml declares \
             <ModelExchange> and <CoSimulation>): use fmi3InstantiateModelExchange or fmi3InstantiateCoSimulation"
                .into(),
        );
        refused(&logger, "fmi3InstantiateScheduledExecution", &e)
    })
}

/// Frees the instance and every FMU state it still holds. `instance` may be NULL.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    release(instance)
}

// ---------------------------------------------------------------------------------------------
// Enter and exit initialization mode, terminate and reset
// ---------------------------------------------------------------------------------------------

/// Sets the experiment (as fmi2SetupExperiment does: the start time, where the command
/// starts, and the stop time, which no step may pass; the tolerance is checked, not used) and
/// enters initialization mode.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    guard(instance, Call::Fmi3EnterInitializationMode, |inst| {
        inst.setup_experiment(
            flag(toleranceDefined).then_some(tolerance),
            startTime,
            flag(stopTimeDefined).then_some(stopTime),
        )?;
        inst.enter_initialization_mode()
    })
}

/// Validates the parameters, designs the command and starts the simulation; the instance is
/// then in step mode (no event mode).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3ExitInitializationMode, Instance::exit_initialization_mode)
}

/// Ends the run; the final values stay readable.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3Terminate, Instance::terminate)
}

/// Back to the instantiated state with every variable at its start value.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3Reset, Instance::reset)
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values: the types this FMU has
// ---------------------------------------------------------------------------------------------

/// Reads Float64 variables (parameters, the input, outputs, calculated parameters, time).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetFloat64, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3GetFloat64), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3GetFloat64): `values` is the importer's array of `nValues` fmi3Float64 for
        // the results, written during this call only; slice_mut refuses NULL for a non-zero count.
        let values = unsafe { slice_mut(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Real(_)), "Float64")?;
        inst.get_real(vr, values)
    })
}

/// Reads Int32 variables.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3Int32`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetInt32, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3GetInt32), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3GetInt32): `values` is the importer's array of `nValues` fmi3Int32 for the
        // results, written during this call only; slice_mut refuses NULL for a non-zero count.
        let values = unsafe { slice_mut(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Integer { .. }), "Int32")?;
        inst.get_integer(vr, values)
    })
}

/// Reads Enumeration variables (FMI 3.0 reads enumerations as Int64); no variable is an Int64.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3Int64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetInt64, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3GetInt64), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3GetInt64): `values` is the importer's array of `nValues` fmi3Int64 for the
        // results, written during this call only; slice_mut refuses NULL for a non-zero count.
        let values = unsafe { slice_mut(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Enumeration(_)), "Int64 (an Enumeration)")?;
        for (r, v) in vr.iter().zip(values.iter_mut()) {
            let mut x = [0];
            inst.get_integer(std::slice::from_ref(r), &mut x)?;
            *v = i64::from(x[0]);
        }
        Ok(())
    })
}

/// Reads Boolean variables.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3Boolean`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetBoolean, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3GetBoolean), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3GetBoolean): `values` is the importer's array of `nValues` fmi3Boolean for
        // the results, written during this call only; slice_mut refuses NULL for a non-zero count.
        let values = unsafe { slice_mut(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Boolean), "Boolean")?;
        for (r, v) in vr.iter().zip(values.iter_mut()) {
            let mut b = [false];
            inst.get_boolean(std::slice::from_ref(r), &mut b)?;
            *v = if b[0] { fmi3True } else { fmi3False };
        }
        Ok(())
    })
}

/// Reads String parameters (`maneuver`); the strings stay valid until the next call of the instance.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3String`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetString, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3GetString), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3GetString): `values` is the importer's array of `nValues` fmi3String for the
        // results, written during this call only; slice_mut refuses NULL for a non-zero count.
        let values = unsafe { slice_mut(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::String), "String")?;
        let strings = inst.get_string(vr)?;
        for (v, s) in values.iter_mut().zip(strings) {
            *v = s.as_ptr();
        }
        Ok(())
    })
}

/// Sets Float64 parameters (before the end of initialization; `rtol` also in step mode), the
/// input `u_acc_ext` and, in Model Exchange's event and continuous-time modes, a continuous
/// state (as that element of fmi3SetContinuousStates).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SetFloat64, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3SetFloat64), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3SetFloat64): `values` is the importer's array of `nValues` fmi3Float64 to
        // set, read during this call only; slice refuses NULL for a non-zero count.
        let values = unsafe { slice(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Real(_)), "Float64")?;
        inst.set_real(vr, values)
    })
}

/// Sets Int32 parameters (before the end of initialization).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3Int32`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SetInt32, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3SetInt32), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3SetInt32): `values` is the importer's array of `nValues` fmi3Int32 to set,
        // read during this call only; slice refuses NULL for a non-zero count.
        let values = unsafe { slice(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Integer { .. }), "Int32")?;
        inst.set_integer(vr, values)
    })
}

/// Sets Enumeration parameters (as Int64, before the end of initialization).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3Int64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SetInt64, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3SetInt64), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3SetInt64): `values` is the importer's array of `nValues` fmi3Int64 to set,
        // read during this call only; slice refuses NULL for a non-zero count.
        let values = unsafe { slice(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Enumeration(_)), "Int64 (an Enumeration)")?;
        for (r, &x) in vr.iter().zip(values) {
            // no item value lies outside 32 bits; within them, initialization checks the items
            let item = i32::try_from(x).map_err(|_| {
                let name = by_reference(*r).map_or("?", |v| v.name);
                FmuError::setting(name, x, "an item value of its enumeration (items are 32-bit integers)")
            })?;
            inst.set_integer(std::slice::from_ref(r), &[item])?;
        }
        Ok(())
    })
}

/// Sets Boolean parameters (before the end of initialization); a byte other than 0 or 1 is refused.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3Boolean`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SetBoolean, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3SetBoolean), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3SetBoolean): `values` is the importer's array of `nValues` fmi3Boolean to
        // set, read during this call only; slice refuses NULL for a non-zero count.
        let values = unsafe { slice(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::Boolean), "Boolean")?;
        for (r, &b) in vr.iter().zip(values) {
            if b > fmi3True {
                let name = by_reference(*r).map_or("?", |v| v.name);
                return Err(FmuError::setting(name, b, "fmi3False (0) or fmi3True (1), a C bool"));
            }
            inst.set_boolean(std::slice::from_ref(r), &[b == fmi3True])?;
        }
        Ok(())
    })
}

/// Sets String parameters (`maneuver`) before the end of initialization.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` strings, each
/// NULL or NUL-terminated; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SetString, |inst| {
        // SAFETY: `valueReferences` is the importer's array of `nValueReferences` value references (FMI
        // 3.0, fmi3SetString), read during this call only; slice refuses NULL for a non-zero count.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences") }?;
        counts(nValueReferences, nValues)?;
        // SAFETY: FMI 3.0 (fmi3SetString): `values` is the importer's array of `nValues` fmi3String to set,
        // read during this call only; slice refuses NULL for a non-zero count.
        let values = unsafe { slice(values, nValues, "values") }?;
        check_types(vr, |t| matches!(t, Type::String), "String")?;
        let texts = values
            .iter()
            // SAFETY: each fmi3String of `values` is NULL (refused) or NUL-terminated (FMI 3.0); set_string
            // copies what it keeps.
            .map(|&p| unsafe { text(p) }.ok_or(FmuError::Null("values (a NULL or non-UTF-8 string)")))
            .collect::<Result<Vec<&str>, FmuError>>()?;
        inst.set_string(vr, &texts)
    })
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values: the types no variable of this FMU has
// ---------------------------------------------------------------------------------------------
/// Reads Float32 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3Float32`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetFloat32): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetFloat32, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Float32")
    })
}

/// Sets Float32 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3Float32`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetFloat32): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetFloat32, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Float32")
    })
}

/// Reads Int8 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3Int8`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetInt8): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetInt8, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Int8")
    })
}

/// Sets Int8 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3Int8`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetInt8): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetInt8, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Int8")
    })
}

/// Reads UInt8 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3UInt8`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetUInt8): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetUInt8, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt8")
    })
}

/// Sets UInt8 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3UInt8`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetUInt8): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetUInt8, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt8")
    })
}

/// Reads Int16 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3Int16`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetInt16): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetInt16, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Int16")
    })
}

/// Sets Int16 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3Int16`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetInt16): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetInt16, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Int16")
    })
}

/// Reads UInt16 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3UInt16`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetUInt16): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetUInt16, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt16")
    })
}

/// Sets UInt16 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3UInt16`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetUInt16): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetUInt16, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt16")
    })
}

/// Reads UInt32 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3UInt32`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetUInt32): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetUInt32, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt32")
    })
}

/// Sets UInt32 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3UInt32`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetUInt32): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetUInt32, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt32")
    })
}

/// Reads UInt64 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` writable
/// `fmi3UInt64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetUInt64): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetUInt64, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt64")
    })
}

/// Sets UInt64 variables: this FMU has none, so a value reference fails naming its variable's type.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValues` readable
/// `fmi3UInt64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetUInt64): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetUInt64, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "UInt64")
    })
}

/// Reads Binary variables: this FMU has none.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `valueSizes` is NULL or holds `nValues` writable
/// `usize`; `values` is NULL or holds `nValues` writable `fmi3Binary`; `instance` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values);
    // SAFETY: FMI 3.0 (fmi3GetBinary): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3GetBinary, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Binary")
    })
}

/// Sets Binary variables: this FMU has none.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `valueSizes` is NULL or holds `nValues` readable
/// `usize`; `values` is NULL or holds `nValues` readable `fmi3Binary`; `instance` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values);
    // SAFETY: FMI 3.0 (fmi3SetBinary): `valueReferences` is an array of `nValueReferences`, which
    // no_variable_of_type reads through slice (NULL refused for a non-zero count); `values` is never
    // touched.
    guard(instance, Call::Fmi3SetBinary, |_| unsafe {
        no_variable_of_type(valueReferences, nValueReferences, nValues, "Binary")
    })
}

/// Reads clocks: this FMU has none.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValueReferences`
/// writable `fmi3Clock`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3GetClock): `valueReferences` is an array of `nValueReferences` clock references,
    // which no_clock reads through slice (NULL refused for a non-zero count); `values` is never touched.
    guard(instance, Call::Fmi3GetClock, |_| unsafe { no_clock(valueReferences, nValueReferences) })
}

/// Sets clocks: this FMU has none.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `values` is NULL or holds `nValueReferences`
/// readable `fmi3Clock`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    let _ = values;
    // SAFETY: FMI 3.0 (fmi3SetClock): `valueReferences` is an array of `nValueReferences` clock references,
    // which no_clock reads through slice (NULL refused for a non-zero count); `values` is never touched.
    guard(instance, Call::Fmi3SetClock, |_| unsafe { no_clock(valueReferences, nValueReferences) })
}

// ---------------------------------------------------------------------------------------------
// Variable dependencies (the modelDescription's ModelStructure only)
// ---------------------------------------------------------------------------------------------

const NO_DEPENDENCY_FUNCTIONS: &str = "the dependencies are given by the modelDescription's <ModelStructure> only \
     (providesPerElementDependencies=\"false\")";

/// Not provided: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `nDependencies` is NULL or points to one writable
/// `usize`; `instance` is NULL or an instance this library returned and has not freed (each valid for
/// the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    let _ = (valueReference, nDependencies);
    guard(instance, Call::Fmi3GetNumberOfVariableDependencies, |_| {
        unsupported(Call::Fmi3GetNumberOfVariableDependencies, NO_DEPENDENCY_FUNCTIONS)
    })
}

/// Not provided: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `elementIndicesOfDependent` is NULL or holds
/// `nDependencies` writable `usize`; `independents` is NULL or holds `nDependencies` writable
/// `fmi3ValueReference`; `elementIndicesOfIndependents` is NULL or holds `nDependencies` writable
/// `usize`; `dependencyKinds` is NULL or holds `nDependencies` writable `fmi3DependencyKind`;
/// `instance` is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    let _ = (dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents);
    let _ = (dependencyKinds, nDependencies);
    guard(instance, Call::Fmi3GetVariableDependencies, |_| {
        unsupported(Call::Fmi3GetVariableDependencies, NO_DEPENDENCY_FUNCTIONS)
    })
}

// ---------------------------------------------------------------------------------------------
// FMU states: the same code as FMI 2.0's (restoring reproduces the outputs bit for bit)
// ---------------------------------------------------------------------------------------------

/// Saves the complete state into a new FMU state (`*FMUState` NULL) or overwrites the one
/// `*FMUState` points to.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `FMUState` is NULL or points to one writable
/// `fmi3FMUState`; `instance` is NULL or an instance this library returned and has not freed (each
/// valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    guard(instance, Call::Fmi3GetFMUState, |inst| {
        if FMUState.is_null() {
            return Err(FmuError::Null("FMUState"));
        }
        // SAFETY: non-null pointer to the importer's fmi3FMUState variable.
        let existing = unsafe { *FMUState };
        let state = inst.get_fmu_state(existing)?;
        // SAFETY: `FMUState` was checked non-null above and points to the importer's fmi3FMUState variable
        // (FMI 3.0, fmi3GetFMUState).
        unsafe { write(FMUState, state, "FMUState") }
    })
}

/// Restores a state saved by fmi3GetFMUState or read by fmi3DeserializeFMUState.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    guard(instance, Call::Fmi3SetFMUState, |inst| inst.set_fmu_state(FMUState))
}

/// Frees an FMU state and sets `*FMUState` to NULL.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `FMUState` is NULL or points to one writable
/// `fmi3FMUState`; `instance` is NULL or an instance this library returned and has not freed (each
/// valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    guard(instance, Call::Fmi3FreeFMUState, |inst| {
        if FMUState.is_null() {
            return Ok(());
        }
        // SAFETY: non-null pointer to the importer's fmi3FMUState variable.
        let state = unsafe { *FMUState };
        inst.free_fmu_state(state)?;
        // SAFETY: `FMUState` was checked non-null above and points to the importer's fmi3FMUState variable
        // (FMI 3.0, fmi3FreeFMUState).
        unsafe { write(FMUState, ptr::null_mut(), "FMUState") }
    })
}

/// Size in bytes of the serialized form of an FMU state.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `size` is NULL or points to one writable `usize`;
/// `instance` is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SerializedFMUStateSize, |inst| {
        let n = inst.serialize_fmu_state(FMUState)?.len();
        // SAFETY: FMI 3.0 (fmi3SerializedFMUStateSize): `size` points to the importer's size_t for the
        // answer; write refuses NULL.
        unsafe { write(size, n, "size") }
    })
}

/// Serializes an FMU state into `serializedState` (`size` bytes, at least
/// fmi3SerializedFMUStateSize's).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `serializedState` is NULL or holds `size` writable
/// `fmi3Byte`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SerializeFMUState, |inst| {
        let bytes = inst.serialize_fmu_state(FMUState)?;
        if size < bytes.len() {
            return Err(FmuError::Serialization(format!(
                "the buffer has {size} bytes, the state needs {} (fmi3SerializedFMUStateSize)",
                bytes.len()
            )));
        }
        // SAFETY: `size` >= bytes.len() was checked above, and FMI 3.0 (fmi3SerializeFMUState) makes
        // `serializedState` an array of `size` bytes for writing; slice_mut refuses NULL.
        let out = unsafe { slice_mut(serializedState, bytes.len(), "serializedState") }?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// Reads a serialized FMU state (from this FMU, any instance, FMI 2.0 or 3.0) into a new FMU state.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `serializedState` is NULL or holds `size` readable
/// `fmi3Byte`; `FMUState` is NULL or points to one writable `fmi3FMUState`; `instance` is NULL or an
/// instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    guard(instance, Call::Fmi3DeserializeFMUState, |inst| {
        if FMUState.is_null() {
            return Err(FmuError::Null("FMUState"));
        }
        // SAFETY: FMI 3.0 (fmi3DeserializeFMUState): `serializedState` is an array of `size` bytes, read
        // during this call only; slice refuses NULL for a non-zero size.
        let bytes = unsafe { slice(serializedState, size, "serializedState") }?;
        let state = inst.deserialize_fmu_state(bytes)?;
        // SAFETY: `FMUState` was checked non-null above and points to the importer's fmi3FMUState variable
        // (FMI 3.0, fmi3DeserializeFMUState).
        unsafe { write(FMUState, state, "FMUState") }
    })
}

// ---------------------------------------------------------------------------------------------
// Partial derivatives (not provided)
// ---------------------------------------------------------------------------------------------

/// Not provided (providesDirectionalDerivatives = false): returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `unknowns` is NULL or holds `nUnknowns` readable
/// `fmi3ValueReference`; `knowns` is NULL or holds `nKnowns` readable `fmi3ValueReference`; `seed` is
/// NULL or holds `nSeed` readable `fmi3Float64`; `sensitivity` is NULL or holds `nSensitivity` writable
/// `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
    guard(instance, Call::Fmi3GetDirectionalDerivative, |_| {
        unsupported(
            Call::Fmi3GetDirectionalDerivative,
            "providesDirectionalDerivatives is false in the modelDescription",
        )
    })
}

/// Not provided (providesAdjointDerivatives = false): returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `unknowns` is NULL or holds `nUnknowns` readable
/// `fmi3ValueReference`; `knowns` is NULL or holds `nKnowns` readable `fmi3ValueReference`; `seed` is
/// NULL or holds `nSeed` readable `fmi3Float64`; `sensitivity` is NULL or holds `nSensitivity` writable
/// `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed (each valid
/// for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
    guard(instance, Call::Fmi3GetAdjointDerivative, |_| {
        unsupported(
            Call::Fmi3GetAdjointDerivative,
            "providesAdjointDerivatives is false in the modelDescription",
        )
    })
}

// ---------------------------------------------------------------------------------------------
// Configuration mode, clocks, intervals and shifts (none: no structural parameters, no clocks)
// ---------------------------------------------------------------------------------------------

const NO_STRUCTURAL_PARAMETERS: &str = "this FMU has no structural parameters";

/// Not provided: returns fmi3Error.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3EnterConfigurationMode, |_| {
        unsupported(Call::Fmi3EnterConfigurationMode, NO_STRUCTURAL_PARAMETERS)
    })
}

/// Not provided: returns fmi3Error.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3ExitConfigurationMode, |_| {
        unsupported(Call::Fmi3ExitConfigurationMode, NO_STRUCTURAL_PARAMETERS)
    })
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `intervals` is NULL or holds `nValueReferences`
/// writable `fmi3Float64`; `qualifiers` is NULL or holds `nValueReferences` writable
/// `fmi3IntervalQualifier`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, intervals, qualifiers);
    guard(instance, Call::Fmi3GetIntervalDecimal, |_| unsupported(Call::Fmi3GetIntervalDecimal, NO_CLOCKS))
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `counters` is NULL or holds `nValueReferences`
/// writable `fmi3UInt64`; `resolutions` is NULL or holds `nValueReferences` writable `fmi3UInt64`;
/// `qualifiers` is NULL or holds `nValueReferences` writable `fmi3IntervalQualifier`; `instance` is
/// NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions, qualifiers);
    guard(instance, Call::Fmi3GetIntervalFraction, |_| unsupported(Call::Fmi3GetIntervalFraction, NO_CLOCKS))
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `shifts` is NULL or holds `nValueReferences`
/// writable `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, shifts);
    guard(instance, Call::Fmi3GetShiftDecimal, |_| unsupported(Call::Fmi3GetShiftDecimal, NO_CLOCKS))
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `counters` is NULL or holds `nValueReferences`
/// writable `fmi3UInt64`; `resolutions` is NULL or holds `nValueReferences` writable `fmi3UInt64`;
/// `instance` is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    guard(instance, Call::Fmi3GetShiftFraction, |_| unsupported(Call::Fmi3GetShiftFraction, NO_CLOCKS))
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `intervals` is NULL or holds `nValueReferences`
/// readable `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, intervals);
    guard(instance, Call::Fmi3SetIntervalDecimal, |_| unsupported(Call::Fmi3SetIntervalDecimal, NO_CLOCKS))
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `counters` is NULL or holds `nValueReferences`
/// readable `fmi3UInt64`; `resolutions` is NULL or holds `nValueReferences` readable `fmi3UInt64`;
/// `instance` is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    guard(instance, Call::Fmi3SetIntervalFraction, |_| unsupported(Call::Fmi3SetIntervalFraction, NO_CLOCKS))
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `shifts` is NULL or holds `nValueReferences`
/// readable `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, shifts);
    guard(instance, Call::Fmi3SetShiftDecimal, |_| unsupported(Call::Fmi3SetShiftDecimal, NO_CLOCKS))
}

/// No clocks: returns fmi3Error.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `counters` is NULL or holds `nValueReferences`
/// readable `fmi3UInt64`; `resolutions` is NULL or holds `nValueReferences` readable `fmi3UInt64`;
/// `instance` is NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    guard(instance, Call::Fmi3SetShiftFraction, |_| unsupported(Call::Fmi3SetShiftFraction, NO_CLOCKS))
}

/// Not provided (providesEvaluateDiscreteStates = false): returns fmi3Error.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3EvaluateDiscreteStates, |_| {
        unsupported(
            Call::Fmi3EvaluateDiscreteStates,
            "providesEvaluateDiscreteStates is false in the modelDescription",
        )
    })
}

// ---------------------------------------------------------------------------------------------
// Model Exchange: the same Instance methods, states and errors as FMI 2.0's (see
// super::model_exchange). A Co-Simulation instance has no event mode (hasEventMode = false):
// the state table or the instance refuses these calls on it.
// ---------------------------------------------------------------------------------------------

/// Enters event mode (from continuous-time mode, at a time event or a step event).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3EnterEventMode, Instance::enter_event_mode)
}

/// Handles the event at the current time and reports the next time event (a switch time of
/// the command or a level change). No discrete or continuous state jumps.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `discreteStatesNeedUpdate` is NULL or points to
/// one writable `fmi3Boolean`; `terminateSimulation` is NULL or points to one writable `fmi3Boolean`;
/// `nominalsOfContinuousStatesChanged` is NULL or points to one writable `fmi3Boolean`;
/// `valuesOfContinuousStatesChanged` is NULL or points to one writable `fmi3Boolean`;
/// `nextEventTimeDefined` is NULL or points to one writable `fmi3Boolean`; `nextEventTime` is NULL or
/// points to one writable `fmi3Float64`; `instance` is NULL or an instance this library returned and
/// has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    guard(instance, Call::Fmi3UpdateDiscreteStates, |inst| {
        let outs = [
            (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
            (terminateSimulation, "terminateSimulation"),
            (nominalsOfContinuousStatesChanged, "nominalsOfContinuousStatesChanged"),
            (valuesOfContinuousStatesChanged, "valuesOfContinuousStatesChanged"),
            (nextEventTimeDefined, "nextEventTimeDefined"),
        ];
        if let Some((_, name)) = outs.iter().find(|(p, _)| p.is_null()) {
            return Err(FmuError::Null(name));
        }
        if nextEventTime.is_null() {
            return Err(FmuError::Null("nextEventTime"));
        }
        let info = inst.new_discrete_states()?;
        for (p, name) in &outs[..4] {
            // SAFETY: each of the four pointers was checked non-null above and points to the importer's
            // fmi3Boolean for that answer (FMI 3.0, fmi3UpdateDiscreteStates).
            unsafe { write(*p, fmi3False, name) }?;
        }
        let defined = if info.next_event_time.is_some() { fmi3True } else { fmi3False };
        // SAFETY: `nextEventTimeDefined` was checked non-null above and points to the importer's
        // fmi3Boolean (FMI 3.0, fmi3UpdateDiscreteStates).
        unsafe { write(nextEventTimeDefined, defined, "nextEventTimeDefined") }?;
        // SAFETY: `nextEventTime` was checked non-null above and points to the importer's fmi3Float64 (FMI
        // 3.0, fmi3UpdateDiscreteStates).
        unsafe { write(nextEventTime, info.next_event_time.unwrap_or(0.0), "nextEventTime") }
    })
}

/// Enters continuous-time mode.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3EnterContinuousTimeMode, Instance::enter_continuous_time_mode)
}

/// An integrator step is complete: no state events, no dynamic state selection, so the unit
/// never asks for event mode and never terminates.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `enterEventMode` is NULL or points to one writable
/// `fmi3Boolean`; `terminateSimulation` is NULL or points to one writable `fmi3Boolean`; `instance` is
/// NULL or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard(instance, Call::Fmi3CompletedIntegratorStep, |inst| {
        if enterEventMode.is_null() || terminateSimulation.is_null() {
            return Err(FmuError::Null(if enterEventMode.is_null() {
                "enterEventMode"
            } else {
                "terminateSimulation"
            }));
        }
        inst.completed_integrator_step()?;
        // SAFETY: FMI 3.0 (fmi3CompletedIntegratorStep): `enterEventMode` points to the importer's
        // fmi3Boolean for the answer; write refuses NULL.
        unsafe { write(enterEventMode, fmi3False, "enterEventMode") }?;
        // SAFETY: FMI 3.0 (fmi3CompletedIntegratorStep): `terminateSimulation` points to the importer's
        // fmi3Boolean for the answer; write refuses NULL.
        unsafe { write(terminateSimulation, fmi3False, "terminateSimulation") }
    })
}

/// Sets the time of the importer's integrator.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    guard(instance, Call::Fmi3SetTime, |inst| inst.set_time(time))
}

/// Sets the continuous states (65, in the order of the XML's `<ContinuousStateDerivative>`s).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `continuousStates` is NULL or holds
/// `nContinuousStates` readable `fmi3Float64`; `instance` is NULL or an instance this library returned
/// and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3SetContinuousStates, |inst| {
        // SAFETY: FMI 3.0 (fmi3SetContinuousStates): `continuousStates` is an array of `nContinuousStates`
        // fmi3Float64, read during this call only; slice refuses NULL for a non-zero count.
        let x = unsafe { slice(continuousStates, nContinuousStates, "continuousStates") }?;
        inst.set_continuous_states(x)
    })
}

/// The derivatives of the continuous states (65).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `derivatives` is NULL or holds `nContinuousStates`
/// writable `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetContinuousStateDerivatives, |inst| {
        // SAFETY: FMI 3.0 (fmi3GetContinuousStateDerivatives): `derivatives` is the importer's array of
        // `nContinuousStates` fmi3Float64 for writing; slice_mut refuses NULL for a non-zero count.
        let out = unsafe { slice_mut(derivatives, nContinuousStates, "derivatives") }?;
        inst.get_derivatives(out)
    })
}

/// This unit has no event indicators: `nEventIndicators` must be 0.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `eventIndicators` is NULL or holds
/// `nEventIndicators` writable `fmi3Float64`; `instance` is NULL or an instance this library returned
/// and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    let _ = eventIndicators;
    guard(instance, Call::Fmi3GetEventIndicators, |inst| inst.get_event_indicators(nEventIndicators))
}

/// The continuous states (65).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `continuousStates` is NULL or holds
/// `nContinuousStates` writable `fmi3Float64`; `instance` is NULL or an instance this library returned
/// and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetContinuousStates, |inst| {
        // SAFETY: FMI 3.0 (fmi3GetContinuousStates): `continuousStates` is the importer's array of
        // `nContinuousStates` fmi3Float64 for writing; slice_mut refuses NULL for a non-zero count.
        let out = unsafe { slice_mut(continuousStates, nContinuousStates, "continuousStates") }?;
        inst.get_continuous_states(out)
    })
}

/// The nominal values of the continuous states (65): 1, and 1e-6 for `psi_integral`.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `nominals` is NULL or holds `nContinuousStates`
/// writable `fmi3Float64`; `instance` is NULL or an instance this library returned and has not freed
/// (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetNominalsOfContinuousStates, |inst| {
        // SAFETY: FMI 3.0 (fmi3GetNominalsOfContinuousStates): `nominals` is the importer's array of
        // `nContinuousStates` fmi3Float64 for writing; slice_mut refuses NULL for a non-zero count.
        let out = unsafe { slice_mut(nominals, nContinuousStates, "nominals") }?;
        inst.get_nominals(out)
    })
}

/// 0: the unit has no state events (Model Exchange only).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `nEventIndicators` is NULL or points to one
/// writable `usize`; `instance` is NULL or an instance this library returned and has not freed (each
/// valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetNumberOfEventIndicators, |inst| {
        inst.check_model_exchange("fmi3GetNumberOfEventIndicators")?;
        // SAFETY: FMI 3.0 (fmi3GetNumberOfEventIndicators): `nEventIndicators` points to the importer's
        // size_t for the answer; write refuses NULL.
        unsafe { write(nEventIndicators, 0, "nEventIndicators") }
    })
}

/// 65, whatever `n_modes` is (the modes beyond it keep a zero derivative); Model Exchange only.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `nContinuousStates` is NULL or points to one
/// writable `usize`; `instance` is NULL or an instance this library returned and has not freed (each
/// valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    guard(instance, Call::Fmi3GetNumberOfContinuousStates, |inst| {
        inst.check_model_exchange("fmi3GetNumberOfContinuousStates")?;
        // SAFETY: FMI 3.0 (fmi3GetNumberOfContinuousStates): `nContinuousStates` points to the importer's
        // size_t for the answer; write refuses NULL.
        unsafe { write(nContinuousStates, STATES, "nContinuousStates") }
    })
}

// ---------------------------------------------------------------------------------------------
// Co-Simulation
// ---------------------------------------------------------------------------------------------

/// Not provided: without event mode the instance enters step mode by itself, at
/// fmi3ExitInitializationMode. Returns fmi3Error.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    guard(instance, Call::Fmi3EnterStepMode, |_| {
        unsupported(
            Call::Fmi3EnterStepMode,
            "hasEventMode is false: the instance is in step mode from fmi3ExitInitializationMode on",
        )
    })
}

/// Not provided (maxOutputDerivativeOrder = 0).
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `valueReferences` is NULL or holds
/// `nValueReferences` readable `fmi3ValueReference`; `orders` is NULL or holds `nValueReferences`
/// readable `fmi3Int32`; `values` is NULL or holds `nValues` writable `fmi3Float64`; `instance` is NULL
/// or an instance this library returned and has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, orders, values, nValues);
    guard(instance, Call::Fmi3GetOutputDerivatives, |_| {
        unsupported(Call::Fmi3GetOutputDerivatives, "maxOutputDerivativeOrder is 0 in the modelDescription")
    })
}

/// Integrates from `currentCommunicationPoint` (the end of the previous step) to
/// `currentCommunicationPoint + communicationStepSize`, as fmi2DoStep does, and writes the
/// out-arguments: no event handling is needed, the FMU never asks to terminate, it never
/// returns early, and `*lastSuccessfulTime` is the end of the step. Allocates nothing.
///
/// # Safety
/// The caller does what FMI 3.0 asks of an importer: `eventHandlingNeeded` is NULL or points to one
/// writable `fmi3Boolean`; `terminateSimulation` is NULL or points to one writable `fmi3Boolean`;
/// `earlyReturn` is NULL or points to one writable `fmi3Boolean`; `lastSuccessfulTime` is NULL or
/// points to one writable `fmi3Float64`; `instance` is NULL or an instance this library returned and
/// has not freed (each valid for the call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guard(instance, Call::Fmi3DoStep, |inst| {
        // every out-argument is checked before the step, so that a refused call changes nothing
        for (p, name) in [
            (eventHandlingNeeded.is_null(), "eventHandlingNeeded"),
            (terminateSimulation.is_null(), "terminateSimulation"),
            (earlyReturn.is_null(), "earlyReturn"),
            (lastSuccessfulTime.is_null(), "lastSuccessfulTime"),
        ] {
            if p {
                return Err(FmuError::Null(name));
            }
        }
        inst.do_step(currentCommunicationPoint, communicationStepSize)?;
        // SAFETY: the four out-arguments were checked non-null above, and FMI 3.0 (fmi3DoStep) makes each
        // point to the importer's variable of that type for writing.
        unsafe {
            write(eventHandlingNeeded, fmi3False, "eventHandlingNeeded")?;
            write(terminateSimulation, fmi3False, "terminateSimulation")?;
            write(earlyReturn, fmi3False, "earlyReturn")?;
            write(lastSuccessfulTime, inst.last_successful_time(), "lastSuccessfulTime")
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Scheduled Execution (not provided)
// ---------------------------------------------------------------------------------------------

/// Not provided: no instance of Scheduled Execution exists. Returns fmi3Error.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status {
    let _ = (clockReference, activationTime);
    guard(instance, Call::Fmi3ActivateModelPartition, |_| {
        unsupported(Call::Fmi3ActivateModelPartition, "Scheduled Execution is not offered by this FMU")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_native_resource_path_becomes_the_file_uri_that_decodes_to_it() {
        assert_eq!(resource_uri("/tmp/x/resources/"), "file:///tmp/x/resources/");
        assert_eq!(resource_uri("/tmp/100%20/resources/"), "file:///tmp/100%2520/resources/");
        assert_eq!(resource_uri(""), "");
    }
}
