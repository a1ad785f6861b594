//! The unit's `command = target` against the library's live run (`Rig::track`) on the same
//! schedule and plant: the same re-plans from the same state (the jib's exact kinematics, the
//! integrated swing and slosh), so the jib agrees to rounding and the swing to the
//! integrator's tolerance; and `command = joystick` against `Rig::joystick` with the same
//! shaper and samples (the demand of each sample, the value held over the step reaching it).

mod common;

use common::logged::Logged;
use crane::command::{LiveShaper, ReplanSpec, ShaperKind};
use crane::fmi::c_types::*;
use crane::model::{ModelKind, Params};
use crane::sim::{Rig, Tolerances};

const H: f64 = 1e-3;

fn unit(command: i32) -> Logged {
    let f = Logged::new();
    assert_eq!(f.set_integer("command", command), fmi2OK);
    assert_eq!(f.set_real("robust_h", 0.0), fmi2OK);
    f
}

/// Steps `f` to `t_end` at 1 ms, setting `input` from `schedule` at the first point at or
/// after each time; the (t, x, v, θ) of every point.
fn stepped(f: &Logged, input: &str, schedule: &[(f64, f64)], t_end: f64) -> Vec<[f64; 4]> {
    assert_eq!(f.set_real(input, schedule[0].1), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK, "{}", f.last_error());
    let mut rows = Vec::new();
    let steps = (t_end / H).round() as usize;
    let mut next = 1;
    for k in 0..steps {
        let t = k as f64 * H;
        if next < schedule.len() && schedule[next].0 <= t + 1e-12 {
            assert_eq!(f.set_real(input, schedule[next].1), fmi2OK);
            next += 1;
        }
        assert_eq!(f.step(t, H), fmi2OK, "{}", f.last_error());
        rows.push([(k + 1) as f64 * H, f.get_real("x"), f.get_real("v"), f.get_real("theta")]);
    }
    rows
}

fn rig() -> Rig {
    Rig::new(&Params::default(), ModelKind::Nonlinear, Tolerances::default()).unwrap()
}

#[test]
fn the_unit_re_plans_and_corrects_as_the_library_does() {
    let schedule = [(0.0, 0.6), (1.0, 0.3), (2.0, 1.2)];
    // re-plans at the schedule's changes only, then also corrections every second: the
    // unit's come at the communication point of the library's times (both on the 1 ms grid)
    for interval in [0.0, 1.0] {
        let f = unit(14);
        assert_eq!(f.set_real("replan_interval", interval), fmi2OK);
        let rows = stepped(&f, "x_target", &schedule, 14.0);
        let spec = ReplanSpec { correction: interval, ..ReplanSpec::on_grid(0.01) };
        let run = rig().track(&spec, &schedule, 14.0, H).unwrap();
        assert_eq!(run.replans, 3);
        assert_eq!(f.get_integer("replans"), 3);
        assert_eq!(interval > 0.0, run.corrections > 0, "{} corrections", run.corrections);
        let r = &run.response;
        let theta = r.theta();
        let (mut dx, mut dtheta, mut theta_peak) = (0.0f64, 0.0f64, 0.0f64);
        for row in &rows {
            let k = (row[0] / H).round() as usize;
            assert!((r.t[k] - row[0]).abs() < 1e-9);
            dx = dx.max((row[1] - r.x[k]).abs());
            dtheta = dtheta.max((row[3] - theta[k]).abs());
            theta_peak = theta_peak.max(theta[k].abs());
        }
        println!(
            "target, corrections every {interval} s: max |x_unit - x_library| = {dx:e} m, \
             max |θ diff| = {dtheta:e} rad of {theta_peak} rad"
        );
        // the re-plans start from states that differ by the integrator's error (its steps land
        // on other times): the plans, and so the jib, differ by as little
        assert!(dx < 1e-8, "jib {dx}");
        assert!(dtheta < 1e-6 * theta_peak, "swing {dtheta} of {theta_peak}");
    }
}

#[test]
fn the_unit_shapes_a_demand_as_the_library_does() {
    // the unit's sample k takes the demand held over the step that reaches k Δ: a demand set
    // at t_i (a multiple of Δ) reaches the sample after it
    let schedule = [(0.0, 0.25), (1.5, -0.1), (3.0, 0.0)];
    let f = unit(15);
    assert_eq!(f.set_integer("live_shaper", 2), fmi2OK);
    let rows = stepped(&f, "v_demand", &schedule, 8.0);
    let lib_schedule: Vec<(f64, f64)> =
        schedule.iter().map(|&(t, v)| (if t == 0.0 { 0.0 } else { t + 0.01 }, v)).collect();
    let rig = rig();
    let shaper = LiveShaper::for_plant(&rig.params, ShaperKind::Zvd, 0.05, 0.01).unwrap();
    let run = rig.joystick(shaper, &lib_schedule, 8.0, H).unwrap();
    let r = &run.response;
    let theta = r.theta();
    let (mut dx, mut dv, mut dtheta) = (0.0f64, 0.0f64, 0.0f64);
    for row in &rows {
        let k = (row[0] / H).round() as usize;
        dx = dx.max((row[1] - r.x[k]).abs());
        dv = dv.max((row[2] - r.v[k]).abs());
        dtheta = dtheta.max((row[3] - theta[k]).abs());
    }
    println!("joystick: max |x diff| = {dx:e} m, |v diff| = {dv:e} m/s, |θ diff| = {dtheta:e} rad");
    assert!(dx < 1e-9 && dv < 1e-9, "jib {dx}, {dv}");
    assert!(dtheta < 1e-6, "swing {dtheta}");
    assert!(f.get_real("v").abs() < 1e-12, "v = {}", f.get_real("v"));
}

#[test]
fn the_state_of_a_long_plan_round_trips_within_the_size_bound() {
    // 20 m: about 7000 grid steps, 56 kB of amplitudes, more than a state without a live
    // command may have; the bound leaves room for MAX_REPLAN_STEPS of them
    let f = unit(14);
    assert_eq!(f.initialize(), fmi2OK);
    assert_eq!(f.set_real("x_target", 20.0), fmi2OK);
    assert_eq!(f.step(0.0, H), fmi2OK, "{}", f.last_error());
    let steps = ((f.get_real("t_arrival") - 0.0) / 0.01).round() as usize;
    assert!(steps > 6000, "{steps} steps");
    let bytes = f.serialize(f.get_state());
    assert!(
        bytes.len() > 8 * steps && bytes.len() <= crane::fmi::fmu_state::MAX_STATE_BYTES,
        "{} bytes",
        bytes.len()
    );
    for k in 1..500 {
        assert_eq!(f.step(k as f64 * H, H), fmi2OK);
    }
    let (x, theta) = (f.get_real("x"), f.get_real("theta"));
    let g = unit(14);
    assert_eq!(g.initialize(), fmi2OK);
    let state = g.deserialize(&bytes).expect("a state of this unit");
    assert_eq!(crane::fmi::abi::fmi2SetFMUstate(g.c, state), fmi2OK, "{}", g.last_error());
    for k in 1..500 {
        assert_eq!(g.step(k as f64 * H, H), fmi2OK);
    }
    assert_eq!((g.get_real("x"), g.get_real("theta")), (x, theta));
    assert_eq!(g.get_integer("replans"), 2);
}
