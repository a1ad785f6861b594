//! The re-plan to a target from any state, checked on the linear model by exact
//! continuous-time stepping (a matrix exponential per segment, independent of the
//! planner's grid recursion) and the jib's closed-form kinematics: rest at the target
//! (the position to 1e-6 m, the velocity to 1e-9 m/s, the eq. 15 residual a millionth of
//! TORB's over Table 1's move), the drive's limits at every grid point, and the
//! length minimal (one step less is infeasible).

use crane::command::{
    DesignSpec, ReplanError, ReplanSpec, RobustReplan, StartState, TargetTracker, feasible, linear_state_at,
    plan, replan, replan_with, torb,
};
use crane::model::{Equivalent, Modal, ModelKind, Params, Plant, residual_amplitude};

fn plain(grid: f64) -> ReplanSpec {
    ReplanSpec::on_grid(grid)
}

fn linear(p: &Params) -> Plant {
    Plant::new(Equivalent::new(p), ModelKind::Linear)
}

/// The state of the linear model at `t` under the designed MSIC of `p` (from rest at 0).
fn mid_msic(p: &Params, t: f64) -> StartState {
    let msic = plan(p, &DesignSpec::default(), &[]).unwrap().command;
    assert!(t > 0.0 && t < msic.duration());
    let plant = linear(p);
    let modes = linear_state_at(&plant, &msic, &vec![0.0; plant.state_len()], t);
    let (v, x) = msic.kinematics(t);
    StartState { time: t, x, v, modes }
}

/// eq. (15) residual of TORB's move over Table 1's `d` from rest, on the linear model: the
/// one reference scale of a residual, for moves of any length.
fn torb_residual(p: &Params) -> f64 {
    let plant = linear(p);
    let omega = Modal::new(&plant).unwrap().natural_frequencies();
    let c = torb(p.distance, p.v_max, p.a_max).unwrap();
    let end = linear_state_at(&plant, &c, &vec![0.0; plant.state_len()], c.duration());
    residual_amplitude(&end, &omega, p.level)
}

/// Re-plans, then checks rest at the target, the limits and minimality; returns N.
fn check_replan(p: &Params, start: &StartState, target: f64) -> usize {
    let grid = 0.01;
    let r = replan(p, grid, start, target).unwrap();
    let plant = linear(p);
    let omega = Modal::new(&plant).unwrap().natural_frequencies();
    // the limits at every grid point (velocity is linear between them)
    let mut v = start.v;
    for &a in &r.amplitudes {
        assert!(a.abs() <= p.a_max, "|a| = {a} above a_max = {}", p.a_max);
        v += grid * a;
        assert!(v.abs() <= p.v_max * (1.0 + 1e-12), "|v| = {v} above v_max = {}", p.v_max);
    }
    for k in 1..=r.steps {
        let (_, v, _) = r.kinematics(start.time + k as f64 * grid);
        assert!(v.abs() <= p.v_max * (1.0 + 1e-12), "|v({k})| = {v}");
    }
    // rest at the target, and still there a second later
    for extra in [0.0, 1.0] {
        let t_end = r.steps as f64 * grid + extra;
        let end = linear_state_at(&plant, &r.command, &start.modes, t_end);
        let (_, v, x) = r.kinematics(start.time + t_end);
        assert!((x - target).abs() < 1e-6, "x = {x}, target {target}");
        assert!(v.abs() < 1e-9, "v = {v}");
        let residual = residual_amplitude(&end, &omega, p.level);
        let reference = torb_residual(p);
        assert!(residual < 1e-6 * reference, "residual {residual:e}, TORB's {reference:e}");
    }
    assert!((r.arrival() - (start.time + r.steps as f64 * grid)).abs() < 1e-12);
    // minimal: one step less cannot do it
    if r.steps > 0 {
        assert!(
            !feasible(p, &plain(grid), start, target, r.steps - 1).unwrap(),
            "N − 1 = {} is feasible",
            r.steps - 1
        );
        assert!(feasible(p, &plain(grid), start, target, r.steps).unwrap());
    }
    r.steps
}

#[test]
fn a_1_mm_move_from_rest_ends_at_rest() {
    let p = Params::default();
    let n = check_replan(&p, &StartState::at_rest(0.0, 0.0, p.n_modes), 1e-3);
    // a 1 mm move with a_max = 0.9 m/s² alone takes 2 sqrt(d/a_max) = 0.067 s; the swing
    // and slosh cancellation makes it longer
    assert!(n as f64 * 0.01 >= 2.0 * (1e-3 / p.a_max).sqrt(), "N = {n}");
}

#[test]
fn a_0_6_m_move_from_rest_is_no_faster_than_torb() {
    let p = Params::default();
    let n = check_replan(&p, &StartState::at_rest(0.0, 0.0, p.n_modes), 0.6);
    // TORB is the time-optimal rigid-body move: d/v_max + v_max/a_max
    let t_torb = 0.6 / p.v_max + p.v_max / p.a_max;
    assert!(n as f64 * 0.01 >= t_torb - 1e-9, "N = {n}, TORB {t_torb} s");
}

#[test]
fn a_new_target_in_mid_move_of_the_msic_ends_at_rest() {
    let p = Params::default();
    check_replan(&p, &mid_msic(&p, 1.0), 1.0);
}

#[test]
fn a_reversal_in_mid_move_ends_at_rest() {
    let p = Params::default();
    let start = mid_msic(&p, 1.0);
    assert!(start.v > 0.1, "the jib is moving forward: v = {}", start.v);
    check_replan(&p, &start, -0.2);
}

#[test]
fn a_target_at_the_current_position_at_rest_stays() {
    let p = Params::default();
    let start = StartState::at_rest(3.0, 0.4, p.n_modes);
    let r = replan(&p, 0.01, &start, 0.4).unwrap();
    assert_eq!(r.steps, 0);
    assert!(r.amplitudes.is_empty());
    assert_eq!(r.kinematics(5.0), (0.0, 0.0, 0.4));
    assert_eq!(r.arrival(), 3.0);
}

#[test]
fn already_there_means_the_same_for_the_plan_and_the_feasibility_test() {
    // a target within rounding of the position (below 1e-12 of it) is where the jib already is
    let p = Params::default();
    let start = StartState::at_rest(0.0, 1.0, p.n_modes);
    for target in [1.0, 1.0 + 1e-13, 1.0 - 4e-13] {
        assert!(start.rests_at(target), "{target}");
        let r = replan(&p, 0.01, &start, target).unwrap();
        assert_eq!(r.steps, 0, "{target}: no plan needs a step");
        assert!(feasible(&p, &plain(0.01), &start, target, 0).unwrap(), "{target}: zero steps do");
    }
    // a millimetre is a move, for both
    assert!(!start.rests_at(1.001));
    assert!(!feasible(&p, &plain(0.01), &start, 1.001, 0).unwrap());
}

#[test]
fn three_modes_mid_move_new_target_ends_at_rest() {
    let p = Params { n_modes: 3, level: 0.1, ..Params::default() };
    check_replan(&p, &mid_msic(&p, 0.8), 0.9);
}

#[test]
fn the_same_position_while_swinging_is_a_move_not_a_stay() {
    // at the target but not at rest: the plan must cancel the swing and slosh
    let p = Params::default();
    let mut start = mid_msic(&p, 1.0);
    start.v = 0.0;
    let target = start.x;
    assert!(check_replan(&p, &start, target) > 0);
}

#[test]
fn bad_inputs_are_named() {
    let p = Params::default();
    let rest = StartState::at_rest(0.0, 0.0, p.n_modes);
    let err = replan(&p, 0.01, &rest, f64::NAN).unwrap_err().to_string();
    assert!(err.contains("x_target"), "{err}");
    let err = replan(&p, 0.0, &rest, 0.1).unwrap_err().to_string();
    assert!(err.contains("dtau_grid"), "{err}");
    let short = StartState { modes: vec![0.0; 3], ..rest.clone() };
    let err = replan(&p, 0.01, &short, 0.1).unwrap_err().to_string();
    assert!(err.contains("mode state length") && err.contains('4'), "{err}");
    let fast = StartState { v: 2.0 * p.v_max, ..rest.clone() };
    assert!(matches!(replan(&p, 0.01, &fast, 0.1), Err(ReplanError::Velocity { .. })));
    // a move whose bound exceeds the step limit is refused before any program is solved
    let err = replan(&p, 0.001, &rest, 100.0).unwrap_err();
    assert!(matches!(err, ReplanError::Steps { .. }), "{err}");
    assert!(err.to_string().contains("dtau_grid"), "{err}");
}

/// The linear model's state at absolute time `t` under the plan `r`.
fn state_under(p: &Params, r: &crane::command::Replan, t: f64) -> StartState {
    let plant = linear(p);
    let modes = linear_state_at(&plant, &r.command, &r.start.modes, t - r.start.time);
    let (_, v, x) = r.kinematics(t);
    StartState { time: t, x, v, modes }
}

#[test]
fn fifty_random_targets_at_random_times_each_end_at_rest() {
    // each target replaces the plan in force at a random time, in mid-move or after
    // arrival; every plan, followed to its end, leaves the model at rest at its target
    let p = Params::default();
    let mut rng = fastrand::Rng::with_seed(17);
    let mut tracker = TargetTracker::new(&p, &plain(0.01), 0.0, 0.0).unwrap();
    let mut mid_moves = 0;
    for _ in 0..50 {
        let plan = tracker.plan().clone();
        let t = plan.start.time + rng.f64() * (plan.arrival() - plan.start.time + 0.3);
        if tracker.moving(t) {
            mid_moves += 1;
        }
        let start = state_under(&p, &plan, t);
        let target = -0.5 + 2.0 * rng.f64();
        check_replan(&p, &start, target);
        tracker.retarget(&start, target).unwrap();
        assert_eq!(tracker.x_target_used(), target);
        assert!(tracker.arrival() >= t);
    }
    assert_eq!(tracker.replans(), 50);
    assert!(mid_moves >= 25, "only {mid_moves} of 50 changes came in mid-move");
}

#[test]
fn an_infeasible_target_keeps_the_plan_in_force() {
    let p = Params::default();
    let mut tracker = TargetTracker::new(&p, &plain(0.01), 0.0, 0.0).unwrap();
    tracker.retarget(&StartState::at_rest(0.0, 0.0, p.n_modes), 0.6).unwrap();
    let before = tracker.plan().clone();
    let start = state_under(&p, &before, 0.5);
    let err = tracker.retarget(&start, f64::INFINITY).unwrap_err();
    assert!(err.to_string().contains("x_target"), "{err}");
    assert_eq!(tracker.plan(), &before);
    assert_eq!(tracker.x_target_used(), 0.6);
    assert_eq!(tracker.replans(), 1);
    // the plan's acceleration is what the jib does: its integral is the plan's velocity
    let (_, v, _) = before.kinematics(0.5);
    let integral: f64 = (0..5000).map(|k| tracker.accel((k as f64 + 0.5) * 1e-4) * 1e-4).sum();
    assert!((integral - v).abs() < 1e-3 * p.a_max, "∫ü = {integral}, v = {v}");
}

/// The residual (eq. 15) the plan `r` leaves on the linear plant of depth `h` at its arrival,
/// and `tol` times TORB's there.
fn residual_and_bound(p: &Params, r: &crane::command::Replan, h: f64, tol: f64) -> (f64, f64) {
    let q = Params { level: h, ..p.clone() };
    let plant = linear(&q);
    let omega = Modal::new(&plant).unwrap().natural_frequencies();
    let end = linear_state_at(&plant, &r.command, &r.start.modes, r.steps as f64 * r.grid);
    (residual_amplitude(&end, &omega, h), tol * torb_residual(&q))
}

#[test]
fn a_robust_replan_bounds_the_residual_over_the_sampled_depths() {
    let p = Params::default();
    let robust = ReplanSpec {
        robust: Some(RobustReplan { eps_h: 0.3, eps_a: 0.0, samples: 5, tol: 0.05 }),
        ..ReplanSpec::on_grid(0.01)
    };
    for (start, target) in [(StartState::at_rest(0.0, 0.0, p.n_modes), 0.6), (mid_msic(&p, 1.0), 1.0)] {
        let nominal = replan(&p, 0.01, &start, target).unwrap();
        let r = replan_with(&p, &robust, &start, target).unwrap();
        assert!(r.steps >= nominal.steps, "robust N = {} < nominal N = {}", r.steps, nominal.steps);
        assert!(!feasible(&p, &robust, &start, target, r.steps - 1).unwrap());
        // exact rest of the design model, as without robustness
        let plant = linear(&p);
        let end = linear_state_at(&plant, &r.command, &start.modes, r.steps as f64 * r.grid);
        let (_, v, x) = r.kinematics(r.arrival());
        assert!((x - target).abs() < 1e-6 && v.abs() < 1e-9, "x = {x}, v = {v}");
        let omega = Modal::new(&plant).unwrap().natural_frequencies();
        assert!(residual_amplitude(&end, &omega, p.level) < 1e-6 * torb_residual(&p));
        // within 5 % of TORB's at every sampled depth, h (1 ± 0.3) in 5 samples
        for k in 0..5 {
            let h = p.level * (0.7 + 0.15 * k as f64);
            let (res, bound) = residual_and_bound(&p, &r, h, 0.05);
            assert!(res <= bound * (1.0 + 1e-3), "h = {h}: residual {res:e}, bound {bound:e}");
        }
        // and the bound is what made the difference: the nominal plan breaks it at 0.7 h
        let (res, bound) = residual_and_bound(&p, &nominal, 0.7 * p.level, 0.05);
        assert!(res > bound, "the nominal plan is already robust: {res:e} <= {bound:e}");
    }
}

#[test]
fn a_start_just_above_v_max_is_brought_within_it() {
    // up to one grid step of a_max above v_max is allowed (the next grid point can be within)
    let p = Params::default();
    let start = StartState { v: p.v_max + 0.5 * p.a_max * 0.01, ..StartState::at_rest(0.0, 0.0, p.n_modes) };
    check_replan(&p, &start, 0.8);
}

#[test]
fn a_correction_on_the_plan_keeps_its_arrival_from_two_or_three_programs() {
    // the tail of a shortest plan is a shortest plan from any of its states (a shorter one
    // would shorten the whole), so a correction from the model's state on the plan arrives
    // when the plan does (one step later at most, the limits' margin), and the search from
    // the steps left decides it in two or three programs (that length, and one less or more)
    let p = Params::default();
    let spec = ReplanSpec { correction: 0.5, ..plain(0.01) };
    let mut tracker = TargetTracker::new(&p, &spec, 0.0, 0.0).unwrap();
    let first = tracker.retarget(&StartState::at_rest(0.0, 0.0, p.n_modes), 1.0).unwrap().clone();
    assert_eq!(tracker.next_correction(), 0.5);
    // not due before its time
    assert!(tracker.correct(&state_under(&p, &first, 0.4)).is_none());
    let start = state_under(&p, &first, 0.5);
    let corrected = tracker.correct(&start).unwrap().unwrap().clone();
    let late = corrected.arrival() - first.arrival();
    assert!((-1e-9..0.01 + 1e-9).contains(&late), "the correction arrives {late} s after the plan");
    assert!(corrected.solves <= 3, "{} programs for the correction", corrected.solves);
    assert_eq!(tracker.replans(), 1);
    assert_eq!(tracker.corrections(), 1);
    assert_eq!(tracker.next_correction(), 1.0);
    // and it is a shortest plan: the same length as a search from below finds
    let searched = replan_with(&p, &spec, &start, 1.0).unwrap();
    assert_eq!(corrected.steps, searched.steps);
    check_replan(&p, &start, 1.0);
}

/// The largest nominal |δ| = |Σ q_i| of the linear model under `r` at its grid instants, by
/// exact continuous-time stepping from its start state.
fn peak_wave(p: &Params, r: &crane::command::Replan) -> f64 {
    let plant = linear(p);
    (1..=r.steps)
        .map(|k| {
            let s = linear_state_at(&plant, &r.command, &r.start.modes, k as f64 * r.grid);
            plant.wave_height(&s).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn spill_max_bounds_the_wave_at_every_grid_instant_of_a_re_plan() {
    let p = Params::default();
    let start = StartState::at_rest(0.0, 0.0, p.n_modes);
    let free = replan(&p, 0.01, &start, 1.2).unwrap();
    let unlimited = peak_wave(&p, &free);
    let spill_max = 0.6 * unlimited;
    let spec = ReplanSpec { spill_max, ..plain(0.01) };
    let r = replan_with(&p, &spec, &start, 1.2).unwrap();
    let peak = peak_wave(&p, &r);
    assert!(peak <= spill_max * (1.0 + 1e-6), "|δ| peaks at {peak} m, limit {spill_max} m");
    assert!(r.steps > free.steps, "a lower wave takes longer: {} vs {} steps", r.steps, free.steps);
    // and the plan still brings the model to rest at the target
    let end = state_under(&p, &r, r.arrival());
    assert!((end.x - 1.2).abs() < 1e-6 && end.v.abs() < 1e-9, "x {} v {}", end.x, end.v);
    let omega = Modal::new(&linear(&p)).unwrap().natural_frequencies();
    assert!(residual_amplitude(&end.modes, &omega, p.level) < 1e-6 * torb_residual(&p));
    // a limit no plan can keep is named; a negative one is refused before any work
    let tight = ReplanSpec { spill_max: 1e-9, ..plain(0.01) };
    let e = replan_with(&p, &tight, &StartState::at_rest(0.0, 0.0, p.n_modes), 0.05).unwrap_err();
    assert!(matches!(e, ReplanError::NoPlan { .. }) && e.to_string().contains("spill_max"), "{e}");
    let e = replan_with(&p, &ReplanSpec { spill_max: -1.0, ..plain(0.01) }, &start, 1.2).unwrap_err();
    assert!(e.to_string().contains("spill_max"), "{e}");
}
