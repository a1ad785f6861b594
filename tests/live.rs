//! Live runs on the nonlinear plant: a target schedule followed by re-plans from the
//! simulated state, and a speed demand shaped sample by sample. Each run must end at rest
//! at its last target (the jib to 1e-6 m and 1e-9 m/s by its exact kinematics, the eq. 15
//! residual of the integrated plant under 1 % of TORB's for the same displacement on the
//! same plant), within |ü| <= a_max and |u̇| <= v_max at every sample.

use crane::command::{Impulses, LiveShaper, ReplanSpec, ShaperKind, torb};
use crane::model::{ModelKind, Params};
use crane::sim::{LiveError, LiveRun, Response, Rig, Tolerances};

fn rig() -> Rig {
    Rig::new(&Params::default(), ModelKind::Nonlinear, Tolerances::default()).unwrap()
}

fn spec() -> ReplanSpec {
    ReplanSpec::on_grid(0.01)
}

/// Mean eq. (15) residual over `[from, from + window]` of a response (the nonlinear plant
/// trades energy between its modes at rest, so an instant's value beats; the mean does not).
fn mean_residual(r: &Response, from: f64, window: f64) -> f64 {
    let v: Vec<f64> =
        r.t.iter()
            .zip(r.vib_amp())
            .filter(|(t, _)| **t >= from && **t <= from + window)
            .map(|(_, v)| v)
            .collect();
    assert!(v.len() > 100, "{} samples in the window", v.len());
    v.iter().sum::<f64>() / v.len() as f64
}

/// TORB's mean residual on the rig's plant over `window` after its move of `d` from rest.
fn torb_residual(rig: &Rig, d: f64, window: f64) -> f64 {
    let p = &rig.params;
    let c = torb(d.abs(), p.v_max, p.a_max).unwrap();
    let r = rig.command(&c, &[]).unwrap().sample(c.duration() + window, 0.01).unwrap();
    mean_residual(&r, c.duration(), window)
}

fn check_limits(rig: &Rig, run: &LiveRun) {
    let p = &rig.params;
    for (k, (&a, &v)) in run.response.u_acc.iter().zip(&run.response.v).enumerate() {
        assert!(a.abs() <= p.a_max * (1.0 + 1e-12), "|ü| = {a} at sample {k}");
        assert!(v.abs() <= p.v_max * (1.0 + 1e-12), "|u̇| = {v} at sample {k}");
    }
}

/// At rest at `target` at the run's end; the mean residual after the last arrival within
/// `fraction` of TORB's over the same displacement and window.
fn check_rest(rig: &Rig, run: &LiveRun, target: f64, fraction: f64) {
    let r = &run.response;
    let last = r.len() - 1;
    let (x, v) = (r.x[last], r.v[last]);
    assert!((x - target).abs() < 1e-6, "x = {x}, target {target}");
    assert!(v.abs() < 1e-9, "v = {v}");
    assert_eq!(r.u_acc[last], 0.0);
    let arrival = run.arrivals.last().unwrap().arrival;
    let window = r.t[last] - arrival;
    let residual = mean_residual(r, arrival, window);
    let reference = torb_residual(rig, target, window);
    assert!(residual < fraction * reference, "residual {residual:e}, TORB's {reference:e}");
    check_limits(rig, run);
}

/// The run on the linear plant (the design model: rest to the integrator's tolerance) and
/// on the nonlinear plant (its nonlinearity left: within `fraction` of TORB's).
fn both_models(schedule: &[(f64, f64)], t_end: f64, target: f64, fraction: f64) -> LiveRun {
    let linear = Rig::new(&Params::default(), ModelKind::Linear, Tolerances::default()).unwrap();
    let run = linear.track(&spec(), schedule, t_end, 0.01).unwrap();
    check_rest(&linear, &run, target, 1e-4);
    let rig = rig();
    let run = rig.track(&spec(), schedule, t_end, 0.01).unwrap();
    check_rest(&rig, &run, target, fraction);
    run
}

#[test]
fn a_target_changed_twice_in_mid_move_ends_at_rest_at_the_last() {
    let schedule = [(0.0, 0.6), (1.0, 0.3), (2.0, 1.2)];
    let run = both_models(&schedule, 20.0, 1.2, 0.01);
    assert_eq!(run.replans, 3, "{:?}", run.kept);
    assert!(run.kept.is_empty());
    // each change came before the plan in force arrived: mid-move
    for w in run.arrivals.windows(2) {
        assert!(
            w[0].arrival > w[1].time,
            "plan from {} arrives at {}, before the change at {}",
            w[0].time,
            w[0].arrival,
            w[1].time
        );
    }
    let arrival = run.arrivals.last().unwrap().arrival;
    assert!(arrival < 12.0, "arrival {arrival}");
}

#[test]
fn a_reversal_in_mid_move_ends_at_rest() {
    let schedule = [(0.0, 0.8), (1.2, -0.2)];
    let run = both_models(&schedule, 20.0, -0.2, 0.01);
    assert_eq!(run.replans, 2);
    // moving forward when reversed
    let k = (1.2f64 / 0.01).round() as usize;
    assert!(run.response.v[k] > 0.1, "v = {}", run.response.v[k]);
    assert!(run.arrivals[0].arrival > 1.2);
}

#[test]
fn an_infeasible_re_plan_keeps_the_plan_in_force_and_is_reported() {
    // a target 1e6 m away needs more grid steps than a re-plan may have: the first plan stays
    let rig = rig();
    let schedule = [(0.0, 0.6), (1.0, 1e6)];
    let run = rig.track(&spec(), &schedule, 20.0, 0.01).unwrap();
    assert_eq!(run.replans, 1);
    assert_eq!(run.kept.len(), 1);
    assert_eq!(run.kept[0].0, 1.0);
    assert!(run.kept[0].1.contains("grid steps"), "{}", run.kept[0].1);
    check_rest(&rig, &run, 0.6, 0.01);
}

#[test]
fn bad_schedules_are_named() {
    let rig = rig();
    let err = |schedule: &[(f64, f64)], t_end: f64| -> String {
        match rig.track(&spec(), schedule, t_end, 0.01) {
            Err(e @ LiveError::Schedule { .. }) => e.to_string(),
            other => panic!("{:?}", other.map(|r| r.replans)),
        }
    };
    assert!(err(&[], 5.0).contains("1 to 500 pairs"));
    assert!(err(&[(0.5, 0.1)], 5.0).contains("first pair at t = 0"));
    assert!(err(&[(0.0, 0.1), (0.0, 0.2)], 5.0).contains("strictly ascending"));
    assert!(err(&[(0.0, f64::NAN)], 5.0).contains("finite"));
    assert!(err(&[(0.0, 0.1), (6.0, 0.2)], 5.0).contains("up to t_end"));
    assert!(err(&[(0.0, 0.1)], 1e9).contains("at most 3600"));
    let shaper = LiveShaper::for_plant(&rig.params, ShaperKind::Zvd, 0.05, 0.01).unwrap();
    let e = rig.joystick(shaper, &[(0.0, 0.1), (-1.0, 0.0)], 5.0, 0.01).unwrap_err().to_string();
    assert!(e.contains("v_demand") && e.contains("ascending"), "{e}");
}

/// Demand above v_max (so limited) forward, released, then backward, released.
const SESSION: [(f64, f64); 4] = [(0.0, 0.5), (4.0, 0.0), (5.0, -0.2), (8.0, 0.0)];

/// The session to `t_end` = the release + the ramp down + the shaper's duration `t_m` + 2 s.
fn session(rig: &Rig, shaper: LiveShaper, t_m: f64) -> LiveRun {
    let t_end = 8.0 + rig.params.v_max / rig.params.a_max + t_m + 2.0;
    rig.joystick(shaper, &SESSION, t_end, 0.01).unwrap()
}

#[test]
fn a_joystick_session_ends_at_rest_after_release_within_the_limits() {
    let rig = rig();
    let p = &rig.params;
    let zvd = LiveShaper::for_plant(p, ShaperKind::Zvd, 0.05, 0.01).unwrap();
    let t_m = zvd.shaper().duration();
    let run = session(&rig, zvd, t_m);
    let plain = session(&rig, LiveShaper::new(Impulses::identity(), 0.01, p.v_max, p.a_max).unwrap(), t_m);
    assert!(!run.moving && !plain.moving);
    check_limits(&rig, &run);
    let r = &run.response;
    let last = r.len() - 1;
    // the demand of 0.5 m/s was limited to v_max
    assert!(r.v.iter().any(|v| (v - p.v_max).abs() < 1e-12));
    assert!(r.v[last].abs() < 1e-9, "v = {}", r.v[last]);
    assert_eq!(r.u_acc[last], 0.0);
    // the shaper keeps the ramp's distance: 0.3 m/s for 4 s less 0.2 m/s for 3 s, with
    // the ramps adding nothing (each ramp down mirrors its ramp up)
    assert!((r.x[last] - plain.response.x[last]).abs() < 1e-9);
    assert!((r.x[last] - (0.3 * 4.0 - 0.2 * 3.0)).abs() < 1e-9, "x = {}", r.x[last]);
    // ZVD leaves at most 1 % of the unshaped ramp's residual on the nonlinear plant
    let shaped = r.vib_amp()[last];
    let unshaped = plain.response.vib_amp()[last];
    assert!(shaped < 0.01 * unshaped, "residual {shaped:e}, the unshaped ramp's {unshaped:e}");
}

#[test]
fn a_1_mm_change_and_a_target_at_the_position_at_rest() {
    // 0.6 m, then 1 mm further in mid-move
    both_models(&[(0.0, 0.6), (1.0, 0.601)], 20.0, 0.601, 0.01);
    // at rest at the target: the plan is to stay, the jib never moves
    let run = rig().track(&spec(), &[(0.0, 0.0), (1.0, 0.0)], 3.0, 0.01).unwrap();
    assert_eq!(run.replans, 2);
    assert!(run.response.x.iter().chain(&run.response.v).chain(&run.response.u_acc).all(|v| *v == 0.0));
    assert!(run.response.theta().iter().all(|v| *v == 0.0));
}

#[test]
fn twenty_random_targets_at_random_times_end_at_rest_at_the_last() {
    // a fixed linear congruential sequence: targets in [-1, 1] m, 0.1 to 1.5 s apart
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    let mut uniform = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut schedule = vec![(0.0, 2.0 * uniform() - 1.0)];
    for _ in 1..20 {
        let t = schedule.last().unwrap().0 + 0.1 + 1.4 * uniform();
        schedule.push((t, 2.0 * uniform() - 1.0));
    }
    let target = schedule.last().unwrap().1;
    let t_end = schedule.last().unwrap().0 + 15.0;
    let linear = Rig::new(&Params::default(), ModelKind::Linear, Tolerances::default()).unwrap();
    let run = linear.track(&spec(), &schedule, t_end, 0.01).unwrap();
    assert_eq!(run.replans, 20, "{:?}", run.kept);
    check_rest(&linear, &run, target, 1e-4);
}

#[test]
fn corrections_from_the_plant_state_remove_the_nonlinear_drift() {
    // a time-optimal 1.2 m plan swings the load to about 7°, where the nonlinear plant leaves
    // the linear design model; re-planned only once, it keeps the drift, corrected every
    // second from the simulated state it ends far closer to rest, at nearly the same time
    let rig = rig();
    let once = ReplanSpec { correction: 0.0, ..spec() };
    let plain = rig.track(&once, &[(0.0, 1.2)], 20.0, 0.01).unwrap();
    let corrected = rig.track(&spec(), &[(0.0, 1.2)], 20.0, 0.01).unwrap();
    assert_eq!((plain.corrections, plain.replans), (0, 1));
    assert!(corrected.corrections >= 3, "{} corrections", corrected.corrections);
    let (t0, t1) = (plain.arrivals[0].arrival, corrected.arrivals[0].arrival);
    assert!(t1 >= t0 - 1e-9 && t1 < t0 + 0.2, "arrival {t0} s uncorrected, {t1} s corrected");
    let after = |run: &LiveRun| {
        let a = run.arrivals[0].arrival;
        mean_residual(&run.response, a, 20.0 - a)
    };
    let (kept, left) = (after(&plain), after(&corrected));
    assert!(left < 0.25 * kept, "residual {left:e} corrected, {kept:e} uncorrected");
    check_rest(&rig, &corrected, 1.2, 0.01);
    // the interval is checked before any work
    for bad in [-1.0, 0.001, f64::NAN, 1e5] {
        let e = rig.track(&ReplanSpec { correction: bad, ..spec() }, &[(0.0, 1.2)], 5.0, 0.01).unwrap_err();
        assert!(e.to_string().contains("replan_interval"), "{e}");
    }
}
