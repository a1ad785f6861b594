//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`),
//! spelled as the standard spells them so that the cbindgen header uses the
//! official typedefs (cbindgen.toml excludes every one of these names).
//!
//! The C enums (`fmi2Status`, `fmi2Type`, `fmi2StatusKind`) are plain
//! `c_uint`s here: a value an importer passes that is outside the enum must
//! not be undefined behaviour on the Rust side (gcc gives an enum without
//! negative items the type `unsigned int`).

#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the instance pointer handed to the importer.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's own pointer, passed back to its logger.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type fmi2Real = f64;
/// `fmi2Integer`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean` (`fmi2True` = 1, `fmi2False` = 0).
pub type fmi2Boolean = c_int;
/// `fmi2Char`.
pub type fmi2Char = c_char;
/// `fmi2String`.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`.
pub type fmi2Byte = c_char;
/// `fmi2Status` (a C enum).
pub type fmi2Status = c_uint;
/// `fmi2Type` (a C enum).
pub type fmi2Type = c_uint;
/// `fmi2StatusKind` (a C enum).
pub type fmi2StatusKind = c_uint;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
pub const fmi2Pending: fmi2Status = 5;

pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: variadic and printf-like; this FMU always calls it
/// with the format `"%s"` and the message as its one argument.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
>;
/// `fmi2CallbackAllocateMemory` (never called: canNotUseMemoryManagementFunctions).
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory` (never called).
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished` (never called: no asynchronous steps).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions`, copied at instantiation.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2EventInfo` (Model Exchange only; present for the signature of fmi2NewDiscreteStates).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2EventInfo {
    pub newDiscreteStatesNeeded: fmi2Boolean,
    pub terminateSimulation: fmi2Boolean,
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    pub nextEventTimeDefined: fmi2Boolean,
    pub nextEventTime: fmi2Real,
}

// ---------------------------------------------------------------------------------------------
// FMI 3.0 (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`)
// ---------------------------------------------------------------------------------------------

/// `fmi3Instance`: the instance pointer handed to the importer (the same `Instance` as FMI 2's).
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's own pointer, passed back to its logger.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: a saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference` (`uint32_t`).
pub type fmi3ValueReference = u32;
/// `fmi3Float32`.
pub type fmi3Float32 = f32;
/// `fmi3Float64`.
pub type fmi3Float64 = f64;
/// `fmi3Int8`.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`.
pub type fmi3Int32 = i32;
/// `fmi3UInt32`.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`.
pub type fmi3UInt64 = u64;
/// `fmi3Boolean`: C `bool` in the header. Taken as its one byte, not as a Rust `bool`, so that
/// a byte other than 0 or 1 from the importer is an error the FMU reports, not undefined
/// behaviour.
pub type fmi3Boolean = u8;
/// `fmi3Char`.
pub type fmi3Char = c_char;
/// `fmi3String`.
pub type fmi3String = *const fmi3Char;
/// `fmi3Byte` (`uint8_t`).
pub type fmi3Byte = u8;
/// `fmi3Binary`.
pub type fmi3Binary = *const fmi3Byte;
/// `fmi3Clock`: C `bool`, taken as its byte like [`fmi3Boolean`].
pub type fmi3Clock = u8;
/// `fmi3Status` (a C enum; the same numbers as `fmi2Status` up to fmi3Fatal).
pub type fmi3Status = c_uint;
/// `fmi3DependencyKind` (a C enum).
pub type fmi3DependencyKind = c_uint;
/// `fmi3IntervalQualifier` (a C enum).
pub type fmi3IntervalQualifier = c_uint;

pub const fmi3True: fmi3Boolean = 1;
pub const fmi3False: fmi3Boolean = 0;

pub const fmi3OK: fmi3Status = 0;
pub const fmi3Warning: fmi3Status = 1;
pub const fmi3Discard: fmi3Status = 2;
pub const fmi3Error: fmi3Status = 3;
pub const fmi3Fatal: fmi3Status = 4;

/// `fmi3LogMessageCallback`: not variadic, and without the instance name FMI 2 passes.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// `fmi3ClockUpdateCallback` (never called: no clocks).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3IntermediateUpdateCallback` (never called: providesIntermediateUpdate = false).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// `fmi3LockPreemptionCallback` (never called: no Scheduled Execution).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (never called).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
