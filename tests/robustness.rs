//! Nothing a caller passes through the C functions aborts or hangs the host: one test per
//! row of the robustness table that the FMI boundary answers (non-finite communication
//! points and step sizes, steps that do not advance time or are too long, edited and
//! foreign FMU state blobs, states holding values the unit accepted before initialization,
//! unbounded log messages). Each test runs on its own thread under a generous time bound
//! (a hang fails it), and every refusal must come with a message saying why.

mod common;

use common::logged::{Logged, bounded};
use crane::fmi::abi::*;
use crane::fmi::c_types::*;
use crane::fmi::description::guid;
use crane::fmi::fmu_state::{MAX_HORIZON, MAX_STATE_BYTES, SavedState};
use crane::fmi::instance::MAX_STEP_SIZE;
use crane::fmi::logger::{MAX_MESSAGE_BYTES, MAX_NAME_BYTES};
use crane::fmi::settings::MAX_STRING_BYTES;
use crane::registry::Value;

/// A bound on each test far above what its calls need: only a hang reaches it.
const BOUND_S: u64 = 60;

#[test]
fn row4_do_step_with_a_non_finite_point_or_step_is_refused_and_time_stays_finite() {
    bounded(BOUND_S, "row 4", || {
        let inf = f64::INFINITY;
        for (t, h) in [(inf, 1e-3), (-inf, 1e-3), (f64::NAN, 1e-3), (0.0, inf), (0.0, -inf), (0.0, f64::NAN)]
        {
            let f = Logged::initialized(&[], 0.0, None);
            assert_eq!(fmi2DoStep(f.c, t, h, fmi2True), fmi2Error, "DoStep({t}, {h})");
            let msg = f.last_error();
            assert!(msg.contains("finite"), "DoStep({t}, {h}): {msg}");
            assert_eq!(f.time(), 0.0, "DoStep({t}, {h}) moved the time");
            // the error state refuses further steps
            assert_eq!(fmi2DoStep(f.c, 0.0, 1e-3, fmi2True), fmi2Error);
        }
        // the same with a stop time (inf > stop is false, -inf < stop is true)
        let f = Logged::initialized(&[], 0.0, Some(10.0));
        assert_eq!(fmi2DoStep(f.c, -inf, 1e-3, fmi2True), fmi2Error);
        assert_eq!(f.time(), 0.0);
    });
}

#[test]
fn row4_setup_experiment_and_inputs_refuse_non_finite_values() {
    bounded(BOUND_S, "row 4 (experiment)", || {
        let inf = f64::INFINITY;
        // (tolerance defined, tolerance, start, stop defined, stop)
        for (td, tol, start, sd, stop) in [
            (0, 0.0, inf, 0, 0.0),
            (0, 0.0, f64::NAN, 0, 0.0),
            (0, 0.0, 0.0, 1, inf),
            (0, 0.0, 0.0, 1, f64::NAN),
            (0, 0.0, 1.0, 1, 0.5),
            (1, f64::NAN, 0.0, 0, 0.0),
            (1, -inf, 0.0, 0, 0.0),
            (1, 0.0, 0.0, 0, 0.0),
        ] {
            let f = Logged::new();
            assert_eq!(fmi2SetupExperiment(f.c, td, tol, start, sd, stop), fmi2Error, "{tol} {start} {stop}");
            assert!(f.last_error().contains("is not allowed"), "{}", f.last_error());
        }
        // an undefined tolerance or stop time is not looked at
        let f = Logged::new();
        assert_eq!(fmi2SetupExperiment(f.c, 0, f64::NAN, 0.0, 0, f64::NAN), fmi2OK);
        // the input is held over a step: it must be finite
        for u in [inf, -inf, f64::NAN] {
            let f = Logged::initialized(&[("command", 3)], 0.0, None);
            assert_eq!(f.set_real("u_acc_ext", u), fmi2Error);
            assert!(f.last_error().contains("u_acc_ext"), "{}", f.last_error());
        }
    });
}

#[test]
fn row12_a_step_that_does_not_advance_time_is_refused_naming_t_h_and_the_resolution() {
    bounded(BOUND_S, "row 12", || {
        let f = Logged::initialized(&[], 1e8, None);
        // the spacing of f64 at 1e8 is 2^-26 s = 1.49e-8 s: 1e8 + 1e-9 rounds to 1e8
        let resolution = 2f64.powi(-26);
        assert_eq!(1e8 + 1e-9, 1e8);
        assert_eq!(fmi2DoStep(f.c, 1e8, 1e-9, fmi2True), fmi2Error);
        let msg = f.last_error();
        // messages show a computed number to 6 significant digits (crane::digits)
        let shown = format!("{} s", crane::digits::significant(resolution, 6));
        assert_eq!(shown, "1.49012e-8 s");
        for part in ["t = 100000000 s", "h = 1e-9 s", &shown, "resolution"] {
            assert!(msg.contains(part), "{part:?} not in: {msg}");
        }
        assert_eq!(f.time(), 1e8);
        // a step the resolution can represent moves the time
        let f = Logged::initialized(&[], 1e8, None);
        assert_eq!(fmi2DoStep(f.c, 1e8, 1e-7, fmi2True), fmi2OK, "{}", f.last_error());
        assert!(f.time() > 1e8);
    });
}

#[test]
fn row12_a_step_longer_than_the_stated_maximum_is_refused_up_front() {
    bounded(BOUND_S, "row 12 (long step)", || {
        for h in [1e300, f64::MAX, MAX_STEP_SIZE * (1.0 + 1e-12)] {
            let f = Logged::initialized(&[], 0.0, None);
            assert_eq!(fmi2DoStep(f.c, 0.0, h, fmi2True), fmi2Error, "h = {h}");
            let msg = f.last_error();
            assert!(msg.contains(&format!("at most {MAX_STEP_SIZE} s")), "{msg}");
            assert_eq!(f.time(), 0.0);
        }
        // the longest step is taken, and ends where it should: the command is over by then,
        // so the jib stands at d = 0.6 m (Table 1) at rest
        let f = Logged::initialized(&[("command", 1)], 0.0, None);
        assert_eq!(fmi2DoStep(f.c, 0.0, MAX_STEP_SIZE, fmi2True), fmi2OK, "{}", f.last_error());
        assert_eq!(f.time(), MAX_STEP_SIZE);
        assert!((f.real("x").unwrap() - 0.6).abs() < 1e-12);
        assert!(f.real("v").unwrap().abs() < 1e-12);
    });
}

/// A default run stepped to 0.5 s, its state and the state's serialized bytes.
fn stepped() -> (Logged, fmi2FMUstate, Vec<u8>) {
    let f = Logged::initialized(&[], 0.0, None);
    for k in 0..5 {
        assert_eq!(fmi2DoStep(f.c, k as f64 * 0.1, 0.1, fmi2True), fmi2OK);
    }
    let s = f.get_state();
    let bytes = f.serialize(s);
    (f, s, bytes)
}

/// `bytes` decoded, changed by `edit` and encoded again.
fn edited(bytes: &[u8], edit: impl FnOnce(&mut SavedState)) -> Vec<u8> {
    let mut s = SavedState::from_bytes(bytes, guid()).expect("the unit reads its own blob");
    edit(&mut s);
    s.to_bytes().unwrap()
}

#[test]
fn row9_an_edited_state_naming_a_script_is_refused_without_reading_it() {
    bounded(BOUND_S, "row 9 (script)", || {
        // a FIFO: opening it for reading would block until a writer comes, which never does
        let dir = std::env::temp_dir().join(format!("crane-row9-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("never.rhai");
        let _ = std::fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
        assert!(made.success());
        let (f, _, bytes) = stepped();
        let blob = edited(&bytes, |s| {
            s.settings.set_named("maneuver", Value::String(fifo.to_string_lossy().into_owned()));
        });
        // the blob is well formed: it is handed out, and refused when it would be restored
        let state = f.deserialize(&blob).expect("a well-formed state");
        assert_eq!(fmi2SetFMUstate(f.c, state), fmi2Error);
        let msg = f.last_error();
        assert!(msg.contains("never runs a script") && msg.contains("never.rhai"), "{msg}");
        // into a fresh instance as well
        let g = Logged::new();
        let state = g.deserialize(&blob).expect("a well-formed state");
        assert_eq!(fmi2SetFMUstate(g.c, state), fmi2Error);
        assert!(g.last_error().contains("never runs a script"));
        std::fs::remove_dir_all(&dir).unwrap();
    });
}

#[test]
fn row9_a_script_driven_state_restores_into_the_instance_that_ran_the_script() {
    bounded(BOUND_S, "row 9 (own script)", || {
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/pick_place.rhai");
        let f = Logged::new();
        assert_eq!(f.set_real("h", 0.2), fmi2OK);
        assert_eq!(f.set_string("maneuver", script), fmi2OK);
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK, "{}", f.last_error());
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.5, fmi2True), fmi2OK);
        let x = f.real("x").unwrap();
        let blob = f.serialize(f.get_state());
        assert_eq!(fmi2DoStep(f.c, 0.5, 0.5, fmi2True), fmi2OK);
        let state = f.deserialize(&blob).unwrap();
        assert_eq!(fmi2SetFMUstate(f.c, state), fmi2OK, "{}", f.last_error());
        assert_eq!(f.real("x").unwrap().to_bits(), x.to_bits());
    });
}

#[test]
fn row9_an_edited_huge_time_or_inconsistent_simulation_is_refused() {
    bounded(BOUND_S, "row 9 (values)", || {
        let (f, _, bytes) = stepped();
        type Edit = fn(&mut SavedState);
        let cases: &[(&str, Edit, &str)] = &[
            ("time 1e300", |s| s.time = 1e300, "1e300"),
            (
                "time and simulation at 1e300",
                |s| {
                    s.time = 1e300;
                    s.snapshot.as_mut().unwrap().t = 1e300;
                },
                "at most",
            ),
            (
                "time past the horizon",
                |s| {
                    s.time = 2.0 * MAX_HORIZON;
                    s.snapshot.as_mut().unwrap().t = 2.0 * MAX_HORIZON;
                },
                "at most",
            ),
            ("time inf", |s| s.time = f64::INFINITY, "not finite"),
            ("time before the start", |s| s.time = -1.0, "before the start"),
            ("time past the stop", |s| s.experiment.stop = Some(0.25), "past the stop"),
            ("stop before start", |s| s.experiment.stop = Some(-1.0), "stopTime"),
            ("start NaN", |s| s.experiment.start = f64::NAN, "startTime"),
            ("simulation elsewhere", |s| s.snapshot.as_mut().unwrap().t = 0.2, "stands at"),
            ("NaN plant state", |s| s.snapshot.as_mut().unwrap().y[0] = f64::NAN, "finite"),
            ("inf plant state", |s| s.snapshot.as_mut().unwrap().y[2] = f64::INFINITY, "finite"),
            (
                "negative quadrature",
                |s| *s.snapshot.as_mut().unwrap().y.last_mut().unwrap() = -1.0,
                "negative",
            ),
            (
                "short plant state",
                |s| {
                    s.snapshot.as_mut().unwrap().y.pop();
                },
                "values",
            ),
            (
                "other n_modes",
                |s| {
                    s.settings.set_named("n_modes", Value::Integer(2));
                },
                "values",
            ),
            ("negative step", |s| s.snapshot.as_mut().unwrap().h[0] = -1e-3, "proposed steps"),
            ("NaN step", |s| s.snapshot.as_mut().unwrap().h[1] = f64::NAN, "proposed steps"),
            ("held input on a command", |s| s.snapshot.as_mut().unwrap().hold = Some([0.0; 4]), "drive"),
            (
                "instantiated with a simulation",
                |s| s.mode = crane::fmi::state_machine::Mode::Instantiated,
                "instantiated",
            ),
            ("step mode without a simulation", |s| s.snapshot = None, "no simulation"),
            ("input NaN", |s| s.inputs.u_acc_ext = f64::NAN, "u_acc_ext"),
            (
                "invalid parameter",
                |s| {
                    s.settings.set_named("h", Value::Real(0.6));
                },
                "h",
            ),
            (
                "bad enumeration",
                |s| {
                    s.settings.set_named("model", Value::Integer(3));
                },
                "model",
            ),
            (
                "rtol NaN",
                |s| {
                    s.settings.set_named("rtol", Value::Real(f64::NAN));
                },
                "rtol",
            ),
            (
                "long maneuver",
                |s| {
                    s.settings.set_named("maneuver", Value::String("x".repeat(MAX_STRING_BYTES + 1)));
                },
                "bytes",
            ),
        ];
        for (name, edit, part) in cases {
            let blob = edited(&bytes, edit);
            // refused on reading, or at the latest on restoring; never a hang
            let refused = match f.deserialize(&blob) {
                Err(st) => st == fmi2Error,
                Ok(state) => fmi2SetFMUstate(f.c, state) == fmi2Error,
            };
            assert!(refused, "{name} was accepted");
            let msg = f.last_error();
            assert!(msg.contains(part), "{name}: {part:?} not in {msg}");
            // the instance comes out of the error state through its own good state
            let good = f.deserialize(&bytes).unwrap();
            assert_eq!(fmi2SetFMUstate(f.c, good), fmi2OK, "{}", f.last_error());
        }
        // a start time moved as far as the time is consistent; the next step is refused, fast
        let blob = edited(&bytes, |s| {
            s.experiment.start = 1e300;
            s.time = 1e300 + 0.5;
        });
        let state = f.deserialize(&blob).unwrap();
        assert_eq!(fmi2SetFMUstate(f.c, state), fmi2OK, "{}", f.last_error());
        assert_eq!(fmi2DoStep(f.c, 1e300, MAX_STEP_SIZE, fmi2True), fmi2Error);
        assert!(f.last_error().contains("does not advance the time"), "{}", f.last_error());
    });
}

#[test]
fn row9_truncated_foreign_random_and_oversized_blobs_are_refused() {
    bounded(BOUND_S, "row 9 (blobs)", || {
        let (f, _, bytes) = stepped();
        for n in 0..bytes.len() {
            assert_eq!(f.deserialize(&bytes[..n]), Err(fmi2Error), "{n} of {} bytes", bytes.len());
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(f.deserialize(&longer), Err(fmi2Error));
        assert!(f.last_error().contains("1 bytes follow"), "{}", f.last_error());
        let foreign = edited(&bytes, |s| s.guid = "{00000000-0000-0000-0000-000000000000}".into());
        assert_eq!(f.deserialize(&foreign), Err(fmi2Error));
        assert!(f.last_error().contains("GUID"), "{}", f.last_error());
        let huge = vec![0xffu8; MAX_STATE_BYTES + 1];
        assert_eq!(f.deserialize(&huge), Err(fmi2Error));
        assert!(f.last_error().contains(&format!("{MAX_STATE_BYTES} bytes")), "{}", f.last_error());
        // JSON (the old format) is not a state
        assert_eq!(f.deserialize(br#"{"guid":"x","time":1e300}"#), Err(fmi2Error));
        // single flipped bytes: read and checked, or refused, never a crash (restoring one would
        // design whatever parameters the flip made: the design's own bounds are not this test's)
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            if let Ok(mut state) = f.deserialize(&b) {
                // SAFETY: `state` is a local fmi2FMUstate holding the state fmi2DeSerializeFMUstate just
                // made for `f.c`, and it is freed only here.
                assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, fmi2OK);
            }
        }
    });
}

#[test]
fn row10_a_state_with_values_accepted_before_initialization_round_trips_bit_for_bit() {
    bounded(BOUND_S, "row 10", || {
        let f = Logged::new();
        let nan = f64::from_bits(0x7ff8_dead_beef_0001); // a NaN with a payload
        assert_eq!(f.set_real("h", nan), fmi2OK);
        assert_eq!(f.set_real("W", f64::INFINITY), fmi2OK);
        assert_eq!(f.set_real("a", f64::NEG_INFINITY), fmi2OK);
        assert_eq!(f.set_integer("model", 3), fmi2OK);
        assert_eq!(f.set_integer("sine_terms", 65), fmi2OK);
        assert_eq!(f.set_integer("n_modes", i32::MIN), fmi2OK);
        let bytes = f.serialize(f.get_state());
        let g = Logged::new();
        let state = g.deserialize(&bytes).unwrap_or_else(|_| panic!("{}", g.last_error()));
        assert_eq!(fmi2SetFMUstate(g.c, state), fmi2OK, "{}", g.last_error());
        assert_eq!(g.serialize(state), bytes);
        // the values come back bit for bit; the enumeration as it was set
        assert_eq!(g.set_integer("d", 1), fmi2Error); // d is a Real: a wrong-type call is refused…
        let state = g.deserialize(&bytes).unwrap();
        assert_eq!(fmi2SetFMUstate(g.c, state), fmi2OK); // …and the state leads out of the error
        assert_eq!(fmi2EnterInitializationMode(g.c), fmi2OK);
        assert_eq!(g.real("h").map(f64::to_bits), Ok(nan.to_bits()));
        assert_eq!(g.real("W"), Ok(f64::INFINITY));
        assert_eq!(g.real("a"), Ok(f64::NEG_INFINITY));
        assert_eq!(g.integer("model"), Ok(3));
        assert_eq!(g.integer("sine_terms"), Ok(65));
        // and initialization refuses them, as it would have without the state
        assert_eq!(fmi2ExitInitializationMode(g.c), fmi2Error);
        assert!(g.last_error().contains("is not allowed"), "{}", g.last_error());
    });
}

#[test]
fn row11_log_messages_are_bounded_whatever_the_caller_passed() {
    bounded(BOUND_S, "row 11", || {
        // a 10 MB maneuver is refused with a short message naming its length
        let f = Logged::try_new("robust", true).unwrap();
        let long = "m".repeat(10_000_000);
        assert_eq!(f.set_string("maneuver", &long), fmi2Error);
        let msg = f.last_error();
        assert!(msg.contains("10000000 bytes") && msg.contains(&MAX_STRING_BYTES.to_string()), "{msg}");
        // the longest accepted string, quoted in the error of the design
        let f = Logged::try_new("robust", true).unwrap();
        let path = format!("/nonexistent/{}", "p".repeat(MAX_STRING_BYTES - 13));
        assert_eq!(path.len(), MAX_STRING_BYTES);
        assert_eq!(f.set_string("maneuver", &path), fmi2OK);
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2Error);
        // a 1 MB instance name with debug logging on
        let name = "n".repeat(1_000_000);
        let g = Logged::try_new(&name, true).expect("any name is a name");
        assert_eq!(fmi2DoStep(g.c, 0.0, 1.0, fmi2True), fmi2Error);
        for l in [&f, &g] {
            let r = l.log.lock().unwrap();
            assert!(r.count > 0);
            assert!(r.longest_message <= MAX_MESSAGE_BYTES, "a message of {} bytes", r.longest_message);
            assert!(r.longest_name <= MAX_NAME_BYTES, "a name of {} bytes", r.longest_name);
        }
        let r = g.log.lock().unwrap();
        assert_eq!(r.longest_name, MAX_NAME_BYTES);
        assert!(r.last.iter().any(|(.., m)| m.contains("not allowed in the instantiated state")));
    });
}
