//! Short moves and the speed limit: every command of the catalogue, for long
//! and short moves, ends at rest at x = d, keeps the jib velocity within
//! [0, v_max] and |ü| within a_max at every instant, and leaves the residual
//! its design promises on the linear model.

mod common;
use common::*;
use crane::command::{
    Command, CommandKind, DesignError, DesignSpec, DetailedPlan, PlanDetail, Shape, plan_detailed, torb,
};
use crane::model::{Modal, ModelKind, Params};
use crane::sim::{Drive, Simulation, Tolerances, linear_state_at, residual_amplitude};

const DISTANCES: [f64; 5] = [0.001, 0.05, 0.3, 0.6, 2.0];

fn design(kind: CommandKind, d: f64) -> Result<DetailedPlan, crane::command::DesignError> {
    let p = Params { distance: d, ..Params::default() };
    plan_detailed(&p, &DesignSpec { command: kind, ..DesignSpec::default() }, &[0.0; 4])
}

/// Lowest and highest velocity and largest |ü| of `c`: at every breakpoint (both sides) and
/// on a dense grid of 2000 points per segment.
fn extremes(c: &Command) -> (f64, f64, f64) {
    let mut ts = Vec::new();
    for s in c.segments() {
        for k in 0..=2000 {
            ts.push(s.start + (s.end - s.start) * k as f64 / 2000.0);
        }
    }
    ts.sort_by(f64::total_cmp);
    let (mut lo, mut hi, mut peak) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (a, v, _) in c.motions(&ts) {
        lo = lo.min(v);
        hi = hi.max(v);
        peak = peak.max(a.abs());
    }
    for s in c.segments() {
        // the shape's own value at both ends of its segment (motions sees the next one at `end`)
        peak = peak.max(s.shape.accel(s.start).abs()).max(s.shape.accel(s.end).abs());
    }
    (lo, hi, peak)
}

/// Residual (eq. 15) at the end of `c` on the linear model, and TORB's for the same move.
fn linear_residuals(p: &Params, c: &Command) -> (f64, f64) {
    let lin = plant(p, ModelKind::Linear);
    let omega = Modal::new(&lin).unwrap().natural_frequencies();
    let x0 = vec![0.0; lin.state_len()];
    let smooth = c.segments().iter().any(|s| matches!(s.shape, Shape::Sines(_)));
    let end = if smooth {
        let mut sim =
            Simulation::new(lin.clone(), Drive::Command(c.clone()), &x0, Tolerances::default()).unwrap();
        sim.advance_to(c.duration()).unwrap();
        sim.state().to_vec()
    } else {
        linear_state_at(&lin, c, &x0, c.duration())
    };
    let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
    let torb_end = linear_state_at(&lin, &reference, &x0, reference.duration());
    (residual_amplitude(&end, &omega, p.level), residual_amplitude(&torb_end, &omega, p.level))
}

/// The commands that must make every move; TO ZV may refuse one too short for its stages.
fn must_design(kind: CommandKind) -> bool {
    kind != CommandKind::ToZv
}

/// Every design of [`DISTANCES`] that succeeds, with the kind and `d`, designed once for all
/// the tests; a refusal must be TO ZV's, name the move and a shortest feasible distance above it.
fn designs() -> &'static [(CommandKind, f64, DetailedPlan)] {
    static DESIGNS: std::sync::OnceLock<Vec<(CommandKind, f64, DetailedPlan)>> = std::sync::OnceLock::new();
    DESIGNS.get_or_init(all_designs)
}

fn all_designs() -> Vec<(CommandKind, f64, DetailedPlan)> {
    let mut out = Vec::new();
    for kind in CommandKind::ALL {
        for d in DISTANCES {
            match design(kind, d) {
                Ok(dp) => out.push((kind, d, dp)),
                // a design whose work is above the bound (src/command/bounds.rs: robust's
                // program grows with t_a/dtau_grid) is refused before it starts, naming the
                // settings and what fits
                Err(DesignError::Work(w)) if kind == CommandKind::Robust && d >= 2.0 => {
                    assert_eq!(w.command, "robust");
                    assert!(!w.fix.is_empty() && w.bound.contains('s'), "{w:?}");
                }
                Err(e) => {
                    assert!(!must_design(kind), "{} at d = {d} m: {e}", kind.name());
                    match &e {
                        DesignError::ShortMove { command, d: got, d_min, .. } => {
                            assert_eq!(*command, kind.name());
                            assert_eq!(*got, d);
                            assert!(*d_min > d && d_min.is_finite(), "{e}");
                            // the move it names as feasible is
                            let ok = design(kind, 1.001 * d_min).unwrap_or_else(|e| panic!("{e}"));
                            assert!(ok.plan.command.duration() > 0.0);
                        }
                        e => panic!("{} at d = {d} m: not a short-move refusal: {e}", kind.name()),
                    }
                    assert!(e.to_string().contains("shortest move"), "{e}");
                }
            }
        }
    }
    out
}

#[test]
fn every_command_keeps_0_le_v_le_v_max_and_a_max_for_long_and_short_moves() {
    let p = Params::default();
    let mut long_tozv = 0;
    for &(kind, d, ref dp) in designs() {
        let c = &dp.plan.command;
        let (lo, hi, peak) = extremes(c);
        let what = format!("{} at d = {d} m", kind.name());
        assert!(lo >= -1e-12, "{what}: the jib runs backwards, v = {lo:e} m/s");
        assert!(hi <= p.v_max + 1e-12, "{what}: v = {hi} m/s above v_max = {} m/s", p.v_max);
        assert!(peak <= p.a_max * (1.0 + 1e-9), "{what}: |ü| = {peak} m/s² above a_max");
        if kind == CommandKind::ToZv && d >= 0.6 {
            long_tozv += 1;
        }
    }
    assert_eq!(long_tozv, 2, "TO ZV makes the long moves");
}

#[test]
fn every_command_ends_at_rest_at_d() {
    for &(kind, d, ref dp) in designs() {
        let c = &dp.plan.command;
        let (a, v, x) = c.motion(c.duration());
        let what = format!("{} at d = {d} m", kind.name());
        assert!((x - d).abs() < 1e-9, "{what}: x(T) = {x} m");
        assert!(v.abs() < 1e-12 && a == 0.0, "{what}: v(T) = {v} m/s, ü(T) = {a}");
    }
}

#[test]
fn torb_is_the_triangular_bang_bang_below_v_max_squared_over_a_max() {
    let p = Params::default();
    for d in DISTANCES {
        let c = design(CommandKind::Torb, d).unwrap().plan.command;
        let want = if d < p.v_max * p.v_max / p.a_max {
            2.0 * (d / p.a_max).sqrt()
        } else {
            d / p.v_max + p.v_max / p.a_max
        };
        assert_close(&format!("TORB's T at d = {d} m"), c.duration(), want, 1e-12);
    }
}

#[test]
fn each_command_leaves_the_residual_its_design_promises_on_the_linear_model() {
    for &(kind, d, ref dp) in designs() {
        let p = Params { distance: d, ..Params::default() };
        let c = &dp.plan.command;
        let (r, r_torb) = linear_residuals(&p, c);
        let percent = 100.0 * r / r_torb;
        let what = format!("{} at d = {d} m: {percent:e} % of TORB's", kind.name());
        match (&dp.detail, kind) {
            (_, CommandKind::Torb) => assert_close(&what, percent, 100.0, 1e-9),
            // the stage cancels every mode of the linear model exactly, whatever v_f
            (PlanDetail::Steps, CommandKind::Msic) => assert!(percent < 1e-8, "{what}"),
            (PlanDetail::BangBang { .. }, _) => assert!(percent < 1e-8, "{what}"),
            // MODEL.md §8: well under 1 % of TORB's
            (PlanDetail::Sine(_), _) => assert!(percent < 1.0, "{what}"),
            // exact nominal rest; the worst case over the sampled depths is within robust_tol
            (PlanDetail::Robust(rd), _) => {
                assert!(percent < 1e-8, "{what}");
                let tol = 100.0 * DesignSpec::default().robust_tol;
                assert!(rd.worst_percent <= tol * (1.0 + 1e-6), "{what}: worst {}", rd.worst_percent);
                for s in &rd.samples {
                    let ps = Params { level: s.level, cable: s.cable, ..p.clone() };
                    let (rs, rs_torb) = linear_residuals(&ps, c);
                    let got = 100.0 * rs / rs_torb;
                    assert!(got <= tol * (1.0 + 1e-6), "{what}: h = {} m leaves {got} %", s.level);
                    assert!((got - s.percent).abs() < 1e-6 * tol, "{what}: the design says {} %", s.percent);
                }
            }
            // a shaper multiplies each mode's state left by TORB by its modal factor, whose
            // modulus is V(ω, ζ): 0 for the zero-vibration shapers, v_tol on EI's own mode
            (PlanDetail::Shaper { impulses, modes }, _) => {
                let lin = plant(&p, ModelKind::Linear);
                let modal = Modal::new(&lin).unwrap();
                let x0 = vec![0.0; lin.state_len()];
                let reference = torb(d, p.v_max, p.a_max).unwrap();
                let z_torb = modal.coordinates(&linear_state_at(&lin, &reference, &x0, reference.duration()));
                let z = modal.coordinates(&linear_state_at(&lin, c, &x0, c.duration()));
                assert_eq!(modes.len(), z.len());
                for (j, mode) in modes.iter().enumerate() {
                    let want = impulses.vibration(*mode) * z_torb[j].norm();
                    assert!(
                        (z[j].norm() - want).abs() <= 1e-9 * z_torb[j].norm(),
                        "{what}: mode {j} keeps {:e}, V |z_TORB| = {want:e}",
                        z[j].norm()
                    );
                }
            }
            // the fastest command whose worst case over h(1 ± 0.3) is within robust_tol:
            // re-measured on each sampled depth by stepping the linear model
            (PlanDetail::Auto(a), CommandKind::Auto) => {
                let tol = 100.0 * DesignSpec::default().robust_tol;
                assert!(a.worst_percent <= tol, "{what}: worst {}", a.worst_percent);
                let mut worst: f64 = 0.0;
                for k in 0..7 {
                    let h = p.level * (1.0 - 0.3 + 0.6 * k as f64 / 6.0);
                    let (rs, rs_torb) = linear_residuals(&Params { level: h, ..p.clone() }, c);
                    worst = worst.max(100.0 * rs / rs_torb);
                }
                assert!(
                    (worst - a.worst_percent).abs() <= 1e-6 * tol,
                    "{what}: {worst} vs {}",
                    a.worst_percent
                );
            }
            (detail, kind) => panic!("{}: unexpected design detail {detail:?}", kind.name()),
        }
    }
}

#[test]
fn t_is_nondecreasing_in_d() {
    // 1 mm .. 2 m, log-spaced, and the boundaries of TORB's triangle (0.1 m) and of the
    // MSIC's full-speed stages (v_max 5 × 0.24 s = 0.36 m)
    let mut ds: Vec<f64> = (0..10).map(|k| 1e-3 * 2000f64.powf(k as f64 / 9.0)).collect();
    ds.extend([0.0999, 0.1, 0.1001, 0.3599, 0.36, 0.3601]);
    ds.sort_by(f64::total_cmp);
    for kind in CommandKind::ALL {
        let mut ts: Vec<(f64, f64)> = Vec::new();
        for &d in &ds {
            match design(kind, d) {
                Ok(dp) => ts.push((d, dp.plan.command.duration())),
                // robust's longer stages are above its work bound (src/command/bounds.rs)
                Err(DesignError::Work(_)) if kind == CommandKind::Robust => {}
                Err(e) => assert!(!must_design(kind), "{} designs every move: d = {d} m: {e}", kind.name()),
            }
        }
        for w in ts.windows(2) {
            assert!(
                w[1].1 >= w[0].1 - 1e-9,
                "{}: T = {} s at d = {} m but {} s at d = {} m",
                kind.name(),
                w[0].1,
                w[0].0,
                w[1].1,
                w[1].0
            );
        }
    }
}

#[test]
fn a_short_msic_cruises_slower_with_the_same_stage_shape() {
    // At d = 0.3 m the full-speed stages (0.36 m at dtau = 0.24 s) do not fit: v_f < v_max,
    // and either the stages cover d exactly (no cruise) or an amplitude is at a_max.
    let p = Params { distance: 0.3, ..Params::default() };
    let dp = design(CommandKind::Msic, 0.3).unwrap();
    let c = &dp.plan.command;
    let v_f = dp.plan.cruise_velocity();
    assert!(v_f < p.v_max && v_f > 0.0, "v_f = {v_f}");
    assert_close("T = t_a + d/v_f", c.duration(), c.accel_end() + p.distance / v_f, 1e-12);
    let peak = dp.plan.amplitudes.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let no_cruise = (c.duration() - 2.0 * c.accel_end()).abs() < 1e-9;
    assert!(
        no_cruise || (peak - p.a_max).abs() < 1e-9,
        "cruise {} s, peak {peak}",
        c.duration() - 2.0 * c.accel_end()
    );
    // the same dtau given explicitly: the same command
    let given =
        plan_detailed(&p, &DesignSpec { dtau: dp.plan.dtau, ..DesignSpec::default() }, &[0.0; 4]).unwrap();
    if no_cruise {
        assert_eq!(given.plan.command.duration(), c.duration());
    }
    // a given step too long for d at v_max: 5 × 0.5 s cover v_f t_a = d at v_f = 0.24 m/s
    let long =
        plan_detailed(&Params::default(), &DesignSpec { dtau: 0.5, ..DesignSpec::default() }, &[0.0; 4])
            .unwrap()
            .plan
            .command;
    assert_close("v_f", long.kinematics(2.5).0, 0.24, 1e-12);
    assert_close("T", long.duration(), 5.0, 1e-12);
}

#[test]
fn an_explicit_robust_t_a_target_is_honoured_on_a_short_move() {
    let p = Params { distance: 0.1, ..Params::default() };
    let spec = DesignSpec { command: CommandKind::Robust, t_a_target: 1.5, ..DesignSpec::default() };
    let c = plan_detailed(&p, &spec, &[0.0; 4]).unwrap().plan.command;
    assert_close("t_a", c.accel_end(), 1.5, 1e-9);
    assert_close("v_f = d/t_a", c.kinematics(1.5).0, 0.1 / 1.5, 1e-9);
    // shorter than TORB's stage sqrt(d/a_max) = 0.333 s: no stage reaches even the lower v_f
    let spec = DesignSpec { t_a_target: 0.2, ..spec };
    let err = plan_detailed(&p, &spec, &[0.0; 4]).unwrap_err().to_string();
    assert!(err.contains("t_a_target = 0.2 s is too short") && err.contains("0.34 s"), "{err}");
}

#[test]
fn the_command_line_designs_short_moves() {
    for args in [&["--d", "0.3"][..], &["--d", "0.001"], &["--d", "0.1", "--command", "robust"]] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_crane"))
            .arg("design")
            .args(args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "crane design {args:?}: {stderr}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("T ") && !stderr.contains("t_a_target"), "{stdout}\n{stderr}");
    }
}
