//! The paper's comparison commands (MODEL.md §8: smooth sine fit, ZVMM, TO ZV)
//! and the standard input shapers, checked against exact identities and the
//! MODEL.md's requirements: the sine fit reaches v_f within 1 % and leaves under
//! 1 % of TORB's residual; ZVMM and TO ZV zero every designed mode of the
//! linear model; the shapers' residual ratios follow |cos(πr/2)|^p and EI's
//! equals v_tol at the design frequency.

mod common;
use common::*;
use crane::command::{
    CommandKind, Decel, DesignError, DesignSpec, DetailedPlan, Impulses, Limits, Mode, MsicDesigner,
    PlanDetail, ShaperKind, bang_bang_rest_to_rest, fit_sines, multi_mode_shaper, plan, plan_detailed,
    shaped_torb, shaper, sine_rest_to_rest, to_zv, torb, zvmm,
};
use crane::model::{Modal, ModelKind, Params, Plant};
use crane::sim::{Drive, Simulation, Tolerances, linear_state_at, residual_amplitude};
use crane::study::{paper_case, paper_comparison};
use std::f64::consts::PI;

/// The MODEL.md §8 comparison case: h/W = 0.1, n = 5, no damping, a_max = 0.3, v_f = 1, d = 5.
fn paper_params() -> Params {
    Params { zeta: 0.0, a_max: 0.3, v_max: 1.0, distance: 5.0, ..params(0.025, 5) }
}

fn limits(p: &Params) -> Limits {
    Limits { distance: p.distance, v_max: p.v_max, a_max: p.a_max, decel: Decel::Negated }
}

/// |modal coordinate| of each upper-half-plane mode of the state `x`.
fn modal_amplitudes(modal: &Modal, x: &[f64]) -> Vec<f64> {
    modal.coordinates(x).iter().map(|z| z.norm()).collect()
}

/// The largest |ü| of a piecewise-constant command.
fn peak_accel(c: &crane::command::Command) -> f64 {
    c.segments().iter().map(|s| s.shape.accel(s.start).abs()).fold(0.0, f64::max)
}

/// The linear state at the end of `c` from rest, stepped exactly (ZOH).
fn end_state(lin: &Plant, c: &crane::command::Command) -> Vec<f64> {
    linear_state_at(lin, c, &vec![0.0; lin.state_len()], c.duration())
}

#[test]
fn sine_fit_to_30_mode_msic_reaches_v_f_and_leaves_under_1_percent_of_torb() {
    // MODEL.md §8: M = 6 sines fitted to the n = 30, Δτ = 0.03 s MSIC (63 steps), Table 1 at h/W = 0.1.
    let p = params(0.025, 30);
    let lin = plant(&p, ModelKind::Linear);
    let designer = MsicDesigner::new(&lin).unwrap();
    let stage = designer.design_feasible(0.03, &limits(&p)).expect("the n = 30 MSIC is feasible at 0.03 s");
    assert_eq!(stage.amplitudes.len(), 63, "m = 2n + 3");
    assert!(stage.amplitudes.iter().all(|a| a.abs() <= p.a_max));
    let fit = fit_sines(&stage, 6).unwrap();
    assert_eq!(fit.terms.len(), 6);
    assert_close("t_a", fit.accel_end, 63.0 * 0.03, 1e-12);
    // velocity at t_a within 1 % of v_f
    assert!((fit.final_velocity / p.v_max - 1.0).abs() < 0.01, "v(t_a) = {} m/s", fit.final_velocity);
    // the fit improves on its spectral start and explains most of the steps' signal
    let rms_steps = (stage.amplitudes.iter().map(|a| a * a).sum::<f64>() / 63.0).sqrt();
    assert!(fit.rms_step_misfit <= fit.initial_misfit);
    assert!(fit.rms_misfit.is_finite() && fit.rms_misfit < 0.2 * rms_steps, "misfit {}", fit.rms_misfit);
    // residual at t_a on the 30-mode linear plant, by the adaptive integrator (sine segments
    // have no ZOH map), against TORB's at its own t_a (exact ZOH)
    let omega = Modal::new(&lin).unwrap().natural_frequencies();
    let x0 = vec![0.0; lin.state_len()];
    for decel in [Decel::Negated, Decel::Mirrored] {
        let c = sine_rest_to_rest(&fit, decel, p.distance).unwrap();
        let (v_end, x_end) = c.kinematics(c.duration());
        assert_close("x(T)", x_end, p.distance, 1e-12);
        assert_close("v(T)", v_end, 0.0, 1e-12);
        if decel == Decel::Mirrored {
            continue;
        }
        let mut sim = Simulation::new(lin.clone(), Drive::Command(c), &x0, Tolerances::default()).unwrap();
        sim.advance_to(fit.accel_end).unwrap();
        let shaped = residual_amplitude(sim.state(), &omega, p.level);
        let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
        let unshaped = residual_amplitude(
            &linear_state_at(&lin, &reference, &x0, reference.accel_end()),
            &omega,
            p.level,
        );
        println!(
            "sine fit: {} L-BFGS iterations, RMS misfit {:.4} m/s² (per-step means {:.4}, spectral guess {:.4}), \
             v(t_a) error {:.2e}, residual at t_a {:.4} % of TORB's",
            fit.iterations,
            fit.rms_misfit,
            fit.rms_step_misfit,
            fit.initial_misfit,
            fit.final_velocity / p.v_max - 1.0,
            100.0 * shaped / unshaped
        );
        assert!(shaped < 0.01 * unshaped, "the sine stage leaves {shaped:e}, TORB {unshaped:e}");
    }
}

#[test]
fn zvmm_cancels_every_coupled_mode_on_the_linear_model() {
    let mut cases: Vec<Params> =
        [0.025, 0.05, 0.15, 0.20].iter().flat_map(|&h| [1, 3].map(|n| params(h, n))).collect();
    cases.push(paper_params());
    for p in cases {
        let lin = plant(&p, ModelKind::Linear);
        let modal = Modal::new(&lin).unwrap();
        let modes = Mode::coupled(&modal);
        let z = zvmm(&modes).unwrap();
        let s = &z.impulses;
        assert_eq!(s.len(), modes.len() + 1, "m = N + 1 impulses");
        assert!((s.sum() - 1.0).abs() < 1e-12 && s.min_amplitude() > 0.0);
        // no positive shaper is shorter than half the slowest period
        assert!(s.duration() >= PI / modes[0].damped() * (1.0 - 1e-12), "{}", s.duration());
        let shaped = shaped_torb(s, p.distance, p.v_max, p.a_max).unwrap();
        assert!(peak_accel(&shaped) <= p.a_max * (1.0 + 1e-12));
        let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
        assert_close("T", shaped.duration(), reference.duration() + s.duration(), 1e-12);
        let (v, x) = shaped.kinematics(shaped.duration());
        assert_close("x(T)", x, p.distance, 1e-12);
        assert_close("v(T)", v, 0.0, 1e-12);
        let left = modal_amplitudes(&modal, &end_state(&lin, &shaped));
        let unshaped = modal_amplitudes(&modal, &end_state(&lin, &reference));
        for (j, (l, u)) in left.iter().zip(&unshaped).enumerate() {
            assert!(l <= &(1e-6 * u), "h = {}, n = {}: mode {j} keeps {l:e} of {u:e}", p.level, p.n_modes);
        }
    }
}

#[test]
fn to_zv_leaves_no_residual_and_is_shorter_than_msic_on_the_paper_case() {
    let p = paper_params();
    let lin = plant(&p, ModelKind::Linear);
    let modal = Modal::new(&lin).unwrap();
    let design = to_zv(&Mode::coupled(&modal), &limits(&p)).unwrap();
    let stage = &design.stage;
    assert_eq!(stage.switches.len(), 2 * 6 + 1, "2N + 1 switch times for N = 6 coupled modes");
    assert!(stage.switches.windows(2).all(|w| w[1] > w[0]) && *stage.switches.last().unwrap() < stage.end);
    assert_close("v(t_a)", stage.final_velocity(), p.v_max, 1e-9);
    assert!(stage.peak_velocity() <= p.v_max * (1.0 + 1e-9), "never above v_f");
    let c = bang_bang_rest_to_rest(stage, Decel::Negated, p.distance).unwrap();
    assert_eq!(peak_accel(&c), p.a_max, "bang–bang: |ü| = a_max throughout the stages");
    let (v, x) = c.kinematics(c.duration());
    assert_close("x(T)", x, p.distance, 1e-12);
    assert_close("v(T)", v, 0.0, 1e-12);
    // the linear model at rest at t_a: residual under 1e-6 of TORB's at its own t_a
    let x0 = vec![0.0; lin.state_len()];
    let omega = modal.natural_frequencies();
    let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
    let unshaped =
        residual_amplitude(&linear_state_at(&lin, &reference, &x0, reference.accel_end()), &omega, p.level);
    let left = residual_amplitude(&linear_state_at(&lin, &c, &x0, stage.end), &omega, p.level);
    assert!(left <= 1e-6 * unshaped, "TO ZV leaves {left:e} at t_a, TORB {unshaped:e}");
    // shorter than the MSIC on the same case (MODEL.md §8, as the paper reports); the MSIC needs
    // the 1 ms grid there (no 0.01 s multiple is feasible)
    let designer = MsicDesigner::new(&lin).unwrap();
    let msic = designer.smallest_feasible(0.001, designer.scan_bound(&limits(&p)), &limits(&p)).unwrap();
    println!(
        "paper case: TO ZV t_a = {:.4} s (T = {:.4} s), MSIC t_a = {:.4} s (dtau = {} s, T = {:.4} s); \
         Newton: {} starts, {} converged, {} failed",
        stage.end,
        c.duration(),
        msic.duration(),
        msic.dtau,
        msic.duration() + p.distance / p.v_max,
        design.stats.starts,
        design.stats.converged,
        design.stats.failed
    );
    assert!(stage.end < msic.duration(), "TO ZV {} s vs MSIC {} s", stage.end, msic.duration());
}

#[test]
fn to_zv_newton_convergence_over_the_studied_cases() {
    // Table 1 and the paper's case at the four MODEL.md depths with n = 1, 3, 5: every design
    // succeeds, and the multi-start counts say how often Newton failed from a start.
    let mut report = Vec::new();
    let (mut starts, mut failed, mut designs_failed) = (0, 0, 0);
    for (label, base) in [("table 1", Params::default()), ("paper", paper_params())] {
        for h in [0.025, 0.05, 0.15, 0.20] {
            for n in [1, 3, 5] {
                let p = Params { level: h, n_modes: n, ..base.clone() };
                let lin = plant(&p, ModelKind::Linear);
                let modal = Modal::new(&lin).unwrap();
                match to_zv(&Mode::coupled(&modal), &limits(&p)) {
                    Ok(d) => {
                        starts += d.stats.starts;
                        failed += d.stats.failed;
                        let c = bang_bang_rest_to_rest(&d.stage, Decel::Negated, p.distance).unwrap();
                        let x = linear_state_at(&lin, &c, &vec![0.0; lin.state_len()], d.stage.end);
                        let z = modal_amplitudes(&modal, &x);
                        assert!(z.iter().all(|&a| a < 1e-9), "{label} h = {h} n = {n}: modes left {z:?}");
                        report.push(format!(
                            "{label} h/W = {:.1} n = {n}: t_a = {:.4} s, Newton failed from {} of {} starts ({})",
                            h / 0.25,
                            d.stage.end,
                            d.stats.failed,
                            d.stats.starts,
                            d.stats.first_failure.map(|e| e.to_string()).unwrap_or_default()
                        ));
                    }
                    Err(e) => {
                        designs_failed += 1;
                        report.push(format!("{label} h/W = {:.1} n = {n}: no design: {e}", h / 0.25));
                    }
                }
            }
        }
    }
    println!(
        "{}\nNewton failed from {failed} of {starts} starts; {designs_failed} of 24 designs failed",
        report.join("\n")
    );
    assert_eq!(designs_failed, 0, "{}", report.join("\n"));
}

#[test]
fn zv_zvd_zvdd_residual_ratios_are_cosine_powers() {
    // ζ = 0: V(r) = |cos(πr/2)|, cos²(πr/2), |cos³(πr/2)| at frequency ratio r = ω/ω_design.
    let design = Mode { omega: 3.0, zeta: 0.0 };
    for (kind, power) in [(ShaperKind::Zv, 1), (ShaperKind::Zvd, 2), (ShaperKind::Zvdd, 3)] {
        let s = shaper(kind, design, 0.05).unwrap();
        for k in 0..=300 {
            let r = k as f64 / 100.0;
            let v = s.vibration(Mode { omega: r * design.omega, zeta: 0.0 });
            let want = (PI * r / 2.0).cos().abs().powi(power);
            assert!((v - want).abs() < 1e-12, "{kind:?} at r = {r}: V = {v}, |cos^{power}| = {want}");
        }
    }
}

#[test]
fn ei_residual_at_the_design_frequency_equals_v_tol() {
    for v_tol in [0.01, 0.05, 0.1, 0.2] {
        for zeta in [0.0, 0.01, 0.05, 0.1] {
            let mode = Mode { omega: 4.0, zeta };
            let ei = shaper(ShaperKind::Ei, mode, v_tol).unwrap();
            assert!((ei.vibration(mode) - v_tol).abs() < 1e-12, "v_tol = {v_tol}, zeta = {zeta}");
            // the 2-hump EI cancels its design frequency for any damping
            let ei2 = shaper(ShaperKind::Ei2, mode, v_tol).unwrap();
            assert!(ei2.vibration(mode) < 1e-12);
        }
        // ζ = 0: EI's design frequency is a hump (local maximum), with zeros where
        // cos(πr) = −(1 − v_tol)/(1 + v_tol), i.e. r = 1 ± acos((1 − v)/(1 + v))/π
        let mode = Mode { omega: 4.0, zeta: 0.0 };
        let ei = shaper(ShaperKind::Ei, mode, v_tol).unwrap();
        let at = |r: f64| ei.vibration(Mode { omega: r * 4.0, zeta: 0.0 });
        assert!(at(0.999) < v_tol && at(1.001) < v_tol);
        let dr = ((1.0 - v_tol) / (1.0 + v_tol)).acos() / PI;
        assert!(at(1.0 - dr) < 1e-12 && at(1.0 + dr) < 1e-12, "zeros at r = 1 ± {dr}");
        // ζ = 0: the 2-hump EI has exactly two humps on 0.3 < r < 1.7, both reaching v_tol
        let ei2 = shaper(ShaperKind::Ei2, mode, v_tol).unwrap();
        let v2 = |r: f64| ei2.vibration(Mode { omega: r * 4.0, zeta: 0.0 });
        let grid: Vec<f64> = (0..=14_000).map(|k| 0.3 + 1e-4 * k as f64).collect();
        let humps: Vec<f64> =
            grid.windows(3).filter(|w| v2(w[1]) > v2(w[0]) && v2(w[1]) > v2(w[2])).map(|w| w[1]).collect();
        assert_eq!(humps.len(), 2, "2-hump EI humps at {humps:?}");
        for r in humps {
            let hump = golden_max(v2, r - 2e-4, r + 2e-4);
            assert!((hump - v_tol).abs() < 1e-9, "2-hump EI: hump near r = {r} is {hump}, v_tol = {v_tol}");
        }
    }
}

/// Maximum of a unimodal `f` on `[a, b]` by golden-section search.
fn golden_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) > f(d) { b = d } else { a = c }
    }
    f(0.5 * (a + b))
}

#[test]
fn mzv_and_every_shaper_cancel_their_design_mode_with_damping() {
    for zeta in [0.0, 0.01, 0.1] {
        let mode = Mode { omega: 6.0, zeta };
        for kind in [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Zvdd, ShaperKind::Mzv, ShaperKind::Ei2] {
            let s = shaper(kind, mode, 0.05).unwrap();
            assert!(s.vibration(mode) < 1e-12, "{kind:?} at zeta = {zeta}");
            assert!((s.sum() - 1.0).abs() < 1e-14 && s.min_amplitude() > 0.0);
        }
        // MZV: 3 impulses over 3/4 of the damped period (shorter than ZVD's full period)
        let mzv = shaper(ShaperKind::Mzv, mode, 0.05).unwrap();
        assert_eq!(mzv.len(), 3);
        assert_close("MZV length", mzv.duration(), 0.75 * mode.period(), 1e-12);
    }
}

#[test]
fn shaped_torb_residual_ratio_from_simulation_matches_the_vibration_formula() {
    // Linear plant, ζ = 0, n = 1: a ZV/ZVD/ZVDD shaper designed at ω_1/r leaves the swing
    // mode |cos(πr/2)|^p of TORB's vibration (each at its own end), here integrated by the
    // adaptive Dormand–Prince on the linear model and read in modal coordinates.
    let p = Params { zeta: 0.0, ..params(0.025, 1) };
    let lin = plant(&p, ModelKind::Linear);
    let modal = Modal::new(&lin).unwrap();
    let swing = Mode::coupled(&modal)[0];
    let x0 = vec![0.0; lin.state_len()];
    let run = |c: crane::command::Command| {
        let t = c.duration();
        let mut sim = Simulation::new(lin.clone(), Drive::Command(c), &x0, Tolerances::default()).unwrap();
        sim.advance_to(t).unwrap();
        modal_amplitudes(&modal, sim.state())[0]
    };
    let unshaped = run(torb(p.distance, p.v_max, p.a_max).unwrap());
    for (kind, power) in [(ShaperKind::Zv, 1), (ShaperKind::Zvd, 2), (ShaperKind::Zvdd, 3)] {
        for r in [0.8, 1.25] {
            let design = Mode { omega: swing.omega / r, zeta: 0.0 };
            let s = shaper(kind, design, 0.05).unwrap();
            let ratio = run(shaped_torb(&s, p.distance, p.v_max, p.a_max).unwrap()) / unshaped;
            let want = (PI * r / 2.0).cos().abs().powi(power);
            assert!(
                (ratio - want).abs() < 1e-6,
                "{kind:?}, r = {r}: simulated {ratio}, |cos^{power}| = {want}"
            );
            assert!((s.vibration(swing) - want).abs() < 1e-12);
        }
    }
}

#[test]
fn multi_mode_shapers_cancel_every_designed_mode_of_the_plant() {
    // Table 1, n = 3: each shaper convolved over the 4 coupled modes, applied to TORB, exact ZOH.
    let p = params(0.05, 3);
    let lin = plant(&p, ModelKind::Linear);
    let modal = Modal::new(&lin).unwrap();
    let modes = Mode::coupled(&modal);
    let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
    let unshaped = modal_amplitudes(&modal, &end_state(&lin, &reference));
    for kind in ShaperKind::ALL {
        let s = multi_mode_shaper(kind, &modes, 0.05).unwrap();
        let single: Vec<Impulses> = modes.iter().map(|&m| shaper(kind, m, 0.05).unwrap()).collect();
        assert_close("length", s.duration(), single.iter().map(Impulses::duration).sum(), 1e-12);
        let c = shaped_torb(&s, p.distance, p.v_max, p.a_max).unwrap();
        assert!(peak_accel(&c) <= p.a_max * (1.0 + 1e-12));
        let left = modal_amplitudes(&modal, &end_state(&lin, &c));
        for (j, (l, u)) in left.iter().zip(&unshaped).enumerate() {
            // the residual of the product is the product of the single-mode ratios
            let want: f64 = single.iter().map(|sh| sh.vibration(modes[j])).product();
            assert!((l / u - want).abs() < 1e-7, "{kind:?} mode {j}: {} vs {want}", l / u);
            let bound = if kind == ShaperKind::Ei { 0.05 } else { 1e-8 };
            assert!(l / u <= bound, "{kind:?} mode {j}: ratio {}", l / u);
        }
    }
}

#[test]
fn paper_case_reports_t_psi_and_residual_of_msic_zvmm_and_to_zv() {
    // MODEL.md §8's case; the library function returns the numbers this prints.
    let reports = paper_comparison().unwrap();
    let (p, _) = paper_case();
    println!(
        "{:<6} {:>8} {:>8} {:>9} {:>12} {:>12} {:>10}",
        "kind", "T [s]", "t_a [s]", "Psi [mm]", "residual", "linear", "% of TORB"
    );
    for r in &reports {
        println!(
            "{:<6} {:>8.4} {:>8.4} {:>9.4} {:>12.4e} {:>12.4e} {:>10.4}",
            r.kind.name(),
            r.duration,
            r.accel_end,
            r.psi_mm,
            r.residual,
            r.linear_residual,
            r.residual_percent
        );
    }
    let get = |k: CommandKind| reports.iter().find(|r| r.kind == k).unwrap();
    let (torb_r, msic, zvmm_r, tozv) =
        (get(CommandKind::Torb), get(CommandKind::Msic), get(CommandKind::Zvmm), get(CommandKind::ToZv));
    assert_close("TORB T", torb_r.duration, p.distance / p.v_max + p.v_max / p.a_max, 1e-12);
    // negated deceleration: T = t_a + d/v_f for the MSIC and TO ZV
    for r in [msic, tozv] {
        assert_close("T", r.duration, r.accel_end + p.distance / p.v_max, 1e-9);
    }
    let PlanDetail::Shaper { impulses, .. } = &zvmm_r.detail else { panic!("ZVMM plan detail") };
    assert_close("ZVMM T", zvmm_r.duration, torb_r.duration + impulses.duration(), 1e-12);
    assert!(tozv.duration < msic.duration, "TO ZV is shorter than the MSIC (the paper's finding)");
    for r in [msic, zvmm_r, tozv] {
        // every shaped command ends at rest on the linear model, and never exceeds a_max
        assert!(
            r.linear_residual <= 1e-6 * torb_r.linear_residual,
            "{}: {:e}",
            r.kind.name(),
            r.linear_residual
        );
        assert!(r.peak_accel <= p.a_max * (1.0 + 1e-12));
        assert!(
            r.residual_percent < 5.0,
            "{} leaves {} % of TORB's on the nonlinear plant",
            r.kind.name(),
            r.residual_percent
        );
        assert!(r.psi_mm > 0.0 && r.psi_mm.is_finite());
    }
}

#[test]
fn planner_builds_every_command_kind() {
    let p = params(0.025, 1);
    let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
    for kind in CommandKind::ALL {
        // the serde name is the kind's name and round-trips
        let json = serde_json::to_string(&kind).unwrap();
        assert_eq!(json, format!("\"{}\"", kind.name()));
        assert_eq!(serde_json::from_str::<CommandKind>(&json).unwrap(), kind);
        let spec = DesignSpec { command: kind, ..DesignSpec::default() };
        let DetailedPlan { plan, detail } =
            plan_detailed(&p, &spec, &[]).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
        assert_eq!(plan, crane::command::plan(&p, &spec, &[]).unwrap(), "plan is plan_detailed's plan");
        let c = &plan.command;
        let (v, x) = c.kinematics(c.duration());
        assert_close("x(T)", x, p.distance, 1e-9);
        assert_close("v(T)", v, 0.0, 1e-12);
        assert!(c.duration() >= reference.duration() - 1e-12, "{}: nothing beats TORB's T", kind.name());
        match (&detail, kind) {
            (PlanDetail::Steps, CommandKind::Torb | CommandKind::Msic) => {
                assert!(!plan.amplitudes.is_empty())
            }
            (PlanDetail::Sine(fit), CommandKind::Sine) => {
                assert_eq!(fit.terms.len(), 6);
                assert_eq!(plan.amplitudes.len(), 63, "the fitted n = 30 MSIC's steps");
                assert_eq!(plan.dtau, 0.03);
            }
            (PlanDetail::BangBang { design, modes }, CommandKind::ToZv) => {
                assert_eq!(modes.len(), 2, "n_design + 1 coupled modes");
                assert_eq!(design.stage.switches.len(), 5);
            }
            (PlanDetail::Shaper { impulses, modes }, _)
                if kind == CommandKind::Zvmm || kind.shaper().is_some() =>
            {
                assert_eq!(modes.len(), 2);
                assert!((impulses.sum() - 1.0).abs() < 1e-12);
                assert_close("T", c.duration(), reference.duration() + impulses.duration(), 1e-12);
            }
            (PlanDetail::Robust(r), CommandKind::Robust) => {
                // the fastest stage whose worst case over h(1 ± 0.3) is within 5 % of TORB's
                assert!(r.worst_percent <= 5.0, "{r:?}");
                assert_eq!(plan.dtau, 0.01, "the sampling grid");
                assert_close("T", c.duration(), c.accel_end() + p.distance / p.v_max, 1e-9);
            }
            (PlanDetail::Auto(a), CommandKind::Auto) => {
                // the fastest command within 5 % of TORB's over h(1 ± 0.3), designed as itself
                assert!(a.worst_percent <= 5.0 && a.chosen != CommandKind::Auto, "{a:?}");
                let own = DesignSpec { command: a.chosen, ..DesignSpec::default() };
                assert_eq!(plan, crane::command::plan(&p, &own, &[]).unwrap(), "{}", a.chosen.name());
            }
            (d, k) => panic!("{k:?} gave {d:?}"),
        }
    }
    // the defaults of the new settings, and reading them like a configuration file
    let d = DesignSpec::default();
    assert_eq!((d.sine_terms, d.sine_n, d.sine_dtau, d.v_tol, d.shaper_modes), (6, 30, 0.03, 0.05, 0));
    let spec: DesignSpec =
        serde_json::from_str(r#"{"command": "ei2", "v_tol": 0.1, "shaper_modes": 1}"#).unwrap();
    assert_eq!((spec.command, spec.v_tol, spec.shaper_modes), (CommandKind::Shaped(ShaperKind::Ei2), 0.1, 1));
    let one = plan_detailed(&params(0.05, 3), &spec, &[]).unwrap();
    let PlanDetail::Shaper { impulses, modes } = one.detail else { panic!() };
    assert_eq!((modes.len(), impulses.len()), (1, 4), "the 2-hump EI for the swing mode only");
}

#[test]
fn new_design_settings_are_checked_and_named() {
    let p = params(0.025, 1);
    for (spec, name) in [
        (
            DesignSpec { command: CommandKind::Shaped(ShaperKind::Ei), v_tol: 1.5, ..DesignSpec::default() },
            "v_tol = 1.5",
        ),
        (DesignSpec { command: CommandKind::Sine, sine_terms: 0, ..DesignSpec::default() }, "sine_terms = 0"),
        (DesignSpec { command: CommandKind::Sine, sine_n: 41, ..DesignSpec::default() }, "sine_n = 41"),
        (
            DesignSpec { command: CommandKind::Sine, sine_dtau: -0.03, ..DesignSpec::default() },
            "sine_dtau = -0.03",
        ),
        (
            DesignSpec {
                command: CommandKind::Shaped(ShaperKind::Zv),
                shaper_modes: 3,
                ..DesignSpec::default()
            },
            "shaper_modes = 3",
        ),
        (DesignSpec { command: CommandKind::Zvmm, replan: true, ..DesignSpec::default() }, "replan"),
    ] {
        let msg = plan(&p, &spec, &[0.0; 4]).unwrap_err().to_string();
        assert!(msg.contains(name), "{msg}");
    }
    // a sine fitted to an infeasible MSIC reports the MSIC's amplitude limit
    let spec = DesignSpec { command: CommandKind::Sine, sine_n: 5, sine_dtau: 0.01, ..DesignSpec::default() };
    let err = plan(&p, &spec, &[]).unwrap_err();
    assert!(matches!(err, DesignError::Amplitude { .. }), "{err}");
    // TO ZV with a distance too short for any bang–bang stage within [0, v_f] names d, why,
    // and the shortest move it can make
    let short = Params { distance: 0.12, ..p.clone() };
    let msg = plan(&short, &DesignSpec { command: CommandKind::ToZv, ..DesignSpec::default() }, &[])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("d = 0.12 m") && msg.contains("[0, v_f]") && msg.contains("shortest move"), "{msg}");
}
