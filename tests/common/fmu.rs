//! An instance through the C ABI, created and initialized exactly as an importer does
//! (fmi2Instantiate … fmi2ExitInitializationMode), for the tests and benches that drive
//! the unit in process.
#![allow(dead_code)]

use crane::fmi::abi::*;
use crane::fmi::c_types::*;
use crane::fmi::description::guid;
use crane::fmi::variables::reference_of;
use std::ffi::{CStr, CString};

/// A co-simulation instance named `name` with the Integer parameters `integers` set, the
/// experiment set up (with `stop` as stop time when given) and initialized. The callbacks
/// (no logger) live as long as the process.
pub fn initialized(name: &CStr, integers: &[(&str, i32)], stop: Option<f64>) -> fmi2Component {
    instantiated(name, integers, &[], stop)
}

/// [`initialized`] with the Real parameters `reals` set as well.
pub fn instantiated(
    name: &CStr,
    integers: &[(&str, i32)],
    reals: &[(&str, f64)],
    stop: Option<f64>,
) -> fmi2Component {
    let callbacks = Box::leak(Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }));
    let guid = CString::new(guid()).unwrap();
    let c = unsafe {
        fmi2Instantiate(name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), std::ptr::null(), callbacks, 0, 0)
    };
    assert!(!c.is_null());
    unsafe {
        for (n, v) in integers {
            assert_eq!(fmi2SetInteger(c, &reference_of(n).unwrap(), 1, v), fmi2OK, "{n} = {v}");
        }
        for (n, v) in reals {
            assert_eq!(fmi2SetReal(c, &reference_of(n).unwrap(), 1, v), fmi2OK, "{n} = {v}");
        }
        let (defined, t_stop) = stop.map_or((0, 0.0), |t| (1, t));
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, defined, t_stop), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    c
}
