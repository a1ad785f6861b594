//! The one in-process harness of the unit: an instance through the C ABI, created and
//! initialized exactly as an importer does (fmi2Instantiate … fmi2ExitInitializationMode),
//! with the one test logger, which records what reaches it. It keeps only the last few
//! messages and the longest lengths, so that the fuzz's 10⁵ calls do not pile up messages.
//! The conformance, robustness, limit, fuzz and allocation tests and the fmu_step bench
//! drive the unit through it.
#![allow(non_upper_case_globals)]
#![allow(dead_code)]

use crane::fmi::abi::*;
use crane::fmi::abi3::{fmi3FreeInstance, fmi3InstantiateCoSimulation, fmi3InstantiateModelExchange};
use crane::fmi::c_types::*;
use crane::fmi::description::{guid, instantiation_token};
use crane::fmi::variables::reference_of;
use std::ffi::{CStr, CString, c_void};
use std::sync::Mutex;

/// What the logger received.
#[derive(Debug, Default)]
pub struct Record {
    /// The last messages, newest last (status, category, message); at most [`KEEP`].
    pub last: Vec<(fmi2Status, String, String)>,
    /// Messages received.
    pub count: usize,
    /// Longest message and longest instance name received \[bytes\].
    pub longest_message: usize,
    pub longest_name: usize,
}

/// Messages kept in [`Record::last`].
pub const KEEP: usize = 16;

pub type Log = Mutex<Record>;

/// FMI's logger is variadic, which Rust cannot define: a function with the one `%s` argument
/// is ABI-compatible with that call on the targets we build for (the unit always passes "%s").
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    message: fmi2String,
) {
    // SAFETY: the unit passes back the componentEnvironment it was given, which `callbacks` set to a `&Log`
    // that the Logged (or the caller of callbacks) keeps boxed as long as the instance lives.
    let log = unsafe { &*(env as *const Log) };
    // SAFETY: the unit calls the logger with the instance name, category, format ("%s") and message as
    // NUL-terminated strings that live for the call (FMI 2.0 §2.1.5, fmi2CallbackLogger).
    let (name, format, category, message) = unsafe {
        (
            CStr::from_ptr(name).to_bytes().len(),
            CStr::from_ptr(format).to_string_lossy(),
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    assert_eq!(format, "%s");
    let mut r = log.lock().unwrap_or_else(|e| e.into_inner());
    r.count += 1;
    r.longest_message = r.longest_message.max(message.len());
    r.longest_name = r.longest_name.max(name);
    if r.last.len() == KEEP {
        r.last.remove(0);
    }
    r.last.push((status, category, message));
}

/// The FMI 3.0 logger into the same record (fmi3LogMessageCallback has no format argument and
/// no instance name).
pub unsafe extern "C" fn record3(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the unit passes back the instanceEnvironment `fmi3` gave it: the boxed `Log` of the Logged,
    // alive as long as the instance.
    let log = unsafe { &*(env as *const Log) };
    // SAFETY: the unit calls fmi3LogMessageCallback with the category and the message as NUL-terminated
    // strings that live for the call.
    let (category, message) = unsafe {
        (
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    let mut r = log.lock().unwrap_or_else(|e| e.into_inner());
    r.count += 1;
    r.longest_message = r.longest_message.max(message.len());
    if r.last.len() == KEEP {
        r.last.remove(0);
    }
    r.last.push((status, category, message));
}

/// The callbacks of an importer that logs into `log`.
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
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

/// The value reference of `name`.
pub fn vr(name: &str) -> fmi2ValueReference {
    reference_of(name).unwrap_or_else(|| panic!("no variable {name}"))
}

/// An instance with its logger, freed on drop.
pub struct Logged {
    pub c: fmi2Component,
    pub log: Box<Log>,
    /// FMI 2.0's callbacks, which must outlive the instance; None for an FMI 3.0 instance.
    _callbacks: Option<Box<fmi2CallbackFunctions>>,
}

impl Logged {
    /// A co-simulation instance named `name` (None if fmi2Instantiate refused).
    pub fn try_new(name: &str, logging_on: bool) -> Option<Logged> {
        Logged::try_of(name, fmi2CoSimulation, logging_on)
    }

    /// A Model Exchange instance (panics if refused).
    #[allow(dead_code)]
    pub fn model_exchange() -> Logged {
        Logged::try_of("me", fmi2ModelExchange, false).expect("fmi2Instantiate")
    }

    /// An instance of `fmu_type` named `name` (None if fmi2Instantiate refused).
    pub fn try_of(name: &str, fmu_type: fmi2Type, logging_on: bool) -> Option<Logged> {
        let log = Box::new(Log::default());
        let cb = Box::new(callbacks(&log));
        let guid = CString::new(guid()).unwrap();
        let name = CString::new(name).unwrap();
        // SAFETY: `name`, `guid` and the resource URI are NUL-terminated CStrings alive across the call,
        // and `cb` is a boxed fmi2CallbackFunctions that the returned Logged keeps as long as the instance
        // (FMI 2.0 requires the callbacks to outlive it).
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &*cb,
                fmi2False,
                logging_on as fmi2Boolean,
            )
        };
        (!c.is_null()).then(|| Logged { c, log, _callbacks: Some(cb) })
    }

    /// An FMI 3.0 instance named `name`, Model Exchange or Co-Simulation (without event mode or
    /// early return), logging into its record (None if the instantiation was refused).
    pub fn fmi3(name: &str, model_exchange: bool, logging_on: bool) -> Option<Logged> {
        let log = Box::new(Log::default());
        let token = CString::new(instantiation_token()).unwrap();
        let name = CString::new(name).unwrap();
        let env = &*log as *const Log as *mut c_void;
        let resources = c"/nonexistent/resources/".as_ptr();
        let on = logging_on as fmi3Boolean;
        // SAFETY: every string is NUL-terminated and outlives the call; `env` is the boxed log,
        // which the returned Logged keeps alive as long as the instance.
        let c = unsafe {
            if model_exchange {
                fmi3InstantiateModelExchange(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources,
                    0,
                    on,
                    env,
                    Some(record3),
                )
            } else {
                fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources,
                    0,
                    on,
                    fmi3False,
                    fmi3False,
                    std::ptr::null(),
                    0,
                    env,
                    Some(record3),
                    None,
                )
            }
        };
        (!c.is_null()).then(|| Logged { c, log, _callbacks: None })
    }

    /// Whether this is an FMI 3.0 instance.
    pub fn is_fmi3(&self) -> bool {
        self._callbacks.is_none()
    }

    /// Takes over an instance made by the caller's own fmi2Instantiate with these callbacks.
    pub fn from_parts(c: fmi2Component, log: Box<Log>, callbacks: Box<fmi2CallbackFunctions>) -> Logged {
        Logged { c, log, _callbacks: Some(callbacks) }
    }

    /// A co-simulation instance named "robust".
    pub fn new() -> Logged {
        Logged::try_new("robust", false).expect("fmi2Instantiate")
    }

    /// A co-simulation instance with or without debug logging (panics if refused).
    pub fn logging(logging_on: bool) -> Logged {
        Logged::try_new("test", logging_on).expect("fmi2Instantiate")
    }

    /// An instance with the Integer parameters set, the experiment from `start` (to `stop`)
    /// and initialized.
    pub fn initialized(integers: &[(&str, i32)], start: f64, stop: Option<f64>) -> Logged {
        let f = Logged::new();
        for (n, v) in integers {
            assert_eq!(f.set_integer(n, *v), fmi2OK, "{n} = {v}: {}", f.last_error());
        }
        let (defined, t_stop) = stop.map_or((0, 0.0), |t| (1, t));
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, start, defined, t_stop), fmi2OK, "{}", f.last_error());
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK, "{}", f.last_error());
        f
    }

    /// The last message logged with fmi2Error ("" if none).
    pub fn last_error(&self) -> String {
        self.errors().pop().unwrap_or_default()
    }

    /// The messages logged with fmi2Error among the last [`KEEP`], oldest first.
    pub fn errors(&self) -> Vec<String> {
        let r = self.log.lock().unwrap_or_else(|e| e.into_inner());
        r.last.iter().filter(|(s, ..)| *s == fmi2Error).map(|(.., m)| m.clone()).collect()
    }

    /// Messages the logger received so far.
    pub fn message_count(&self) -> usize {
        self.log.lock().unwrap_or_else(|e| e.into_inner()).count
    }

    /// SetupExperiment from 0 (no stop time) and enter/exit initialization; the status of
    /// the exit.
    pub fn initialize(&self) -> fmi2Status {
        assert_eq!(fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
        fmi2ExitInitializationMode(self.c)
    }

    /// fmi2DoStep from `t` by `h`.
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        fmi2DoStep(self.c, t, h, fmi2True)
    }

    pub fn set_real(&self, name: &str, v: f64) -> fmi2Status {
        // SAFETY: one value reference and one value, both locals that live across the call, for `nvr` = 1;
        // `self.c` is this Logged's live instance.
        unsafe { fmi2SetReal(self.c, &vr(name), 1, &v) }
    }

    pub fn set_integer(&self, name: &str, v: i32) -> fmi2Status {
        // SAFETY: one value reference and one value, both locals that live across the call, for `nvr` = 1;
        // `self.c` is this Logged's live instance.
        unsafe { fmi2SetInteger(self.c, &vr(name), 1, &v) }
    }

    pub fn set_string(&self, name: &str, v: &str) -> fmi2Status {
        let s = CString::new(v).unwrap();
        // SAFETY: one value reference and one pointer to the NUL-terminated `s`, which outlives the call,
        // for `nvr` = 1; `self.c` is this Logged's live instance.
        unsafe { fmi2SetString(self.c, &vr(name), 1, &s.as_ptr()) }
    }

    /// A Real variable's value, or the status when the get failed.
    pub fn real(&self, name: &str) -> Result<f64, fmi2Status> {
        let mut v = f64::NAN;
        // SAFETY: one value reference to read and one writable f64 `v`, both locals alive across the call,
        // for `nvr` = 1.
        match unsafe { fmi2GetReal(self.c, &vr(name), 1, &mut v) } {
            fmi2OK => Ok(v),
            s => Err(s),
        }
    }

    pub fn integer(&self, name: &str) -> Result<i32, fmi2Status> {
        let mut v = 0;
        // SAFETY: one value reference to read and one writable i32 `v`, both locals alive across the call,
        // for `nvr` = 1.
        match unsafe { fmi2GetInteger(self.c, &vr(name), 1, &mut v) } {
            fmi2OK => Ok(v),
            s => Err(s),
        }
    }

    /// A Real variable's value (panics with the logged error when the get fails).
    pub fn get_real(&self, name: &str) -> f64 {
        self.real(name).unwrap_or_else(|s| panic!("get {name}: status {s}: {}", self.last_error()))
    }

    /// An Integer variable's value (panics with the logged error when the get fails).
    pub fn get_integer(&self, name: &str) -> i32 {
        self.integer(name).unwrap_or_else(|s| panic!("get {name}: status {s}: {}", self.last_error()))
    }

    /// A new FMU state (panics if fmi2GetFMUstate fails).
    pub fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `s` is a writable fmi2FMUstate set to NULL, so the unit makes a new state; `self.c` is
        // this Logged's live instance.
        assert_eq!(unsafe { fmi2GetFMUstate(self.c, &mut s) }, fmi2OK, "{}", self.last_error());
        s
    }

    /// The serialized bytes of `state` (panics on failure).
    pub fn serialize(&self, state: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        // SAFETY: `size` is a writable local usize and `state` a state this instance handed out.
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.c, state, &mut size) }, fmi2OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            // SAFETY: `bytes` has exactly `size` bytes, the size fmi2SerializedFMUstateSize just gave for
            // `state`.
            unsafe { fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr() as *mut fmi2Byte, size) },
            fmi2OK
        );
        bytes
    }

    /// fmi2DeSerializeFMUstate of `bytes`: the new state, or the status.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<fmi2FMUstate, fmi2Status> {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` is a live slice of `bytes.len()` bytes and `s` a writable local fmi2FMUstate.
        match unsafe {
            fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut s)
        } {
            fmi2OK => Ok(s),
            st => Err(st),
        }
    }

    /// The instance's time (fmi2GetRealStatus cannot be asked in the error state).
    pub fn time(&self) -> f64 {
        // SAFETY: `self.c` is the non-null instance fmi2Instantiate or fmi3Instantiate… returned for this
        // Logged (try_of/fmi3 keep only non-null ones), a Box<Instance> not yet freed, and nothing else
        // uses it during this shared borrow.
        unsafe { &*(self.c as *const crane::fmi::instance::Instance) }.time()
    }
}

impl Drop for Logged {
    fn drop(&mut self) {
        if self.is_fmi3() { fmi3FreeInstance(self.c) } else { fmi2FreeInstance(self.c) }
    }
}

/// Runs `body` on its own thread and fails if it takes longer than `secs` (a hang, not a
/// slow machine: the bound is far above what any call should take).
pub fn bounded<T: Send + 'static>(secs: u64, what: &str, body: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    let h = std::thread::spawn(move || {
        let _ = tx.send(body());
    });
    match rx.recv_timeout(std::time::Duration::from_secs(secs)) {
        Ok(v) => {
            let _ = h.join();
            v
        }
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
            // the body panicked: re-raise its panic here
            match h.join() {
                Err(p) => std::panic::resume_unwind(p),
                Ok(()) => unreachable!("the body sends before it ends"),
            }
        }
        Err(_) => panic!("{what} did not return within {secs} s"),
    }
}
