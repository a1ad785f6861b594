//! Seeded random calls of the `extern "C"` functions of both versions, FMI 2.0 and FMI 3.0
//! (Co-Simulation and Model Exchange), as a hostile or careless importer would make them:
//! every call in every state, NaN/±inf/huge Reals, out-of-range Integers, enumerations and
//! Booleans, long strings, NULL where a caller can pass it, random, truncated and edited FMU
//! state blobs, settings at the ends of their ranges, and the robustness table's cases.
//!
//! Checked after every call: the status is one FMI defines (OK, Warning, Discard or Error:
//! this unit warns only when a live target cannot be re-planned, never returns Fatal or
//! Pending); a call the state machine does not allow in the instance's state is refused;
//! after an error the instance refuses what the error state must (steps, settings,
//! initialization) until reset or a restored state; a step that succeeds moves the time
//! forward and keeps it finite; a non-finite time or step is never accepted; every message
//! and instance name reaching the logger is bounded; every output or calculated parameter
//! read with OK is finite (else the test names the variable and the instance's last calls).
//!
//! The calls come in episodes of [`EPISODE_CALLS`], FMI 2.0 and FMI 3.0 in turn, run in
//! child processes of this test binary (see `common::child`), each under a 3 GiB address-space
//! limit (RLIMIT_AS), so that an allocation the unit should not make aborts the child, not
//! the harness; a watchdog fails the child when one call takes more than `FUZZ_BUDGET_S`
//! seconds (5 by default), naming the call and its arguments. A failed child fails the test
//! with the episode's number, seed and version, and the episode replayed alone with every
//! call traced (`FUZZ_TRACE=1`). `FUZZ_CALLS` sets the number of calls (10⁵ by default;
//! `tools/test.sh` runs 10⁶ as its own step and a shorter run under valgrind);
//! `FUZZ_CASES=a,b` draws only the cases named; `FUZZ_JOBS` children run at once (1). The
//! seeds are fixed, so every run makes the same calls. Calls are named in the reports by
//! their FMI 2.0 names, prefixed with the version: under FMI 3.0 the corresponding fmi3
//! function was called (SetReal: fmi3SetFloat64, SetupExperiment: fmi3EnterInitializationMode).
//!
//! The cases are tables of named functions with weights ([`cases`], the ones both versions
//! share, and each version's own, [`Own::OWN`]): a new case is one function and one row. The
//! parameter values drawn in the bulk keep designs cheap (at most 3 modes, the commands that
//! design in milliseconds); the expensive designs run as one case every [`EXPENSIVE_EVERY`]
//! calls. The reproducers of the million-call fuzz at 37cc601 ([`reproducers`]) are named
//! cases run each in its own child, in both versions.

#![allow(non_upper_case_globals)]

mod common;

use common::child;
use common::logged::{Log, Logged, record3, vr};
use common::version::{State, Status, V2, V3, Version};
use crane::fmi::abi::*;
use crane::fmi::abi3::*;
use crane::fmi::c_types::*;
use crane::fmi::description::{guid, instantiation_token};
use crane::fmi::fmu_state::SavedState;
use crane::fmi::instance::{Instance, MAX_STEP_SIZE};
use crane::fmi::logger::{MAX_MESSAGE_BYTES, MAX_NAME_BYTES};
use crane::fmi::settings::MAX_STRING_BYTES;
use crane::fmi::variables::{Causality, by_reference, table};
use crane::registry::Value;
use std::collections::VecDeque;
use std::ffi::{CString, c_char, c_void};
use std::marker::PhantomData;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Calls in one episode (one child process holds one or more whole episodes).
const EPISODE_CALLS: usize = 200;
/// One expensive design (sine, zvmm, tozv, robust, 30 modes) every this many calls: the
/// episodes whose number is one less than a multiple of `EXPENSIVE_EVERY / EPISODE_CALLS`
/// begin with one.
const EXPENSIVE_EVERY: usize = 5_000;
/// Instances alive at once.
const POOL: usize = 3;
/// The calls kept for a failure's report.
const HISTORY: usize = 24;

/// What the watchdog watches: the call under way, since when (wall clock and the calling
/// thread's CPU time [s]).
static CURRENT: Mutex<Option<(Instant, f64, String)>> = Mutex::new(None);
/// The CPU-time clock of the thread that makes the calls (see [`start_watchdog`]).
static CALLER_CLOCK: std::sync::OnceLock<libc::clockid_t> = std::sync::OnceLock::new();

/// The CPU time of `clock` [s].
fn cpu_seconds(clock: libc::clockid_t) -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the one timespec passed.
    let r = unsafe { libc::clock_gettime(clock, &mut t) };
    assert_eq!(r, 0, "clock_gettime: {}", std::io::Error::last_os_error());
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Hands the call `desc` to the watchdog.
fn watch(desc: String) {
    let cpu = CALLER_CLOCK.get().map_or(0.0, |&c| cpu_seconds(c));
    *CURRENT.lock().unwrap() = Some((Instant::now(), cpu, desc));
}

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The state the harness expects an instance to be in (its own reading of FMI 2.0 §4.2.4).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
    /// After restoring a state of unknown content: no expectation until Reset or a known state.
    Unknown,
}

/// The kinds of call, for the state-machine check.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Setup,
    EnterInit,
    ExitInit,
    DoStep,
    Terminate,
    Set,
    Get,
    Status,
    /// Allowed in every state (FMU states, logging, reset, unsupported functions).
    Any,
}

/// Whether the standard of `V` says the call must be refused in `mode`.
fn must_refuse<V: Version>(kind: Kind, mode: Expect) -> bool {
    use Expect::*;
    match (kind, mode) {
        (_, Unknown) | (Kind::Any, _) => false,
        (Kind::Setup | Kind::EnterInit, m) => m != Instantiated,
        (Kind::ExitInit, m) => m != Init,
        (Kind::DoStep | Kind::Terminate, m) => m != Step,
        (Kind::Set, m) => matches!(m, Terminated | Error),
        (Kind::Get, m) => m == Instantiated && !V::GET_WHEN_INSTANTIATED,
        (Kind::Status, m) => !matches!(m, Step | Terminated),
    }
}

struct Inst {
    f: Logged,
    mode: Expect,
    /// States handed out by this instance, with the mode they hold (Unknown: not known).
    states: Vec<(State, Expect)>,
    /// The last calls made on this instance, for the report of a failure.
    history: VecDeque<String>,
}

impl Inst {
    fn new(f: Logged) -> Inst {
        Inst { f, mode: Expect::Instantiated, states: Vec::new(), history: VecDeque::with_capacity(HISTORY) }
    }
}

/// A serialized state and the mode it holds.
#[derive(Clone)]
struct Blob {
    bytes: Vec<u8>,
    mode: Expect,
}

struct Ctx<V> {
    rng: fastrand::Rng,
    pool: Vec<Option<Inst>>,
    blobs: Vec<Blob>,
    calls: usize,
    /// Outcomes seen, for the summary: (case, status) counts.
    statuses: [usize; 6],
    longest_message: usize,
    longest_name: usize,
    /// Print every call to standard error before it is made (`FUZZ_TRACE=1`, a replay).
    trace: bool,
    _version: PhantomData<V>,
}

/// Interesting Reals: the non-finite, the huge, the tiny, signs, and a few ordinary ones.
fn any_real(rng: &mut fastrand::Rng) -> f64 {
    const VALUES: [f64; 16] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        1e-3,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        1e8,
        1e-9,
    ];
    if rng.u8(..) < 32 { f64::from_bits(rng.u64(..)) } else { VALUES[rng.usize(..VALUES.len())] }
}

/// Values for a parameter that keep a design cheap when accepted (the core's own bounds on
/// costly inputs are another table's rows): ordinary values near the default, or values
/// the parameter checks refuse (non-finite, zero, negative).
fn param_real(rng: &mut fastrand::Rng, default: f64) -> f64 {
    const BAD: [f64; 6] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1.0, -0.0];
    match rng.u8(..4) {
        0 => BAD[rng.usize(..BAD.len())],
        1 => default,
        _ => default * [0.5, 0.8, 1.25, 2.0][rng.usize(..4)],
    }
}

/// Integer values for `name`: cheap valid ones and out-of-range ones.
fn param_int(rng: &mut fastrand::Rng, name: &str) -> i32 {
    const OUT: [i32; 5] = [i32::MIN, -1, 0, 99, i32::MAX];
    if rng.u8(..4) == 0 {
        return OUT[rng.usize(..OUT.len())];
    }
    match name {
        "n_modes" => rng.i32(1..=3),
        "n_design" => rng.i32(0..=3),
        // torb, msic, external, zv, zvd, mzv: designed in milliseconds; target, joystick: a
        // re-plan of at most a metre or a shaper
        "command" => [1, 2, 3, 7, 8, 12, 14, 15][rng.usize(..8)],
        "decel" | "model" => rng.i32(1..=2),
        "shaper_modes" => rng.i32(0..=2),
        "sine_terms" => rng.i32(1..=8),
        "robust_samples" => rng.i32(1..=3),
        _ => rng.i32(-2..=40),
    }
}

fn script() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/pick_place.rhai").to_string()
}

fn any_string(rng: &mut fastrand::Rng) -> String {
    match rng.u8(..7) {
        0 => String::new(),
        1 => "m".repeat(MAX_STRING_BYTES + 1 + rng.usize(..100_000)),
        2 => format!("/nonexistent/{}", "p".repeat(MAX_STRING_BYTES - 13)),
        3 => "pick_place.rhai".into(),
        4 => script(),
        5 => "/nonexistent/x.rhai".into(),
        _ => "ü%s%n\u{1F600}".repeat(rng.usize(..50)),
    }
}

impl<V: Version> Ctx<V> {
    fn new(seed: u64) -> Ctx<V> {
        Ctx {
            rng: fastrand::Rng::with_seed(seed),
            pool: (0..POOL).map(|_| None).collect(),
            blobs: Vec::new(),
            calls: 0,
            statuses: [0; 6],
            longest_message: 0,
            longest_name: 0,
            trace: std::env::var_os("FUZZ_TRACE").is_some(),
            _version: PhantomData,
        }
    }

    /// Notes a call about to be made: for the watchdog and the trace.
    fn begin(&mut self, desc: &str) {
        if self.trace {
            eprintln!("fuzz call: {desc}");
        }
        watch(format!("{}: {desc}", V::NAME));
    }

    /// The last calls made on instance `i`, oldest first, one a line.
    fn preceding(&self, i: usize) -> String {
        let inst = self.pool[i].as_ref().unwrap();
        inst.history.iter().map(|d| format!("\n    {d}")).collect()
    }

    /// Runs one C call under the watchdog and checks the status against the expected mode of
    /// instance `i` (if any); updates the mode on an error.
    fn call(
        &mut self,
        i: Option<usize>,
        kind: Kind,
        what: impl FnOnce() -> String,
        f: impl FnOnce() -> Status,
    ) -> Status {
        let desc = what();
        self.begin(&desc);
        let st = f();
        *CURRENT.lock().unwrap() = None;
        if self.trace {
            eprintln!("fuzz call: -> status {st}");
        }
        self.calls += 1;
        assert!(matches!(st, fmi2OK | fmi2Warning | fmi2Discard | fmi2Error), "{desc}: status {st}");
        self.statuses[st as usize] += 1;
        if let Some(i) = i {
            let inst = self.pool[i].as_mut().expect("a live instance");
            if inst.history.len() == HISTORY {
                inst.history.pop_front();
            }
            inst.history.push_back(desc);
            let desc = inst.history.back().unwrap();
            if must_refuse::<V>(kind, inst.mode) {
                assert_eq!(st, fmi2Error, "{desc} must be refused in {:?}", inst.mode);
            }
            if st == fmi2Error {
                inst.mode = Expect::Error;
            }
        }
        st
    }

    fn live(&mut self) -> Option<usize> {
        let live: Vec<usize> = (0..POOL).filter(|&i| self.pool[i].is_some()).collect();
        if live.is_empty() { None } else { Some(live[self.rng.usize(..live.len())]) }
    }

    fn c(&self, i: usize) -> *mut c_void {
        self.pool[i].as_ref().unwrap().f.c
    }

    fn inst(&mut self, i: usize) -> &mut Inst {
        self.pool[i].as_mut().unwrap()
    }

    fn time(&self, i: usize) -> f64 {
        // SAFETY: `self.c(i)` is the non-null instance of a live pool entry (c() unwraps it), a
        // Box<Instance> the unit made and has not freed, not used elsewhere during this shared borrow.
        unsafe { &*(self.c(i) as *const Instance) }.time()
    }

    fn free(&mut self, i: usize) {
        if let Some(inst) = self.pool[i].take() {
            let r = inst.f.log.lock().unwrap();
            self.longest_message = self.longest_message.max(r.longest_message);
            self.longest_name = self.longest_name.max(r.longest_name);
            assert!(r.longest_message <= MAX_MESSAGE_BYTES, "a message of {} bytes", r.longest_message);
            assert!(r.longest_name <= MAX_NAME_BYTES, "an instance name of {} bytes", r.longest_name);
            drop(r);
            let c = inst.f.c;
            self.begin("fmi2FreeInstance");
            drop(inst); // Logged's drop frees the instance
            *CURRENT.lock().unwrap() = None;
            let _ = c;
            self.calls += 1;
        }
    }

    /// A slot for a new instance (frees one when all are taken).
    fn slot(&mut self) -> usize {
        match (0..POOL).find(|&i| self.pool[i].is_none()) {
            Some(i) => i,
            None => {
                let i = self.rng.usize(..POOL);
                self.free(i);
                i
            }
        }
    }

    /// A new instance, set up and initialized with cheap parameters, in slot `i`.
    fn fresh(&mut self, integers: &[(&str, i32)], start: f64) -> usize {
        self.fresh_with(integers, &[], start)
    }

    /// [`Ctx::fresh`] with Real parameters set as well.
    fn fresh_with(&mut self, integers: &[(&str, i32)], reals: &[(&str, f64)], start: f64) -> usize {
        let i = self.slot();
        let f = V::instantiate("fuzz", false, self.rng.bool()).expect("instantiate");
        self.pool[i] = Some(Inst::new(f));
        for (n, v) in integers {
            let c = self.c(i);
            let st = self.call(
                Some(i),
                Kind::Set,
                || format!("fmi2SetInteger({n} = {v})"),
                // SAFETY: one reference (a temporary alive inside the call) and one value `v`, for `n` = 1;
                // `c` is the live instance just put in the pool.
                || unsafe { V::set_integer(c, &vr(n), 1, v) },
            );
            assert_eq!(st, fmi2OK);
        }
        for (n, v) in reals {
            let c = self.c(i);
            let st = self.call(
                Some(i),
                Kind::Set,
                || format!("fmi2SetReal({n} = {v})"),
                // SAFETY: one reference (a temporary alive inside the call) and one value `v`, for `n` = 1;
                // `c` is the live instance just put in the pool.
                || unsafe { V::set_real(c, &vr(n), 1, v) },
            );
            assert_eq!(st, fmi2OK);
        }
        let c = self.c(i);
        self.initialize(i, start);
        let st = self.call(
            Some(i),
            Kind::ExitInit,
            || format!("fmi2ExitInitializationMode after {integers:?}"),
            || V::exit_initialization(c),
        );
        assert_eq!(st, fmi2OK, "{}", self.pool[i].as_ref().unwrap().f.last_error());
        self.inst(i).mode = Expect::Step;
        i
    }

    /// The experiment from `start` (no tolerance, no stop time) and initialization mode, both
    /// asserted OK.
    fn initialize(&mut self, i: usize, start: f64) {
        let c = self.c(i);
        if V::SEPARATE_SETUP {
            let st = self.call(
                Some(i),
                Kind::Setup,
                || format!("fmi2SetupExperiment(start {start})"),
                || V::experiment(c, 0, 0.0, start, 0, 0.0),
            );
            assert_eq!(st, fmi2OK);
            let st = self.call(
                Some(i),
                Kind::EnterInit,
                || "fmi2EnterInitializationMode".into(),
                || V::enter_initialization(c),
            );
            assert_eq!(st, fmi2OK);
        } else {
            let st = self.call(
                Some(i),
                Kind::EnterInit,
                || format!("fmi3EnterInitializationMode(start {start})"),
                || V::experiment(c, 0, 0.0, start, 0, 0.0),
            );
            assert_eq!(st, fmi2OK);
        }
        self.inst(i).mode = Expect::Init;
    }

    /// Fails unless every Real read with OK that is an output or a calculated parameter is
    /// finite, naming the variable and the calls that led there.
    fn check_finite(&self, i: usize, st: Status, vrs: &[u32], values: &[f64]) {
        if st != fmi2OK {
            return;
        }
        for (&r, &v) in vrs.iter().zip(values) {
            let Some(var) = by_reference(r) else { continue };
            if matches!(var.causality, Causality::Output | Causality::CalculatedParameter) {
                assert!(
                    v.is_finite(),
                    "{}: {} = {v} read with OK; the instance's calls:{}",
                    V::NAME,
                    var.name,
                    self.preceding(i)
                );
            }
        }
    }

    /// Reads `names` with one get of Reals, checks them (see [`Ctx::check_finite`]); the
    /// status and the values.
    fn read(&mut self, i: usize, names: &[&str]) -> (Status, Vec<f64>) {
        let c = self.c(i);
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        let st = self.call(
            Some(i),
            Kind::Get,
            || {
                if names.len() > 8 {
                    format!("fmi2GetReal(the {} outputs and calculated parameters)", names.len())
                } else {
                    format!("fmi2GetReal({names:?})")
                }
            },
            // SAFETY: `vrs` and `out` are vectors of the same length `vrs.len()`, alive across the call;
            // `c` is a live pool instance.
            || unsafe { V::get_real(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
        );
        self.check_finite(i, st, &vrs, &out);
        (st, out)
    }

    fn do_step(&mut self, i: usize, t: f64, h: f64) -> Status {
        let c = self.c(i);
        let before = self.time(i);
        let st = self.call(
            Some(i),
            Kind::DoStep,
            || format!("fmi2DoStep({t:e}, {h:e}) at time {before:e}"),
            || V::do_step(c, t, h),
        );
        let after = self.time(i);
        assert!(after.is_finite(), "fmi2DoStep({t}, {h}) made the time {after}");
        if !(t.is_finite() && h.is_finite()) || h > MAX_STEP_SIZE {
            assert_eq!(st, fmi2Error, "fmi2DoStep({t}, {h}) accepted");
        }
        if st == fmi2OK || st == fmi2Warning {
            assert!(after > before, "fmi2DoStep({t}, {h}) returned {st} and the time stayed at {before}");
            self.inst(i).mode = Expect::Step;
        } else {
            assert_eq!(after, before, "a refused fmi2DoStep({t}, {h}) moved the time");
        }
        st
    }

    fn get_state(&mut self, i: usize) -> Option<State> {
        let c = self.c(i);
        let mut s: State = std::ptr::null_mut();
        let st = self.call(
            Some(i),
            Kind::Any,
            || "fmi2GetFMUstate(new)".into(),
            // SAFETY: `s` is a writable local State holding NULL, so the unit makes a new state; `c` is a
            // live pool instance.
            || unsafe { V::get_state(c, &mut s) },
        );
        (st == fmi2OK).then(|| {
            let mode = self.inst(i).mode;
            self.inst(i).states.push((s, mode));
            s
        })
    }

    fn serialize(&mut self, i: usize, s: State) -> Option<Vec<u8>> {
        let c = self.c(i);
        let mut size = 0usize;
        if self.call(
            Some(i),
            Kind::Any,
            || "fmi2SerializedFMUstateSize".into(),
            // SAFETY: `size` is a writable local usize; `s` is any state pointer, which the unit looks up
            // in its own table and never dereferences.
            || unsafe { V::serialized_size(c, s, &mut size) },
        ) != fmi2OK
        {
            return None;
        }
        let mut bytes = vec![0u8; size];
        let st = self.call(
            Some(i),
            Kind::Any,
            || format!("fmi2SerializeFMUstate({size} bytes)"),
            // SAFETY: `bytes` has exactly `size` bytes, the size the unit just gave for `s`.
            || unsafe { V::serialize(c, s, bytes.as_mut_ptr(), size) },
        );
        (st == fmi2OK).then_some(bytes)
    }

    /// Deserializes `bytes` in instance `i`; the new state is recorded with `mode`.
    fn deserialize(&mut self, i: usize, bytes: &[u8], mode: Expect) -> Option<State> {
        let c = self.c(i);
        let mut s: State = std::ptr::null_mut();
        let n = bytes.len();
        let st = self.call(
            Some(i),
            Kind::Any,
            || format!("fmi2DeSerializeFMUstate({n} bytes)"),
            // SAFETY: `bytes` holds `n` = bytes.len() readable bytes and `s` is a writable local State.
            || unsafe { V::deserialize(c, bytes.as_ptr(), n, &mut s) },
        );
        (st == fmi2OK).then(|| {
            self.inst(i).states.push((s, mode));
            s
        })
    }

    fn set_state(&mut self, i: usize, k: usize) -> fmi2Status {
        let c = self.c(i);
        let (s, mode) = self.inst(i).states[k];
        let st = self.call(
            Some(i),
            Kind::Any,
            || format!("fmi2SetFMUstate(state holding {mode:?})"),
            || V::set_state(c, s),
        );
        if st == fmi2OK {
            self.inst(i).mode = mode;
        }
        st
    }

    fn step_some(&mut self, i: usize, n: usize) {
        for _ in 0..n {
            let t = self.time(i);
            let h = [1e-3, 0.01, 0.1, 0.5][self.rng.usize(..4)];
            self.do_step(i, t, h);
        }
    }
}

type Case<V> = fn(&mut Ctx<V>);

/// The cases both versions share, named, with their weights. Add a row to add a case; a
/// version's own cases are its [`Own::OWN`].
fn cases<V: Own>() -> Vec<(&'static str, u32, Case<V>)> {
    let shared: [(&'static str, u32, Case<V>); 29] = [
        ("free_instance", 2, case_free_instance),
        ("setup_experiment", 6, case_setup_experiment),
        ("enter_initialization", 6, case_enter_init),
        ("exit_initialization", 6, case_exit_init),
        ("terminate", 2, case_terminate),
        ("reset", 3, case_reset),
        ("set_real", 10, case_set_real),
        ("set_integer", 8, case_set_integer),
        ("set_boolean", 3, case_set_boolean),
        ("set_string", 3, case_set_string),
        ("get_values", 10, case_get_values),
        ("get_outputs", 4, case_get_outputs),
        ("do_step", 20, case_do_step),
        ("get_state", 4, case_get_state),
        ("set_state", 4, case_set_state),
        ("free_state", 3, case_free_state),
        ("serialize_state", 3, case_serialize),
        ("deserialize_blob", 6, case_deserialize),
        ("debug_logging", 2, case_debug_logging),
        ("null_instance", 1, case_null_instance),
        ("row4_non_finite_step", 2, case_row4),
        ("row9_edited_blob", 2, case_row9),
        ("row10_non_finite_settings_round_trip", 1, case_row10),
        ("row11_long_strings", 1, case_row11),
        ("row12_step_without_progress", 1, case_row12),
        ("model_exchange", 4, case_model_exchange),
        ("live_commands", 1, case_live),
        ("core_limits_rows_1_2_3_5_7_8", 1, case_core_limits),
        ("extreme_settings", 2, case_extreme_settings),
    ];
    shared.into_iter().chain(V::OWN.iter().copied()).collect()
}

/// A version's own cases: instantiation and the calls the other version does not have.
trait Own: Version + Sized {
    const OWN: &'static [(&'static str, u32, Case<Self>)];
}

impl Own for V2 {
    const OWN: &'static [(&'static str, u32, Case<V2>)] =
        &[("instantiate", 4, case_instantiate), ("status_and_unsupported", 5, case_status_and_unsupported)];
}

impl Own for V3 {
    const OWN: &'static [(&'static str, u32, Case<V3>)] =
        &[("instantiate", 4, case_instantiate3), ("unsupported", 3, case_unsupported3)];
}

/// Run every [`EXPENSIVE_EVERY`] calls, not drawn: designs that take up to a few seconds.
fn expensive<V: Version>() -> [(&'static str, Case<V>); 1] {
    [("expensive_design", case_expensive)]
}

fn case_instantiate(x: &mut Ctx<V2>) {
    let i = x.slot();
    let rng = &mut x.rng;
    let name = match rng.u8(..4) {
        0 => "n".repeat(rng.usize(..300_000)),
        1 => String::new(),
        _ => "fuzz".into(),
    };
    let fmu_type = [fmi2CoSimulation, fmi2CoSimulation, fmi2ModelExchange, 7, u32::MAX][rng.usize(..5)];
    let right = CString::new(guid()).unwrap();
    let wrong = c"{not-the-guid}";
    let guid_kind = rng.u8(..6);
    let logging = [0, 1, 2, -1][rng.usize(..4)];
    let null_name = rng.u8(..10) == 0;
    let null_functions = rng.u8(..10) == 0;
    let resources =
        [c"file:///nonexistent/resources".as_ptr(), std::ptr::null(), c"::".as_ptr()][rng.usize(..3)];
    let log = Box::new(Log::default());
    let cb = Box::new(common::logged::callbacks(&log));
    let cname = CString::new(name.clone()).unwrap();
    let g = match guid_kind {
        0 => wrong.as_ptr(),
        1 => std::ptr::null(),
        _ => right.as_ptr(),
    };
    let n_ptr = if null_name { std::ptr::null() } else { cname.as_ptr() };
    let f_ptr: *const fmi2CallbackFunctions = if null_functions { std::ptr::null() } else { &*cb };
    let known_type = fmu_type == fmi2CoSimulation || fmu_type == fmi2ModelExchange;
    let expect_ok = !null_name && !null_functions && known_type && guid_kind >= 2;
    watch(format!("fmi2Instantiate(name of {} bytes, type {fmu_type})", name.len()));
    // SAFETY: `n_ptr` is NULL or the live CString `cname`, `g` NULL or a live NUL-terminated GUID,
    // `resources` a C string literal or NULL, and `f_ptr` NULL or the boxed callbacks, which the pool keeps
    // as long as an instance made from them: each is what FMI 2.0 allows an importer to pass.
    let c = unsafe { fmi2Instantiate(n_ptr, fmu_type, g, resources, f_ptr, 0, logging) };
    *CURRENT.lock().unwrap() = None;
    x.calls += 1;
    assert_eq!(!c.is_null(), expect_ok, "fmi2Instantiate(type {fmu_type}, guid kind {guid_kind})");
    let r = log.lock().unwrap();
    assert!(r.longest_message <= MAX_MESSAGE_BYTES && r.longest_name <= MAX_NAME_BYTES);
    drop(r);
    if !c.is_null() && fmu_type == fmi2ModelExchange {
        // the pool's expectations are Co-Simulation's; Model Exchange has its own case
        fmi2FreeInstance(c);
    } else if !c.is_null() {
        let f = Logged::from_parts(c, log, cb);
        x.pool[i] = Some(Inst::new(f));
    }
}

/// fmi3InstantiateCoSimulation, fmi3InstantiateModelExchange and
/// fmi3InstantiateScheduledExecution with names long, empty or NULL, tokens right, wrong or
/// NULL, the flags the unit refuses, and NULL or real loggers.
fn case_instantiate3(x: &mut Ctx<V3>) {
    let i = x.slot();
    let rng = &mut x.rng;
    let name = match rng.u8(..4) {
        0 => "n".repeat(rng.usize(..300_000)),
        1 => String::new(),
        _ => "fuzz".into(),
    };
    let kind = [0, 0, 0, 1, 2][rng.usize(..5)]; // Co-Simulation, Model Exchange, Scheduled
    let right = CString::new(instantiation_token()).unwrap();
    let token_kind = rng.u8(..6);
    let null_name = rng.u8(..10) == 0;
    let null_logger = rng.u8(..10) == 0;
    let (event_mode, early) = (rng.u8(..8) == 0, rng.u8(..8) == 0);
    let required = [0u32, 1];
    let n_required = if rng.u8(..8) == 0 { 1 } else { 0 };
    let logging = rng.bool() as u8;
    let log = Box::new(Log::default());
    let cname = CString::new(name.clone()).unwrap();
    let token = match token_kind {
        0 => c"{not-the-token}".as_ptr(),
        1 => std::ptr::null(),
        _ => right.as_ptr(),
    };
    let n_ptr = if null_name { std::ptr::null() } else { cname.as_ptr() };
    let env = &*log as *const Log as *mut c_void;
    let logger: fmi3LogMessageCallback = if null_logger { None } else { Some(record3) };
    let resources = [c"/nonexistent/resources/".as_ptr(), std::ptr::null()][rng.usize(..2)];
    let expect_ok = !null_name
        && token_kind >= 2
        && (kind == 1 || (kind == 0 && !event_mode && !early && n_required == 0));
    x.begin(&format!(
        "fmi3Instantiate[{kind}](name of {} bytes, token kind {token_kind}, event mode {event_mode}, early \
         return {early}, {n_required} required, logger {})",
        name.len(),
        !null_logger
    ));
    // SAFETY: every pointer is NULL or a live NUL-terminated string or array of the length given.
    let c = unsafe {
        match kind {
            0 => fmi3InstantiateCoSimulation(
                n_ptr,
                token,
                resources,
                0,
                logging,
                event_mode as u8,
                early as u8,
                required.as_ptr(),
                n_required,
                env,
                logger,
                None,
            ),
            1 => fmi3InstantiateModelExchange(n_ptr, token, resources, 0, logging, env, logger),
            _ => fmi3InstantiateScheduledExecution(
                n_ptr, token, resources, 0, logging, env, logger, None, None, None,
            ),
        }
    };
    *CURRENT.lock().unwrap() = None;
    x.calls += 1;
    assert_eq!(
        !c.is_null(),
        expect_ok,
        "fmi3Instantiate[{kind}](token kind {token_kind}, name null {null_name})"
    );
    if !c.is_null() {
        // the pool's instance is re-made with the harness's logger; this one is freed
        fmi3FreeInstance(c);
        x.calls += 1;
        if kind == 0 && !null_logger {
            let f = V3::instantiate("fuzz", false, logging != 0).expect("instantiate");
            x.pool[i] = Some(Inst::new(f));
        }
    }
}

/// FMI 3.0 calls a Co-Simulation instance without event mode does not offer, or of types it
/// has no variables of: each is fmi3Error, in any state.
fn case_unsupported3(x: &mut Ctx<V3>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    let which = x.rng.u8(..8);
    let vrs = [0u32, 1];
    let mut buf = [0u8; 64];
    let mut f = [0.0f64; 4];
    let st = x.call(
        Some(i),
        Kind::Any,
        || format!("fmi3 unsupported #{which}"),
        // SAFETY: every pointer is to a live local (`vrs` holds the 1 or 4 references counted, `buf` 64
        // bytes and `f` four f64 for the most any of these reads or writes); none of these calls is
        // offered, so the unit refuses each before it touches its arrays.
        || unsafe {
            match which {
                0 => fmi3GetFloat32(c, vrs.as_ptr(), 1, buf.as_mut_ptr() as *mut f32, 1),
                1 => fmi3SetUInt16(c, vrs.as_ptr(), 1, buf.as_ptr() as *const u16, 1),
                2 => fmi3GetClock(c, vrs.as_ptr(), 1, buf.as_mut_ptr()),
                3 => fmi3EnterConfigurationMode(c),
                4 => fmi3EnterEventMode(c),
                5 => fmi3UpdateDiscreteStates(
                    c,
                    buf.as_mut_ptr(),
                    buf.as_mut_ptr().add(1),
                    buf.as_mut_ptr().add(2),
                    buf.as_mut_ptr().add(3),
                    buf.as_mut_ptr().add(4),
                    f.as_mut_ptr(),
                ),
                6 => fmi3SetTime(c, 1.0),
                _ => fmi3GetContinuousStateDerivatives(c, f.as_mut_ptr(), 4),
            }
        },
    );
    assert_eq!(st, fmi3Error, "fmi3 unsupported call #{which} returned {st}");
}

fn case_free_instance<V: Version>(x: &mut Ctx<V>) {
    match x.live() {
        Some(i) if x.rng.u8(..4) != 0 => x.free(i),
        _ => {
            V::free_instance(std::ptr::null_mut());
            x.calls += 1;
        }
    }
}

fn case_setup_experiment<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let rng = &mut x.rng;
    let tol_defined = [0, 1, 2][rng.usize(..3)];
    let tol = if rng.bool() { 1e-6 } else { any_real(rng) };
    let start = if rng.bool() { 0.0 } else { any_real(rng) };
    let stop_defined = [0, 1, -3][rng.usize(..3)];
    let stop = match rng.u8(..3) {
        0 => start + 10.0,
        1 => any_real(rng),
        _ => start + 1.0,
    };
    let c = x.c(i);
    let mode = x.inst(i).mode;
    // FMI 3.0 sets the experiment as it enters initialization mode
    let kind = if V::SEPARATE_SETUP { Kind::Setup } else { Kind::EnterInit };
    let st = x.call(
        Some(i),
        kind,
        || format!("fmi2SetupExperiment({tol_defined}, {tol:e}, {start:e}, {stop_defined}, {stop:e})"),
        || V::experiment(c, tol_defined, tol, start, stop_defined, stop),
    );
    if st == fmi2OK && !V::SEPARATE_SETUP {
        x.inst(i).mode = Expect::Init;
    }
    if mode == Expect::Instantiated {
        let ok = start.is_finite()
            && (stop_defined == 0 || (stop.is_finite() && stop >= start))
            && (tol_defined == 0 || (tol.is_finite() && tol > 0.0));
        assert_eq!(
            st == fmi2OK,
            ok,
            "fmi2SetupExperiment({tol_defined}, {tol}, {start}, {stop_defined}, {stop})"
        );
    }
}

fn case_enter_init<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    if x.call(
        Some(i),
        Kind::EnterInit,
        || "fmi2EnterInitializationMode".into(),
        || V::enter_initialization(c),
    ) == fmi2OK
    {
        x.inst(i).mode = Expect::Init;
    }
}

fn case_exit_init<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    if x.call(Some(i), Kind::ExitInit, || "fmi2ExitInitializationMode".into(), || V::exit_initialization(c))
        == fmi2OK
    {
        x.inst(i).mode = Expect::Step;
    }
}

fn case_terminate<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    if x.call(Some(i), Kind::Terminate, || "fmi2Terminate".into(), || V::terminate(c)) == fmi2OK {
        x.inst(i).mode = Expect::Terminated;
    }
}

fn case_reset<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    let st = x.call(Some(i), Kind::Any, || "fmi2Reset".into(), || V::reset(c));
    assert_eq!(st, fmi2OK, "fmi2Reset is allowed in every state");
    x.inst(i).mode = Expect::Instantiated;
}

/// A value reference: mostly a variable's, sometimes one past the table or random.
fn any_vr(rng: &mut fastrand::Rng) -> u32 {
    let n = table().len() as u32;
    match rng.u8(..10) {
        0 => n + rng.u32(..3),
        1 => rng.u32(..),
        _ => rng.u32(..n),
    }
}

fn case_set_real<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let rng = &mut x.rng;
    let n = rng.usize(..4);
    let vrs: Vec<u32> = (0..n).map(|_| any_vr(rng)).collect();
    let values: Vec<f64> = vrs
        .iter()
        .map(|&r| match table().get(r as usize) {
            Some(v) if v.name == "u_acc_ext" => any_real(rng),
            Some(v) => match v.start() {
                Some(crane::fmi::variables::Start::Real(d)) if d != 0.0 => param_real(rng, d),
                // zero defaults (initial state, design overrides): small values or refused ones
                _ => [0.0, 0.05, f64::NAN, f64::INFINITY, -1.0][rng.usize(..5)],
            },
            None => any_real(rng),
        })
        .collect();
    let null = rng.u8(..12) == 0;
    let c = x.c(i);
    x.call(
        Some(i),
        Kind::Set,
        || format!("fmi2SetReal({vrs:?}, {values:?}, null {null})"),
        // SAFETY: `vrs` (or NULL, refused by the unit before any read) and `values` are vectors of `n`
        // elements alive across the call; `c` is a live pool instance.
        || unsafe { V::set_real(c, if null { std::ptr::null() } else { vrs.as_ptr() }, n, values.as_ptr()) },
    );
}

fn case_set_integer<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let rng = &mut x.rng;
    let n = rng.usize(..4);
    let vrs: Vec<u32> = (0..n).map(|_| any_vr(rng)).collect();
    let values: Vec<i32> = vrs
        .iter()
        .map(|&r| match table().get(r as usize) {
            Some(v) => param_int(rng, v.name),
            None => rng.i32(..),
        })
        .collect();
    let null = rng.u8(..12) == 0;
    let c = x.c(i);
    x.call(
        Some(i),
        Kind::Set,
        || format!("fmi2SetInteger({vrs:?}, {values:?}, null {null})"),
        // SAFETY: `vrs` and `values` (or NULL, refused by the unit before any read) are vectors of `n`
        // elements alive across the call; `c` is a live pool instance.
        || unsafe {
            V::set_integer(c, vrs.as_ptr(), n, if null { std::ptr::null() } else { values.as_ptr() })
        },
    );
}

fn case_set_boolean<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let rng = &mut x.rng;
    let n = rng.usize(..3);
    let vrs: Vec<u32> = (0..n).map(|_| if rng.bool() { vr("replan") } else { any_vr(rng) }).collect();
    let values: Vec<fmi2Boolean> = (0..n).map(|_| [0, 1, 2, -1, i32::MIN][rng.usize(..5)]).collect();
    let c = x.c(i);
    x.call(
        Some(i),
        Kind::Set,
        || format!("fmi2SetBoolean({vrs:?}, {values:?})"),
        // SAFETY: `vrs` and `values` are vectors of `n` elements alive across the call; `c` is a live pool
        // instance.
        || unsafe { V::set_boolean(c, vrs.as_ptr(), n, values.as_ptr()) },
    );
}

fn case_set_string<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let s = any_string(&mut x.rng);
    let null = x.rng.u8(..8) == 0;
    let r = if x.rng.u8(..4) == 0 { any_vr(&mut x.rng) } else { vr("maneuver") };
    let cs = CString::new(s.clone()).unwrap();
    let p: *const c_char = if null { std::ptr::null() } else { cs.as_ptr() };
    let c = x.c(i);
    let long = s.len() > MAX_STRING_BYTES;
    let st = x.call(
        Some(i),
        Kind::Set,
        || format!("fmi2SetString(vr {r}, {} bytes, null {null})", s.len()),
        // SAFETY: one reference `r` and one string pointer `p`, NULL (refused) or the live CString `cs`,
        // for `n` = 1.
        || unsafe { V::set_string(c, &r, 1, &p) },
    );
    if long || null {
        assert_eq!(st, fmi2Error, "a string of {} bytes (or NULL) accepted", s.len());
    }
}

fn case_get_values<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let rng = &mut x.rng;
    let n = rng.usize(..5);
    let vrs: Vec<u32> = (0..n).map(|_| any_vr(rng)).collect();
    let null_out = rng.u8(..12) == 0;
    let which = rng.u8(..4);
    let c = x.c(i);
    let mut reals = vec![0.0; n];
    let mut ints = vec![0; n];
    let mut strs: Vec<*const c_char> = vec![std::ptr::null(); n];
    let desc = || format!("fmi2Get[{which}]({vrs:?}, null out {null_out})");
    // SAFETY: `vrs` and each output vector (`reals`, `ints`, `strs`) have `n` elements and live across the
    // call; a NULL output is refused by the unit before it writes.
    let st = x.call(Some(i), Kind::Get, desc, || unsafe {
        match which {
            0 => V::get_real(
                c,
                vrs.as_ptr(),
                n,
                if null_out { std::ptr::null_mut() } else { reals.as_mut_ptr() },
            ),
            1 => V::get_integer(
                c,
                vrs.as_ptr(),
                n,
                if null_out { std::ptr::null_mut() } else { ints.as_mut_ptr() },
            ),
            2 => V::get_boolean(
                c,
                vrs.as_ptr(),
                n,
                if null_out { std::ptr::null_mut() } else { ints.as_mut_ptr() },
            ),
            _ => V::get_string(
                c,
                vrs.as_ptr(),
                n,
                if null_out { std::ptr::null_mut() } else { strs.as_mut_ptr() },
            ),
        }
    });
    if which == 0 && !null_out {
        x.check_finite(i, st, &vrs, &reals);
    }
}

/// Every Real output and calculated parameter in one get (in initialization mode the
/// calculated parameters run the design): each must be finite when the status is OK.
fn case_get_outputs<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let names: Vec<&str> = table()
        .iter()
        .filter(|v| matches!(v.causality, Causality::Output | Causality::CalculatedParameter))
        .filter(|v| matches!(v.ty(), crane::fmi::variables::Type::Real(_)))
        .map(|v| v.name)
        .collect();
    x.read(i, &names);
}

fn case_do_step<V: Version>(x: &mut Ctx<V>) {
    let i = match x.live() {
        Some(i) if x.rng.u8(..8) != 0 => i,
        _ => {
            let cmd = [1, 2, 3, 7][x.rng.usize(..4)];
            let n = x.rng.i32(1..=3);
            x.fresh(&[("command", cmd), ("n_modes", n)], 0.0)
        }
    };
    let now = x.time(i);
    let rng = &mut x.rng;
    let t = match rng.u8(..10) {
        0 => any_real(rng),
        1 => now + 1.0,
        _ => now,
    };
    let h = match rng.u8(..40) {
        0..=4 => any_real(rng),
        5 => MAX_STEP_SIZE,
        6 => MAX_STEP_SIZE * 1.0001,
        _ => [1e-3, 0.01, 0.1, 0.37][rng.usize(..4)],
    };
    x.do_step(i, t, h);
}

fn case_get_state<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    match x.rng.u8(..6) {
        0 => {
            x.call(
                Some(i),
                Kind::Any,
                || "fmi2GetFMUstate(NULL)".into(),
                // SAFETY: a NULL out-pointer on purpose: the unit refuses it before writing.
                || unsafe { V::get_state(c, std::ptr::null_mut()) },
            );
        }
        1 if !x.inst(i).states.is_empty() => {
            // overwrite an existing state
            let len = x.inst(i).states.len();
            let k = x.rng.usize(..len);
            let mut s = x.inst(i).states[k].0;
            if x.call(
                Some(i),
                Kind::Any,
                || "fmi2GetFMUstate(existing)".into(),
                // SAFETY: `s` is a writable local holding one of this instance's own states, which the unit
                // overwrites in place.
                || unsafe { V::get_state(c, &mut s) },
            ) == fmi2OK
            {
                let mode = x.inst(i).mode;
                x.inst(i).states[k].1 = mode;
            }
        }
        _ => {
            if let Some(s) = x.get_state(i) {
                let mode = x.inst(i).mode;
                if x.blobs.len() < 64 && x.rng.bool() {
                    if let Some(bytes) = x.serialize(i, s) {
                        x.blobs.push(Blob { bytes, mode });
                    }
                }
            }
        }
    }
}

fn case_set_state<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    let n = x.inst(i).states.len();
    match x.rng.u8(..8) {
        0 => {
            let st = x.call(
                Some(i),
                Kind::Any,
                || "fmi2SetFMUstate(NULL)".into(),
                || V::set_state(c, std::ptr::null_mut()),
            );
            assert_eq!(st, fmi2Error);
        }
        1 => {
            let bogus = 0x10 as State;
            let st = x.call(Some(i), Kind::Any, || "fmi2SetFMUstate(0x10)".into(), || V::set_state(c, bogus));
            assert_eq!(st, fmi2Error);
        }
        2 => {
            // another instance's state is not this one's
            let other =
                (0..POOL).find(|&j| j != i && x.pool[j].as_ref().is_some_and(|o| !o.states.is_empty()));
            if let Some(j) = other {
                let s = x.inst(j).states[0].0;
                let st = x.call(
                    Some(i),
                    Kind::Any,
                    || "fmi2SetFMUstate(another instance's)".into(),
                    || V::set_state(c, s),
                );
                assert_eq!(st, fmi2Error);
            }
        }
        _ if n > 0 => {
            let k = x.rng.usize(..n);
            x.set_state(i, k);
        }
        _ => {}
    }
}

fn case_free_state<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    let n = x.inst(i).states.len();
    match x.rng.u8(..5) {
        0 => {
            x.call(
                Some(i),
                Kind::Any,
                || "fmi2FreeFMUstate(NULL)".into(),
                // SAFETY: a NULL pointer to the state variable on purpose: the unit frees nothing and
                // returns.
                || unsafe { V::free_state(c, std::ptr::null_mut()) },
            );
        }
        1 => {
            let mut s: State = std::ptr::null_mut();
            x.call(
                Some(i),
                Kind::Any,
                || "fmi2FreeFMUstate(&NULL)".into(),
                // SAFETY: `s` is a writable local holding NULL: the unit frees nothing.
                || unsafe { V::free_state(c, &mut s) },
            );
        }
        _ if n > 0 => {
            let k = x.rng.usize(..n);
            let mut s = x.inst(i).states[k].0;
            let st = x.call(
                Some(i),
                Kind::Any,
                || "fmi2FreeFMUstate".into(),
                // SAFETY: `s` is a writable local holding one of this instance's states, freed once here
                // and then removed from the list.
                || unsafe { V::free_state(c, &mut s) },
            );
            assert_eq!(st, fmi2OK);
            assert!(s.is_null(), "fmi2FreeFMUstate leaves the pointer NULL");
            x.inst(i).states.remove(k);
        }
        _ => {}
    }
}

fn case_serialize<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    let n = x.inst(i).states.len();
    if n == 0 {
        return;
    }
    let k = x.rng.usize(..n);
    let (s, _) = x.inst(i).states[k];
    let mut size = 0usize;
    match x.rng.u8(..4) {
        0 => {
            x.call(
                Some(i),
                Kind::Any,
                || "fmi2SerializedFMUstateSize(size NULL)".into(),
                // SAFETY: a NULL size pointer on purpose: the unit refuses it before writing.
                || unsafe { V::serialized_size(c, s, std::ptr::null_mut()) },
            );
        }
        1 => {
            if x.call(
                Some(i),
                Kind::Any,
                || "fmi2SerializedFMUstateSize".into(),
                // SAFETY: `size` is a writable local usize; `s` is any state pointer, which the unit looks
                // up in its own table and never dereferences.
                || unsafe { V::serialized_size(c, s, &mut size) },
            ) == fmi2OK
            {
                // a buffer one byte short, and a NULL buffer
                let mut b = vec![0u8; size.saturating_sub(1)];
                let st = x.call(
                    Some(i),
                    Kind::Any,
                    || "fmi2SerializeFMUstate(short)".into(),
                    // SAFETY: `b` holds `b.len()` writable bytes (one short of the state's size, so the
                    // unit refuses it before writing).
                    || unsafe { V::serialize(c, s, b.as_mut_ptr(), b.len()) },
                );
                assert_eq!(st, fmi2Error);
            }
        }
        2 => {
            let st = x.call(
                Some(i),
                Kind::Any,
                || "fmi2SerializeFMUstate(NULL buffer)".into(),
                // SAFETY: a NULL buffer with a non-zero size on purpose: the unit refuses NULL before
                // writing.
                || unsafe { V::serialize(c, s, std::ptr::null_mut(), 1 << 20) },
            );
            assert_eq!(st, fmi2Error);
        }
        _ => {
            if let Some(bytes) = x.serialize(i, s) {
                let mode = x.inst(i).states.iter().find(|(p, _)| *p == s).map_or(Expect::Unknown, |e| e.1);
                if x.blobs.len() < 64 {
                    x.blobs.push(Blob { bytes, mode });
                }
            }
        }
    }
}

fn case_deserialize<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let rng = &mut x.rng;
    let source = (!x.blobs.is_empty()).then(|| x.blobs[rng.usize(..x.blobs.len())].clone());
    let (bytes, mode, restore) = match (rng.u8(..6), source) {
        (0, _) | (_, None) => {
            let n = rng.usize(..2_000);
            ((0..n).map(|_| rng.u8(..)).collect::<Vec<u8>>(), Expect::Unknown, false)
        }
        (1, Some(b)) => {
            let n = rng.usize(..b.bytes.len().max(1));
            (b.bytes[..n].to_vec(), Expect::Unknown, false)
        }
        (2, Some(b)) => {
            let mut v = b.bytes.clone();
            for _ in 0..rng.usize(1..4) {
                let k = rng.usize(..v.len());
                v[k] = rng.u8(..);
            }
            // a flipped byte may make any parameters: restore only if they are the original's
            let same = match (SavedState::from_bytes(&v, guid()), SavedState::from_bytes(&b.bytes, guid())) {
                (Ok(e), Ok(o)) => {
                    postcard::to_stdvec(&e.settings).ok() == postcard::to_stdvec(&o.settings).ok()
                }
                _ => false,
            };
            (v, Expect::Unknown, same)
        }
        (_, Some(b)) => (b.bytes, b.mode, true),
    };
    let c = x.c(i);
    let null = x.rng.u8(..16) == 0;
    if null {
        let n = bytes.len();
        let st = x.call(
            Some(i),
            Kind::Any,
            || format!("fmi2DeSerializeFMUstate({n} bytes, NULL buffer)"),
            // SAFETY: a NULL buffer with a non-zero size on purpose (refused before any read), and a
            // writable local State.
            || unsafe {
                let mut s: State = std::ptr::null_mut();
                V::deserialize(c, std::ptr::null(), n, &mut s)
            },
        );
        if n > 0 {
            assert_eq!(st, fmi2Error);
        }
        return;
    }
    if x.deserialize(i, &bytes, mode).is_some() && restore {
        let k = x.inst(i).states.len() - 1;
        x.set_state(i, k);
    }
}

fn case_debug_logging<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let names = [c"logEvents", c"logStatusError", c"logStatusDiscard", c"nonsense", c""];
    let rng = &mut x.rng;
    let n = rng.usize(..4);
    let mut cats: Vec<*const c_char> = (0..n).map(|_| names[rng.usize(..names.len())].as_ptr()).collect();
    if n > 0 && rng.u8(..8) == 0 {
        cats[0] = std::ptr::null();
    }
    let on = [0, 1, 5][rng.usize(..3)];
    let c = x.c(i);
    x.call(
        Some(i),
        Kind::Any,
        || format!("fmi2SetDebugLogging({on}, {n} categories)"),
        // SAFETY: `cats` holds `n` pointers, each NULL or a NUL-terminated C string literal; for `n` = 3
        // the array is NULL on purpose, refused before any read.
        || unsafe {
            // three categories behind a NULL array: refused, not read
            V::set_debug_logging(c, on, n, if n == 3 { std::ptr::null() } else { cats.as_ptr() })
        },
    );
}

fn case_status_and_unsupported(x: &mut Ctx<V2>) {
    let Some(i) = x.live() else { return };
    let c = x.c(i);
    let kind = [0u32, 1, 2, 3, 4, u32::MAX][x.rng.usize(..6)];
    let null = x.rng.bool();
    let which = x.rng.u8(..18);
    let mut real = 0.0;
    let mut int = 0;
    let mut st_out = 0u32;
    let mut s: fmi2String = std::ptr::null();
    let mut buf = [0.0f64; 4];
    let vrs = [0u32, 1, 2, 3];
    let status_kind = which < 5;
    let k = if status_kind { Kind::Status } else { Kind::Any };
    let st = x.call(
        Some(i),
        k,
        || format!("status/unsupported #{which}, kind {kind}, null {null}"),
        // SAFETY: every pointer is NULL (refused before any write) or to a live local of the type the call
        // writes (`st_out` u32, `real` f64, `int` i32, `s` a string slot, `buf` four f64, `vrs` four
        // references) with at least as many elements as each call's count.
        || unsafe {
            match which {
                0 => fmi2GetStatus(c, kind, if null { std::ptr::null_mut() } else { &mut st_out }),
                1 => fmi2GetRealStatus(c, kind, if null { std::ptr::null_mut() } else { &mut real }),
                2 => fmi2GetIntegerStatus(c, kind, &mut int),
                3 => fmi2GetBooleanStatus(c, kind, if null { std::ptr::null_mut() } else { &mut int }),
                4 => fmi2GetStringStatus(c, kind, &mut s),
                5 => fmi2CancelStep(c),
                6 => fmi2GetDirectionalDerivative(
                    c,
                    vrs.as_ptr(),
                    4,
                    vrs.as_ptr(),
                    4,
                    buf.as_ptr(),
                    buf.as_mut_ptr(),
                ),
                7 => fmi2EnterEventMode(c),
                8 => fmi2NewDiscreteStates(c, std::ptr::null_mut()),
                9 => fmi2EnterContinuousTimeMode(c),
                10 => fmi2CompletedIntegratorStep(c, 0, std::ptr::null_mut(), std::ptr::null_mut()),
                11 => fmi2SetTime(c, f64::NAN),
                12 => fmi2SetContinuousStates(c, buf.as_ptr(), 4),
                13 => fmi2GetDerivatives(c, buf.as_mut_ptr(), 4),
                14 => fmi2GetEventIndicators(c, buf.as_mut_ptr(), 4),
                15 => fmi2GetContinuousStates(c, std::ptr::null_mut(), 9),
                16 => fmi2SetRealInputDerivatives(c, vrs.as_ptr(), 1, &int, buf.as_ptr()),
                _ => fmi2GetRealOutputDerivatives(c, vrs.as_ptr(), 1, &int, buf.as_mut_ptr()),
            }
        },
    );
    if !status_kind {
        assert_eq!(st, fmi2Error, "unsupported function #{which} returned {st}");
    }
    if which == 1 && st == fmi2OK {
        assert!(real.is_finite(), "fmi2LastSuccessfulTime = {real}");
    }
}

/// A Model Exchange instance driven by a random sequence of its calls, right and wrong:
/// state arrays of every length, NaN and huge states and times, NULL pointers, calls out of
/// order, FMU states taken and restored in any mode, Co-Simulation's fmi2DoStep. It lives
/// outside the pool (whose expectations are Co-Simulation's) and keeps its own: the calls
/// FMI 2 allows only in one mode, and arrays of a length other than 65, must be refused.
fn case_model_exchange<V: Version>(x: &mut Ctx<V>) {
    const NX: usize = 65;
    let f = V::instantiate("me", true, false).expect("Model Exchange instantiation");
    let c = f.c;
    let n = [1, 2, 3][x.rng.usize(..3)];
    let command = [1, 2, 3, 8][x.rng.usize(..4)];
    let mut ok = [fmi2OK; 4];
    // SAFETY: one reference (a temporary alive inside the call) and one value `n`, for `n` = 1 value; `c`
    // is the live instance `f` owns.
    ok[0] = unsafe { V::set_integer(c, &vr("n_modes"), 1, &n) };
    // SAFETY: one reference (a temporary alive inside the call) and one value `command`, for one value; `c`
    // is the live instance `f` owns.
    ok[1] = unsafe { V::set_integer(c, &vr("command"), 1, &command) };
    ok[2] = if V::SEPARATE_SETUP { V::experiment(c, 0, 0.0, 0.0, 0, 0.0) } else { fmi2OK };
    ok[3] = V::enter_initialization(c);
    assert_eq!(ok, [fmi2OK; 4], "{}", f.last_error());
    let mut mode = if V::exit_initialization(c) == fmi2OK { "event" } else { "error" };
    let mut t = 0.0;
    // each saved state with the time it holds (a restore sets the time back to it)
    let mut states: Vec<(State, f64)> = Vec::new();
    for _ in 0..x.rng.usize(5..40) {
        let nx = [NX, NX, NX, NX, 0, 1, 64, 66, 100_000][x.rng.usize(..9)];
        let mut buf = vec![0.0; nx.max(1)];
        for v in buf.iter_mut() {
            *v = match x.rng.u8(..20) {
                0 => f64::NAN,
                1 => f64::INFINITY,
                2 => 1e300,
                _ => x.rng.f64() * 1e-3,
            };
        }
        let finite = buf[..nx].iter().all(|v| v.is_finite());
        let null = x.rng.u8(..12) == 0;
        let which = x.rng.u8(..11);
        let before = mode;
        let (st, must_fail) = match which {
            0 => {
                let to = match x.rng.u8(..8) {
                    0 => f64::NAN,
                    1 => -1.0,
                    2 => 1e300,
                    _ => t + x.rng.f64() * 0.2,
                };
                let st = x.call(None, Kind::Any, || format!("fmi2SetTime({to})"), || V::set_time(c, to));
                if st == fmi2OK {
                    t = to;
                }
                (st, !(to.is_finite() && (0.0..=1e9).contains(&to) && matches!(mode, "event" | "cont")))
            }
            1 => {
                let p = if null { std::ptr::null() } else { buf.as_ptr() };
                let st = x.call(
                    None,
                    Kind::Any,
                    || format!("fmi2SetContinuousStates(nx {nx})"),
                    // SAFETY: `p` is NULL (refused) or `buf`, which has nx.max(1) >= `nx` values alive
                    // across the call.
                    || unsafe { V::set_continuous_states(c, p, nx) },
                );
                (st, nx != NX || !finite || null || mode != "cont")
            }
            2 => {
                let p = if null { std::ptr::null_mut() } else { buf.as_mut_ptr() };
                let st = x.call(
                    None,
                    Kind::Any,
                    || format!("fmi2GetDerivatives(nx {nx})"),
                    // SAFETY: `p` is NULL (refused) or `buf`, which has nx.max(1) >= `nx` writable values
                    // alive across the call.
                    || unsafe { V::get_derivatives(c, p, nx) },
                );
                // also allowed in the error state (FMI 2.0.4 §3.2.3)
                (st, nx != NX || null || !matches!(mode, "event" | "cont" | "error"))
            }
            3 => {
                let p = if null { std::ptr::null_mut() } else { buf.as_mut_ptr() };
                let st = x.call(
                    None,
                    Kind::Any,
                    || format!("fmi2GetContinuousStates(nx {nx})"),
                    // SAFETY: `p` is NULL (refused) or `buf`, which has nx.max(1) >= `nx` writable values
                    // alive across the call.
                    || unsafe { V::get_continuous_states(c, p, nx) },
                );
                (st, nx != NX || null || !matches!(mode, "event" | "cont" | "error"))
            }
            4 => {
                let mut update = (fmi2OK, 0, 0.0, 0);
                let st = x.call(
                    None,
                    Kind::Any,
                    || "fmi2NewDiscreteStates".into(),
                    || {
                        update = V::update_discrete_states(c, null);
                        update.0
                    },
                );
                if st == fmi2OK {
                    let (_, defined, next, needed) = update;
                    assert!(defined <= 1 && needed == 0);
                    assert!(defined == 0 || next > t);
                }
                (st, null || mode != "event")
            }
            5 => {
                let st = x.call(None, Kind::Any, || "fmi2EnterEventMode".into(), || V::enter_event_mode(c));
                if st == fmi2OK {
                    mode = "event";
                }
                (st, !matches!(mode, "event" | "cont"))
            }
            6 => {
                let st = x.call(
                    None,
                    Kind::Any,
                    || "fmi2EnterContinuousTimeMode".into(),
                    || V::enter_continuous_time_mode(c),
                );
                let fail = mode != "event";
                if st == fmi2OK {
                    mode = "cont";
                }
                (st, fail)
            }
            7 => {
                let mut done = (fmi2OK, 7, 7);
                let st = x.call(
                    None,
                    Kind::Any,
                    || "fmi2CompletedIntegratorStep".into(),
                    || {
                        done = V::completed_integrator_step(c, null);
                        done.0
                    },
                );
                if st == fmi2OK {
                    assert_eq!((done.1, done.2), (0, 0), "no event, no termination");
                }
                (st, null || mode != "cont")
            }
            8 => {
                let mut s = std::ptr::null_mut();
                let st = x.call(
                    None,
                    Kind::Any,
                    || "fmi2GetFMUstate".into(),
                    // SAFETY: `s` is a writable local State holding NULL, so the unit makes a new state;
                    // `c` is the live instance `f` owns.
                    || unsafe { V::get_state(c, &mut s) },
                );
                if st == fmi2OK {
                    states.push((s, t));
                }
                (st, false)
            }
            9 if !states.is_empty() => {
                let (s, at) = states[x.rng.usize(..states.len())];
                let st = x.call(None, Kind::Any, || "fmi2SetFMUstate".into(), || V::set_state(c, s));
                if st == fmi2OK {
                    t = at;
                    // the mode the state holds is not tracked here: no expectation until the next
                    // event-mode call tells
                    mode = "unknown";
                }
                (st, false)
            }
            _ => {
                let st = x.call(
                    None,
                    Kind::Any,
                    || "fmi2DoStep on Model Exchange".into(),
                    || V::do_step(c, t, 1e-3),
                );
                (st, true)
            }
        };
        if must_fail && before != "unknown" {
            assert_eq!(
                st, fmi2Error,
                "Model Exchange call #{which} (nx {nx}, null {null}) must be refused in {before}"
            );
        }
        if st == fmi2Error {
            assert!(!f.last_error().is_empty(), "an error is logged");
            mode = "error";
        } else if which == 2 && nx == NX && finite && st == fmi2OK && !null {
            // derivatives of finite states, at a finite time, are finite (the plant's equations
            // have no singular point for |θ| < π/2)
            assert!(buf.iter().all(|v| v.is_finite()) || mode == "unknown", "{buf:?}");
        }
        if mode == "error" && x.rng.bool() {
            V::reset(c);
            break;
        }
    }
}

fn case_null_instance<V: Version>(x: &mut Ctx<V>) {
    let null = std::ptr::null_mut();
    let mut v = 0.0;
    for st in [
        V::do_step(null, 0.0, 1.0),
        V::reset(null),
        V::terminate(null),
        V::experiment(null, 0, 0.0, 0.0, 0, 0.0),
        V::enter_initialization(null),
        V::exit_initialization(null),
        V::set_state(null, null),
        // SAFETY: a NULL instance on purpose, refused before any pointer is used; the reference and `v` are
        // live locals anyway.
        unsafe { V::get_real(null, &0, 1, &mut v) },
        // SAFETY: a NULL instance and NULL out-pointer on purpose: the unit refuses the instance before
        // anything else.
        unsafe { V::get_state(null, std::ptr::null_mut()) },
    ] {
        assert_eq!(st, fmi2Error);
        x.calls += 1;
    }
}

fn case_row4<V: Version>(x: &mut Ctx<V>) {
    let n = x.rng.i32(1..=3);
    let i = x.fresh(&[("n_modes", n)], 0.0);
    x.step_some(i, 2);
    let now = x.time(i);
    let inf = f64::INFINITY;
    let (t, h) = [(inf, 1e-3), (-inf, 1e-3), (f64::NAN, 1e-3), (now, inf), (now, f64::NAN), (now, -inf)]
        [x.rng.usize(..6)];
    assert_eq!(x.do_step(i, t, h), fmi2Error);
    // the error state refuses the next step, whatever it is
    assert_eq!(x.do_step(i, now, 1e-3), fmi2Error);
}

fn case_row9<V: Version>(x: &mut Ctx<V>) {
    let i = x.fresh(&[], 0.0);
    x.step_some(i, 3);
    let Some(s) = x.get_state(i) else { panic!("fmi2GetFMUstate in step mode") };
    let bytes = x.serialize(i, s).expect("serialize");
    let mut st = SavedState::from_bytes(&bytes, guid()).expect("its own blob");
    match x.rng.u8(..6) {
        0 => {
            st.settings.set_named("maneuver", Value::String("/dev/zero".into()));
        }
        1 => {
            st.settings.set_named("maneuver", Value::String(script()));
        }
        2 => st.time = 1e300,
        3 => st.snapshot.as_mut().unwrap().y[0] = f64::NAN,
        4 => st.snapshot.as_mut().unwrap().t = 1e300,
        _ => st.time = -st.time - 1.0,
    }
    let blob = st.to_bytes().unwrap();
    // refused on reading, or on restoring
    if x.deserialize(i, &blob, Expect::Step).is_some() {
        let k = x.inst(i).states.len() - 1;
        assert_eq!(x.set_state(i, k), fmi2Error, "an edited state was restored");
    }
}

fn case_row10<V: Version>(x: &mut Ctx<V>) {
    let i = x.slot();
    let f = V::instantiate("robust", false, false).expect("instantiate");
    x.pool[i] = Some(Inst::new(f));
    let c = x.c(i);
    let v = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][x.rng.usize(..3)];
    let r = vr(["h", "W", "rtol", "zeta"][x.rng.usize(..4)]);
    assert_eq!(
        x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetReal({r}, {v})"),
            // SAFETY: one reference `r` and one value `v`, locals read for `n` = 1; `c` is a live pool
            // instance.
            || unsafe { V::set_real(c, &r, 1, &v) }
        ),
        fmi2OK
    );
    let m = [3, 0, i32::MAX][x.rng.usize(..3)];
    assert_eq!(
        x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetInteger(model, {m})"),
            // SAFETY: one reference (a temporary alive inside the call) and one value `m`, for one value;
            // `c` is a live pool instance.
            || unsafe { V::set_integer(c, &vr("model"), 1, &m) }
        ),
        fmi2OK
    );
    let s = x.get_state(i).expect("fmi2GetFMUstate");
    let bytes = x.serialize(i, s).expect("serialize");
    let back = x.deserialize(i, &bytes, Expect::Instantiated).expect("the unit reads its own blob");
    let again = x.serialize(i, back).expect("serialize");
    assert_eq!(again, bytes, "the state does not round-trip bit for bit");
    x.blobs.push(Blob { bytes, mode: Expect::Instantiated });
}

fn case_row11<V: Version>(x: &mut Ctx<V>) {
    let Some(i) = x.live() else { return };
    let long = "x".repeat(1_000_000 + x.rng.usize(..9_000_000));
    let cs = CString::new(long).unwrap();
    let p = cs.as_ptr();
    let c = x.c(i);
    let st = x.call(
        Some(i),
        Kind::Set,
        || "fmi2SetString(maneuver, up to 10 MB)".into(),
        // SAFETY: one reference (a temporary) and one pointer to the live NUL-terminated CString `cs`, for
        // one value.
        || unsafe { V::set_string(c, &vr("maneuver"), 1, &p) },
    );
    assert_eq!(st, fmi2Error);
}

fn case_row12<V: Version>(x: &mut Ctx<V>) {
    let start = [1e8, 1e12, 1e300, -1e16][x.rng.usize(..4)];
    let i = x.fresh(&[], start);
    // half the spacing of f64 at `start` or less: the end rounds to the start
    let h = start.abs() * f64::EPSILON * 0.25;
    assert_eq!(x.do_step(i, start, h), fmi2Error);
}

/// A maneuver of 100 000 one-millisecond dwells (row 7), written once per process.
fn long_maneuver() -> String {
    let path = std::env::temp_dir().join(format!("crane-fuzz-legs-{}.rhai", std::process::id()));
    if !path.is_file() {
        std::fs::write(&path, "let m = dwell(0.001);\nfor i in 0..100000 { m += dwell(0.001); }\nm\n")
            .unwrap();
    }
    path.display().to_string()
}

/// The core's bounded work (rows 1, 2, 3, 5, 7 and 8 of the robustness table): each request
/// is refused with fmi2Error at initialization (or at the step), within the call's budget.
fn case_core_limits<V: Version>(x: &mut Ctx<V>) {
    let i = x.slot();
    let f = V::instantiate("fuzz", false, x.rng.bool()).expect("instantiate");
    x.pool[i] = Some(Inst::new(f));
    let c = x.c(i);
    let row = [1, 2, 3, 5, 7, 8][x.rng.usize(..6)];
    type Values<T> = Vec<(&'static str, T)>;
    let (integers, reals, strings): (Values<i32>, Values<f64>, Values<String>) = match row {
        // zvdd, zv, zvd on more modes than the impulse cap allows
        1 => (
            vec![("command", [9, 7, 8][x.rng.usize(..3)]), ("n_modes", [12, 16, 30][x.rng.usize(..3)])],
            vec![],
            vec![],
        ),
        2 => (
            vec![],
            vec![("W", 5.6e-309), ("H", 1e160), ("a", 1e300), ("g", 1.7e308), ("m_c", 1.7e308)],
            vec![],
        ),
        3 => (vec![], vec![("dtau_grid", 1e-9)], vec![]),
        7 => (vec![], vec![], vec![("maneuver", long_maneuver())]),
        8 => (
            vec![],
            vec![],
            vec![("maneuver", ["/dev/zero", "/dev/stdin", "/"][x.rng.usize(..3)].to_string())],
        ),
        _ => (vec![], vec![], vec![]),
    };
    for (n, v) in &integers {
        let st = x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetInteger({n} = {v})"),
            // SAFETY: one reference (a temporary alive inside the call) and one value `v`, for one value;
            // `c` is a live pool instance.
            || unsafe { V::set_integer(c, &vr(n), 1, v) },
        );
        assert_eq!(st, fmi2OK);
    }
    for (n, v) in &reals {
        let st = x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetReal({n} = {v:e})"),
            // SAFETY: one reference (a temporary alive inside the call) and one value `v`, for one value;
            // `c` is a live pool instance.
            || unsafe { V::set_real(c, &vr(n), 1, v) },
        );
        assert_eq!(st, fmi2OK);
    }
    for (n, v) in &strings {
        let cs = CString::new(v.as_str()).unwrap();
        let p = cs.as_ptr();
        let st = x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetString({n} = {v})"),
            // SAFETY: one reference (a temporary) and one pointer to the live NUL-terminated CString `cs`,
            // for one value.
            || unsafe { V::set_string(c, &vr(n), 1, &p) },
        );
        assert_eq!(st, fmi2OK);
    }
    x.initialize(i, 0.0);
    let st = x.call(
        Some(i),
        Kind::ExitInit,
        || format!("fmi2ExitInitializationMode (row {row})"),
        || V::exit_initialization(c),
    );
    if row == 5 {
        // a designed move, then one step of 1e300 s without a stop time
        assert_eq!(st, fmi2OK);
        x.inst(i).mode = Expect::Step;
        assert_eq!(x.do_step(i, 0.0, 1e300), fmi2Error, "a step of 1e300 s");
    } else {
        assert_eq!(st, fmi2Error, "row {row}: initialization must be refused");
    }
}

/// `command = target` or `joystick`: inputs set between steps to small moves, far or
/// non-finite values; the outputs read; an FMU state taken and restored. A target that
/// cannot be re-planned is a warning, a non-finite input an error.
fn case_live<V: Version>(x: &mut Ctx<V>) {
    let cmd = [14, 15][x.rng.usize(..2)];
    let input = if cmd == 14 { "x_target" } else { "v_demand" };
    let interval = [0.0, 0.5, 1.0][x.rng.usize(..3)];
    let i = x.fresh_with(&[("command", cmd)], &[("robust_h", 0.0), ("replan_interval", interval)], 0.0);
    for _ in 0..x.rng.usize(1..5) {
        let value = [0.0, 0.2, -0.3, 1e-3, 0.25, 1e6, -1e300, f64::NAN, f64::INFINITY][x.rng.usize(..9)];
        let c = x.c(i);
        let st = x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetReal({input} = {value})"),
            // SAFETY: one reference (a temporary alive inside the call) and one value `value`, for one
            // value; `c` is a live pool instance.
            || unsafe { V::set_real(c, &vr(input), 1, &value) },
        );
        if !value.is_finite() {
            assert_eq!(st, fmi2Error, "{input} = {value} accepted");
            return;
        }
        let outputs = ["x_target_used", "t_arrival", "u_acc", "x"].map(vr);
        let mut out = [0.0; 4];
        x.call(
            Some(i),
            Kind::Get,
            || "fmi2GetReal(live outputs)".into(),
            // SAFETY: `outputs` and `out` are arrays of four, alive across the call; `c` is a live pool
            // instance.
            || unsafe { V::get_real(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr()) },
        );
        assert!(out.iter().all(|v| v.is_finite()), "live outputs {out:?}");
        let t = x.time(i);
        let h = [1e-3, 0.01, 0.3, 2.0][x.rng.usize(..4)];
        if !matches!(x.do_step(i, t, h), fmi2OK | fmi2Warning) {
            return;
        }
    }
    let c = x.c(i);
    let mut state = std::ptr::null_mut();
    if x.call(
        Some(i),
        Kind::Any,
        || "fmi2GetFMUstate(live)".into(),
        // SAFETY: `state` is a writable local holding NULL, so the unit makes a new state; `c` is a live
        // pool instance.
        || unsafe { V::get_state(c, &mut state) },
    ) == fmi2OK
    {
        let t = x.time(i);
        x.do_step(i, t, 0.05);
        assert_eq!(
            x.call(Some(i), Kind::Any, || "fmi2SetFMUstate(live)".into(), || V::set_state(c, state)),
            fmi2OK
        );
        assert_eq!(x.time(i), t, "the live state restores its time");
        // SAFETY: `state` holds the state fmi2GetFMUstate made for `c` above, freed once here.
        unsafe { V::free_state(c, &mut state) };
    }
}

fn case_expensive<V: Version>(x: &mut Ctx<V>) {
    let (cmd, n) =
        [(4, 1), (5, 3), (6, 2), (13, 1), (2, 30), (1, 30), (9, 2), (10, 3), (11, 2)][x.rng.usize(..9)];
    let i = x.fresh(&[("command", cmd), ("n_modes", n)], 0.0);
    let t = x.time(i);
    assert_eq!(x.do_step(i, t, 2.0), fmi2OK);
}

/// The reproducers of the million-call fuzz at 37cc601 (issue 43), one named case each.
/// Each ends as the unit must: fmi2Error with a message, or OK with finite values; within the
/// call budget and without an abort (the child's address space is limited to 3 GiB).
fn reproducers<V: Version>() -> [(&'static str, Case<V>); 11] {
    [
        ("abort_a_max_1e-9_robust", |x| init_with(x, &[("command", ROBUST)], &[("a_max", 1e-9)])),
        ("abort_g_1e-9_robust", |x| init_with(x, &[("command", ROBUST)], &[("g", 1e-9)])),
        ("slow_tozv_24_modes_get_in_initialization", |x| {
            get_in_init(x, &[("command", TOZV), ("n_modes", 24)], &[])
        }),
        ("slow_tozv_30_modes_get_in_initialization", |x| {
            get_in_init(x, &[("command", TOZV), ("n_modes", 30)], &[])
        }),
        ("slow_sine_d_max_get_in_initialization", |x| {
            get_in_init(x, &[("command", SINE)], &[("d", f64::MAX)])
        }),
        ("slow_30_modes_m_c_17.8_get_in_initialization", |x| {
            get_in_init(x, &[("n_modes", 30)], &[("m_c", 17.8)])
        }),
        ("non_finite_theta_dot_0_1e-9_step_3.97", |x| step_and_read(x, &[], &[("theta_dot_0", 1e-9)], 3.97)),
        ("non_finite_t_torb_v_max_5e-324", |x| {
            step_and_read(x, &[("command", 1)], &[("v_max", 5e-324)], 0.1)
        }),
        ("non_finite_t_zv_d_1.7e308", |x| step_and_read(x, &[("command", 7)], &[("d", 1.7e308)], 0.1)),
        ("non_finite_vib_amp_torb_theta_dot_0_-1e300", |x| {
            step_and_read(x, &[("command", 1)], &[("theta_dot_0", -1e300)], 0.1)
        }),
        ("non_finite_vib_amp_zv_q1_0_1.7e308", |x| {
            step_and_read(x, &[("command", 7)], &[("q1_0", 1.7e308)], 0.1)
        }),
    ]
}

const SINE: i32 = 4;
const TOZV: i32 = 6;
const ROBUST: i32 = 13;

/// The outputs and calculated parameters (Reals), in table order.
fn outputs() -> Vec<&'static str> {
    table()
        .iter()
        .filter(|v| matches!(v.causality, Causality::Output | Causality::CalculatedParameter))
        .filter(|v| matches!(v.ty(), crane::fmi::variables::Type::Real(_)))
        .map(|v| v.name)
        .collect()
}

/// A new instance with these settings (each set asserted OK), in initialization mode.
fn in_init<V: Version>(x: &mut Ctx<V>, integers: &[(&str, i32)], reals: &[(&str, f64)]) -> usize {
    let i = x.slot();
    let f = V::instantiate("reproducer", false, false).expect("instantiate");
    x.pool[i] = Some(Inst::new(f));
    let c = x.c(i);
    for (n, v) in integers {
        let st = x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetInteger({n} = {v})"),
            // SAFETY: one reference (a temporary alive inside the call) and one value `v`, for one value;
            // `c` is a live pool instance.
            || unsafe { V::set_integer(c, &vr(n), 1, v) },
        );
        assert_eq!(st, fmi2OK, "{n} = {v}");
    }
    for (n, v) in reals {
        let st = x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetReal({n} = {v:e})"),
            // SAFETY: one reference (a temporary alive inside the call) and one value `v`, for one value;
            // `c` is a live pool instance.
            || unsafe { V::set_real(c, &vr(n), 1, v) },
        );
        assert_eq!(st, fmi2OK, "{n} = {v}");
    }
    x.initialize(i, 0.0);
    i
}

/// Asserts the outcome the unit owes a caller: OK, or fmi2Error with a logged message.
fn ok_or_error_with_message<V: Version>(x: &Ctx<V>, i: usize, st: Status, what: &str) {
    assert!(st == fmi2OK || st == fmi2Error, "{}: {what} returned {st}", V::NAME);
    if st == fmi2Error {
        let message = x.pool[i].as_ref().unwrap().f.last_error();
        assert!(!message.is_empty(), "{}: {what} returned fmi2Error without a message", V::NAME);
    }
}

/// Initialization with these settings: fmi2ExitInitializationMode is refused with a message, or
/// succeeds and every output is finite.
fn init_with<V: Version>(x: &mut Ctx<V>, integers: &[(&str, i32)], reals: &[(&str, f64)]) {
    let i = in_init(x, integers, reals);
    let c = x.c(i);
    let st =
        x.call(Some(i), Kind::ExitInit, || "fmi2ExitInitializationMode".into(), || V::exit_initialization(c));
    ok_or_error_with_message(x, i, st, "fmi2ExitInitializationMode");
    if st == fmi2OK {
        x.inst(i).mode = Expect::Step;
        let names = outputs();
        x.read(i, &names);
    }
}

/// A get of every calculated parameter and output in initialization mode (which runs the
/// design): refused with a message, or OK with finite values.
fn get_in_init<V: Version>(x: &mut Ctx<V>, integers: &[(&str, i32)], reals: &[(&str, f64)]) {
    let i = in_init(x, integers, reals);
    for name in ["A[1]", "omega_n[2]"] {
        let (st, _) = x.read(i, &[name]);
        ok_or_error_with_message(x, i, st, &format!("fmi2GetReal({name}) in initialization mode"));
    }
}

/// Initialization with these settings and one step of `h`: each call refused with a message,
/// or OK with every output finite.
fn step_and_read<V: Version>(x: &mut Ctx<V>, integers: &[(&str, i32)], reals: &[(&str, f64)], h: f64) {
    let i = in_init(x, integers, reals);
    let c = x.c(i);
    let st =
        x.call(Some(i), Kind::ExitInit, || "fmi2ExitInitializationMode".into(), || V::exit_initialization(c));
    ok_or_error_with_message(x, i, st, "fmi2ExitInitializationMode");
    if st != fmi2OK {
        return;
    }
    x.inst(i).mode = Expect::Step;
    let names = outputs();
    x.read(i, &names);
    let st = x.do_step(i, 0.0, h);
    ok_or_error_with_message(x, i, st, &format!("fmi2DoStep(0, {h})"));
    if st == fmi2OK {
        x.read(i, &names);
    }
}

/// Settings at the ends of their ranges but finite (tiny, huge, f64::MAX), one to three at a
/// time, on a command that designs in milliseconds: initialization and a step either refused
/// with a message or OK with every output finite (issue 43's third class).
fn case_extreme_settings<V: Version>(x: &mut Ctx<V>) {
    const EXTREME: [f64; 8] = [1e-9, 1e-300, 5e-324, 1e8, 1e300, 1.7e308, f64::MAX, 1e-3];
    let reals: Vec<&'static str> = table()
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter(|v| matches!(v.ty(), crane::fmi::variables::Type::Real(_)))
        .map(|v| v.name)
        .collect();
    let mut settings = Vec::new();
    for _ in 0..x.rng.usize(1..=3) {
        let name = reals[x.rng.usize(..reals.len())];
        let v = EXTREME[x.rng.usize(..EXTREME.len())];
        settings.push((name, if x.rng.bool() { v } else { -v }));
    }
    let command = [1, 2, 7, 8][x.rng.usize(..4)];
    let i = x.slot();
    let f = V::instantiate("extreme", false, false).expect("instantiate");
    x.pool[i] = Some(Inst::new(f));
    let c = x.c(i);
    x.call(
        Some(i),
        Kind::Set,
        || format!("fmi2SetInteger(command = {command})"),
        // SAFETY: one reference (a temporary alive inside the call) and one value `command`, for one value;
        // `c` is the live instance just put in the pool.
        || unsafe { V::set_integer(c, &vr("command"), 1, &command) },
    );
    for (n, v) in &settings {
        x.call(
            Some(i),
            Kind::Set,
            || format!("fmi2SetReal({n} = {v:e})"),
            // SAFETY: one reference (a temporary alive inside the call) and one value `v`, for one value;
            // `c` is the live instance just put in the pool.
            || unsafe { V::set_real(c, &vr(n), 1, v) },
        );
    }
    if x.inst(i).mode == Expect::Error {
        return;
    }
    x.initialize(i, 0.0);
    let st =
        x.call(Some(i), Kind::ExitInit, || "fmi2ExitInitializationMode".into(), || V::exit_initialization(c));
    ok_or_error_with_message(x, i, st, "fmi2ExitInitializationMode");
    if st != fmi2OK {
        return;
    }
    x.inst(i).mode = Expect::Step;
    let names = outputs();
    x.read(i, &names);
    let h = [3.97, 0.01, 1.0, 100.0][x.rng.usize(..4)];
    if x.do_step(i, 0.0, h) == fmi2OK {
        x.read(i, &names);
    }
}

/// The seed of episode `k` (the episodes are numbered from 0; even ones are FMI 2.0's, odd
/// ones FMI 3.0's).
fn episode_seed(k: usize) -> u64 {
    0x5eed_0000_0000_0000 ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

/// Episode `k`: [`EPISODE_CALLS`] calls drawn from the version's table with a fresh pool.
fn run_episode<V: Own>(k: usize) -> Ctx<V> {
    let mut x = Ctx::new(episode_seed(k));
    let cases = cases::<V>();
    let only = std::env::var("FUZZ_CASES").ok();
    let cases: Vec<_> =
        cases.into_iter().filter(|c| only.as_ref().is_none_or(|o| o.split(',').any(|n| n == c.0))).collect();
    assert!(!cases.is_empty(), "FUZZ_CASES={only:?} names none of the cases");
    let total: u32 = cases.iter().map(|c| c.1).sum();
    if (k + 1) % (EXPENSIVE_EVERY / EPISODE_CALLS) == 0 {
        let table = expensive::<V>();
        (table[x.rng.usize(..table.len())].1)(&mut x);
    }
    while x.calls < EPISODE_CALLS {
        let mut pick = x.rng.u32(..total);
        let case = cases.iter().find(|(_, w, _)| {
            if pick < *w {
                true
            } else {
                pick -= w;
                false
            }
        });
        (case.expect("a case").2)(&mut x);
    }
    for i in 0..POOL {
        x.free(i);
    }
    x
}

/// Fails the process (naming the call and its arguments) when one call takes more than
/// `FUZZ_BUDGET_S` seconds (5 by default) of the calling thread's CPU time, or hangs (more
/// than twelve budgets, at least a minute, of wall-clock time). The budget is CPU time so that
/// a machine shared with other work does not fail a call that is fast on its own; the calls
/// do not wait on anything, so their CPU time is their time.
fn start_watchdog() {
    let budget = env_usize("FUZZ_BUDGET_S", 5) as f64;
    let hang = Duration::from_secs_f64((12.0 * budget).max(60.0));
    let mut clock: libc::clockid_t = 0;
    // SAFETY: the calling thread's own id; the clock id is written to the local.
    let r = unsafe { libc::pthread_getcpuclockid(libc::pthread_self(), &mut clock) };
    assert_eq!(r, 0, "pthread_getcpuclockid");
    CALLER_CLOCK.set(clock).expect("one watchdog a process");
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(50));
            if let Some((since, cpu, what)) = CURRENT.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
                let used = cpu_seconds(clock) - cpu;
                if used > budget {
                    eprintln!("fuzz: {what} has taken more than {budget} s (of CPU time)");
                    std::process::exit(3);
                }
                if since.elapsed() > hang {
                    eprintln!("fuzz: {what} has not returned in {} s (a hang)", hang.as_secs());
                    std::process::exit(3);
                }
            }
        }
    });
}

/// One summary line per episode: calls, the four statuses, longest message and name.
fn summary<V>(k: usize, x: &Ctx<V>) -> String {
    let s = &x.statuses;
    format!(
        "fuzz-done {k} {} {} {} {} {} {} {}",
        x.calls, s[0], s[1], s[2], s[3], x.longest_message, x.longest_name
    )
}

/// The child's side of the tests below: episodes or one named reproducer, under the
/// address-space limit and the call budget. Started by them only; alone it returns at once.
#[test]
fn fuzz_child() {
    let Some(job) = child::job() else { return };
    child::limit_address_space(child::ADDRESS_SPACE_BYTES);
    start_watchdog();
    let words: Vec<&str> = job.split(' ').collect();
    match words[..] {
        ["episodes", first, count] => {
            let first: usize = first.parse().unwrap();
            for k in first..first + count.parse::<usize>().unwrap() {
                println!("fuzz-episode {k}");
                let line = if k % 2 == 0 {
                    summary(k, &run_episode::<V2>(k))
                } else {
                    summary(k, &run_episode::<V3>(k))
                };
                println!("{line}");
            }
        }
        ["reproducer", name, "2"] => run_reproducer::<V2>(name),
        ["reproducer", name, "3"] => run_reproducer::<V3>(name),
        _ => panic!("no such job: {job}"),
    }
}

fn run_reproducer<V: Version>(name: &str) {
    let table = reproducers::<V>();
    let case = table.iter().find(|r| r.0 == name).unwrap_or_else(|| panic!("no reproducer {name}"));
    let mut x = Ctx::<V>::new(0);
    (case.1)(&mut x);
    for i in 0..POOL {
        x.free(i);
    }
}

fn version_of(k: usize) -> &'static str {
    if k % 2 == 0 { V2::NAME } else { V3::NAME }
}

/// `FUZZ_CALLS` calls (10⁵ by default) in episodes of [`EPISODE_CALLS`], each version every
/// other episode, `FUZZ_EPISODES_PER_CHILD` episodes to a child process (under the 3 GiB
/// address-space limit and the per-call budget), `FUZZ_JOBS` children at a time (1). A
/// child that fails (an assertion, an abort, a crash, a call over budget) fails the test with
/// the episode, its seed and version, the child's last words, and the episode replayed alone
/// with every call traced (`FUZZ_TRACE=1`): the call that died and the calls before it.
#[test]
fn fuzz_the_c_functions_with_seeded_random_calls() {
    let calls = env_usize("FUZZ_CALLS", 100_000);
    let per_child = env_usize("FUZZ_EPISODES_PER_CHILD", 25).max(1);
    let jobs = env_usize("FUZZ_JOBS", 1).max(1);
    let episodes = calls.div_ceil(EPISODE_CALLS);
    let next = std::sync::atomic::AtomicUsize::new(0);
    // per version: calls, OK, Warning, Discard, Error, longest message, longest name
    let totals = Mutex::new([[0usize; 7]; 2]);
    let started = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| {
                loop {
                    let first = next.fetch_add(per_child, std::sync::atomic::Ordering::Relaxed);
                    if first >= episodes {
                        return;
                    }
                    let count = per_child.min(episodes - first);
                    let out = child::run("fuzz_child", &format!("episodes {first} {count}"), &[]);
                    let mut died = first;
                    for line in out.stdout.lines() {
                        let w: Vec<&str> = line.split(' ').collect();
                        match w[..] {
                            ["fuzz-episode", k] => died = k.parse().unwrap(),
                            ["fuzz-done", k, ref rest @ ..] => {
                                let k: usize = k.parse().unwrap();
                                let mut t = totals.lock().unwrap();
                                for (j, v) in rest.iter().enumerate() {
                                    let v: usize = v.parse().unwrap();
                                    let slot = &mut t[k % 2][j];
                                    *slot = if j >= 5 { (*slot).max(v) } else { *slot + v };
                                }
                            }
                            _ => {}
                        }
                    }
                    if !out.status.success() {
                        let replay =
                            child::run("fuzz_child", &format!("episodes {died} 1"), &[("FUZZ_TRACE", "1")]);
                        panic!(
                            "fuzz episode {died} ({}, seed {:#x}) failed: {}\n{}\n\
                             --- replayed alone with every call traced ({}), the last calls:\n{}",
                            version_of(died),
                            episode_seed(died),
                            out.ending(),
                            out.stderr_tail(40),
                            replay.ending(),
                            replay.stderr_tail(40)
                        );
                    }
                }
            });
        }
    });
    let t = totals.into_inner().unwrap();
    let secs = started.elapsed().as_secs_f64();
    for (v, t) in t.iter().enumerate() {
        println!(
            "{}: {} calls: {} OK, {} Warning, {} Discard, {} Error; longest message {} bytes, longest \
             name {} bytes",
            version_of(v),
            t[0],
            t[1],
            t[2],
            t[3],
            t[4],
            t[5],
            t[6]
        );
    }
    let made = t[0][0] + t[1][0];
    println!("{made} calls in {episodes} episodes in {secs:.1} s: {:.0} calls/s", made as f64 / secs);
    assert!(made >= calls, "{made} calls made, {calls} asked for");
    assert!(t[0][0] > 0 && t[1][0] > 0, "both versions called");
}

/// Each reproducer of the million-call fuzz (issue 43), in both versions, in its own child
/// under the address-space limit and the call budget: the unit answers each with an error and
/// a message, or OK with finite values.
#[test]
fn the_million_call_fuzz_reproducers_end_in_an_error_or_finite_values() {
    let mut failed = Vec::new();
    for (name, _) in reproducers::<V2>() {
        for v in ["2", "3"] {
            let out = child::run("fuzz_child", &format!("reproducer {name} {v}"), &[]);
            if !out.status.success() {
                failed.push(format!("{name} (FMI {v}.0): {}\n{}", out.ending(), out.stderr_tail(12)));
            }
        }
    }
    assert!(failed.is_empty(), "{} reproducers failed:\n{}", failed.len(), failed.join("\n\n"));
}
