//! A run that stops before the move ends says so: the unit logs a warning naming T and the
//! stop time (category `logStatusWarning`, sent with debug logging off), and `crane simulate
//! --t-end` shorter than T warns and reports the residual at t_end as such (MODEL.md §6). The
//! outputs read are those of the instance as it stands after every change.

#![allow(non_upper_case_globals)]

mod common;

use common::crane;
use common::logged::Logged;
use crane::fmi::abi::{fmi2GetReal, fmi2SetFMUstate};
use crane::fmi::c_types::*;

/// The warnings the logger received (status fmi2Warning), with their category.
fn warnings(f: &Logged) -> Vec<(String, String)> {
    let r = f.log.lock().unwrap();
    r.last.iter().filter(|(s, ..)| *s == fmi2Warning).map(|(_, c, m)| (c.clone(), m.clone())).collect()
}

#[test]
fn a_stop_time_before_the_move_s_end_is_a_warning_naming_t_and_the_stop_time() {
    // Table 1's MSIC lasts T = m Δτ + d/v_f = 5 · 0.24 + 0.6/0.3 = 3.2 s (MODEL.md §4)
    let f = Logged::initialized(&[], 0.0, Some(1.5));
    let w = warnings(&f);
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, "logStatusWarning");
    assert!(w[0].1.contains("stop time 1.5 s") && w[0].1.contains("T = 3.2"), "{}", w[0].1);
    // from a later start the move ends later: 1 + 3.2 = 4.2 s > 4 s
    let f = Logged::initialized(&[], 1.0, Some(4.0));
    assert_eq!(warnings(&f).len(), 1, "start 1 s, stop 4 s: the move ends at 4.2 s");
}

#[test]
fn a_stop_time_after_the_move_or_none_or_the_external_input_gives_no_warning() {
    for (integers, start, stop) in [
        (&[][..], 0.0, Some(3.3)),
        (&[][..], 0.0, None),
        (&[("command", 3)][..], 0.0, Some(0.5)), // external: the jib follows the input, no move
    ] {
        let f = Logged::initialized(integers, start, stop);
        assert!(warnings(&f).is_empty(), "{integers:?} {stop:?}: {:?}", warnings(&f));
    }
}

#[test]
fn simulate_with_t_end_before_t_warns_and_names_the_residual_at_t_end() {
    let (ok, out, err) = crane(&["simulate", "--t-end", "1"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("warning") && err.contains("--t-end = 1 s") && err.contains("T = 3.2000 s"),
        "{err}"
    );
    assert!(out.contains("residual at t_end = ") && out.contains("(the move ends at T = 3.2000 s)"), "{out}");
    assert!(!out.contains("% of TORB"), "no percentage of a move that did not end: {out}");
    // mid-move (t = 1 s < t_a = 1.2 s) the plant swings: eq. 15 is far from the residual at T,
    // which the negated deceleration brings to ~0.1 % of TORB's (MODEL.md §4)
    let value = |s: &str, key: &str| -> f64 {
        let rest = &s[s.find(key).unwrap() + key.len()..];
        rest.split([' ', ',', '(']).next().unwrap().parse().unwrap()
    };
    let (ok, full, err) = crane(&["simulate"]);
    assert!(ok, "{err}");
    assert!(!err.contains("warning"), "{err}");
    assert!(value(&out, "residual at t_end = ") > 10.0 * value(&full, "residual at T = "), "{out}\n{full}");
}

/// The outputs read after a step, a new input or a restored state are those of the instance
/// as it is then, read one by one or together: under a held input `a` from rest the jib is at
/// `x = a t²/2`, `v = a t`.
#[test]
fn outputs_read_after_any_change_are_those_of_the_change() {
    let f = Logged::initialized(&[("command", 3)], 0.0, None);
    let read = |names: &[&str]| -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| common::logged::vr(n)).collect();
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: `vrs` and `v` are vectors of the same length `vrs.len()`, alive across the call; `f.c` is
        // the live instance `f` owns.
        let status = unsafe { fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        assert_eq!(status, fmi2OK, "{}", f.last_error());
        v
    };
    assert_eq!(read(&["x", "v", "u_acc"]), [0.0, 0.0, 0.0]);
    // the new input is reported at once, before any step
    assert_eq!(f.set_real("u_acc_ext", 0.5), fmi2OK);
    assert_eq!(read(&["u_acc", "x"]), [0.5, 0.0]);
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    let at = |t: f64| [0.5 * 0.5 * t * t, 0.5 * t];
    let close = |got: &[f64], want: [f64; 2], what: &str| {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 1e-12, "{what}: {got:?}, want {want:?}");
        }
    };
    close(&read(&["x", "v"]), at(0.1), "t = 0.1 s");
    // one by one, with a parameter between, the same values
    close(&[f.get_real("x"), f.get_real("v")], at(0.1), "one by one");
    let mixed = read(&["x", "dtau", "v"]);
    close(&[mixed[0], mixed[2]], at(0.1), "with a parameter between");
    let saved = f.get_state();
    assert_eq!(f.step(0.1, 0.1), fmi2OK);
    close(&read(&["x", "v"]), at(0.2), "t = 0.2 s");
    assert_eq!(fmi2SetFMUstate(f.c, saved), fmi2OK);
    close(&read(&["x", "v"]), at(0.1), "restored to t = 0.1 s");
    // the input held over the next step changes the acceleration reported now
    assert_eq!(f.set_real("u_acc_ext", -0.25), fmi2OK);
    assert_eq!(read(&["u_acc"]), [-0.25]);
}
