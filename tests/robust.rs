//! The robust, spill-limited command (a cone program over sampled plants)
//! against the figures of the independent prototype it must meet or beat:
//! Table 1, n = 1, h_m = 25 mm, linear model, residual at T in percent of
//! TORB's (MODEL.md §6). Bands at least as wide, worst cases at most as high; the
//! nominal rest exact; the spill limit held on the nonlinear plant.

mod common;
use common::*;
use crane::command::{CommandKind, DesignError, DesignSpec, PlanDetail, RobustError, plan, plan_detailed};
use crane::model::{ModelKind, Params};
use crane::sim::{Drive, Simulation, Tolerances, linear_state_at};
use crane::study::{Progress, Testbed, Varied, sensitivity};

fn robust_spec(eps_h: f64, eps_a: f64, t_a: f64) -> DesignSpec {
    DesignSpec {
        command: CommandKind::Robust,
        robust_h: eps_h,
        robust_a: eps_a,
        t_a_target: t_a,
        ..DesignSpec::default()
    }
}

fn msic(dtau: f64) -> DesignSpec {
    DesignSpec { dtau, ..DesignSpec::default() }
}

/// Residual at T in percent of TORB's on the linear plant `pa`.
fn percent_on(pa: &Params, spec_plan: &crane::command::Plan) -> f64 {
    let bed = Testbed::new(pa, ModelKind::Linear, "actual").unwrap();
    let torb = plan(pa, &DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() }, &[]).unwrap();
    100.0 * bed.run(&spec_plan.command, &[]).unwrap().residual / bed.run(&torb.command, &[]).unwrap().residual
}

/// The 5 % band over h_a/h_m in 0.7..1.3 (step 0.01) of each spec, designed at Table 1.
fn bands(specs: &[DesignSpec]) -> Vec<(f64, f64, f64)> {
    let ratios: Vec<f64> = (0..=60).map(|k| 0.7 + 0.01 * k as f64).collect();
    let cases: Vec<(String, DesignSpec)> = specs.iter().map(|s| (format!("{s:?}"), s.clone())).collect();
    sensitivity(&Params::default(), Varied::Level, &ratios, &cases, ModelKind::Linear, Progress::Hidden)
        .unwrap()
        .iter()
        .map(|c| {
            let worst = c.points.iter().fold(0.0f64, |m, p| m.max(p.percent));
            let b = c.band.expect("a band around the modelled depth");
            (b.lo, b.hi, worst)
        })
        .collect()
}

#[test]
fn at_t_a_1_95_the_robust_band_covers_0_7_to_1_3() {
    // prototype: the MSIC stays under 5 % only for h_a/h_m >= 0.88; the robust design over
    // the whole range 0.7–1.3 with a worst case of 2.8 %
    let b = bands(&[msic(0.39), robust_spec(0.3, 0.0, 1.95)]);
    let (msic_band, robust_band) = (b[0], b[1]);
    assert!(msic_band.0 > 0.75, "the MSIC alone is not robust: {msic_band:?}");
    assert!(robust_band.0 <= 0.7 + 1e-9 && robust_band.1 >= 1.3 - 1e-9, "{robust_band:?}");
    assert!(robust_band.2 <= 2.8, "worst case {} % over 0.7–1.3", robust_band.2);
}

#[test]
fn at_t_a_1_5_the_band_grows_to_at_least_0_84_to_1_12() {
    // prototype: from 0.98–1.02 (MSIC) to 0.84–1.12 (robust, ε_h = 0.15)
    let b = bands(&[msic(0.30), robust_spec(0.15, 0.0, 1.5)]);
    assert!(b[0].0 > 0.9 && b[0].1 < 1.1, "MSIC {:?}", b[0]);
    assert!(b[1].0 <= 0.84 && b[1].1 >= 1.12, "robust {:?}", b[1]);
}

#[test]
fn sampling_depth_and_cable_together_keeps_both_ranges_under_5_percent() {
    // prototype: under 5 % for h_a/h_m in 0.7–1.24 and a_a/a_m in 0.7–1.3 (both ±30 %)
    let p = Params::default();
    let design = plan(&p, &robust_spec(0.3, 0.3, 1.95), &[]).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..=27 {
        for j in 0..=30 {
            let (rh, ra) = (0.7 + 0.02 * i as f64, 0.7 + 0.02 * j as f64);
            let pa = Params { level: rh * p.level, cable: ra * p.cable, ..p.clone() };
            worst = worst.max(percent_on(&pa, &design));
        }
    }
    assert!(worst < 5.0, "worst {worst} % over h 0.7–1.24 × a 0.7–1.3");
}

#[test]
fn nominal_rest_to_rest_is_exact_on_the_linear_model() {
    for (n, decel) in [
        (1, crane::command::Decel::Negated),
        (3, crane::command::Decel::Negated),
        (1, crane::command::Decel::Mirrored),
    ] {
        let p = params(0.025, n);
        let spec = DesignSpec { decel, ..robust_spec(0.3, 0.0, 1.95) };
        let pl = plan(&p, &spec, &[]).unwrap();
        let lin = plant(&p, ModelKind::Linear);
        let x0 = vec![0.0; lin.state_len()];
        let t_a = pl.command.accel_end();
        let rest_at =
            |t: f64| linear_state_at(&lin, &pl.command, &x0, t).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if decel == crane::command::Decel::Negated {
            assert!(rest_at(t_a) < 1e-9, "n = {n}: state at t_a {}", rest_at(t_a));
        }
        assert!(rest_at(pl.command.duration()) < 1e-9, "n = {n} {decel:?}: state at T");
        let v: f64 = pl.amplitudes.iter().sum::<f64>() * pl.dtau;
        assert_close("v(t_a)", v, p.v_max, 1e-12);
        assert!(pl.amplitudes.iter().all(|a| a.abs() <= p.a_max * (1.0 + 1e-12)));
        assert_close("T = t_a + d/v_f", pl.command.duration(), t_a + p.distance / p.v_max, 1e-9);
    }
}

/// Largest |δ| of a nonlinear run from rest to 1 s past the end of the command.
fn nonlinear_peak_delta(p: &Params, command: &crane::command::Command) -> f64 {
    let pl = plant(p, ModelKind::Nonlinear);
    let x0 = vec![0.0; pl.state_len()];
    let mut sim = Simulation::new(pl, Drive::Command(command.clone()), &x0, Tolerances::default()).unwrap();
    sim.sample(command.duration() + 1.0, 1e-3).unwrap().max_delta()
}

#[test]
fn spill_limit_of_60_percent_of_the_msic_peak_holds_with_the_band_intact() {
    let p = Params::default();
    let msic_peak = nonlinear_peak_delta(&p, &plan(&p, &msic(0.39), &[]).unwrap().command);
    let spill_max = 0.6 * msic_peak;
    let spec = DesignSpec { spill_max, ..robust_spec(0.3, 0.0, 1.95) };
    let DetailedPlan { plan: pl, detail } = plan_detailed(&p, &spec, &[]).unwrap();
    let PlanDetail::Robust(r) = detail else { panic!("a robust plan") };
    assert!(r.peak_delta <= spill_max * (1.0 + 1e-6), "linear grid peak {} > {spill_max}", r.peak_delta);
    let peak = nonlinear_peak_delta(&p, &pl.command);
    assert!(peak <= 1.05 * spill_max, "nonlinear peak |δ| {peak} m against the limit {spill_max} m");
    let b = bands(&[spec]);
    assert!(b[0].0 <= 0.7 + 1e-9 && b[0].1 >= 1.3 - 1e-9, "±30 % band with the spill limit: {:?}", b[0]);
}

use crane::command::DetailedPlan;

#[test]
fn the_fastest_search_meets_its_tolerance_and_one_step_less_does_not() {
    let p = Params::default();
    let spec = robust_spec(0.3, 0.0, 0.0);
    let DetailedPlan { plan: pl, detail } = plan_detailed(&p, &spec, &[]).unwrap();
    let PlanDetail::Robust(r) = detail else { panic!("a robust plan") };
    assert!(r.worst_percent <= 5.0 && r.solves > 1, "{r:?}");
    let t_a = pl.command.accel_end();
    assert!(t_a < 1.95 - 1e-9, "faster than the prototype's 1.95 s stage: {t_a}");
    let shorter = plan_detailed(&p, &robust_spec(0.3, 0.0, t_a - 0.01), &[]).unwrap();
    let PlanDetail::Robust(s) = shorter.detail else { panic!() };
    assert!(s.worst_percent > 5.0, "the step before the one found already meets 5 %: {}", s.worst_percent);
}

#[test]
fn multimode_designs_are_robust_on_plants_with_as_many_modes() {
    for n in [3, 5] {
        let p = params(0.025, n);
        let pl = plan(&p, &robust_spec(0.3, 0.0, 1.95), &[]).unwrap();
        for r in [0.7, 0.85, 1.0, 1.15, 1.3] {
            let pct = percent_on(&Params { level: r * p.level, ..p.clone() }, &pl);
            assert!(pct < 5.0, "n = {n}, h_a/h_m = {r}: {pct} %");
        }
    }
}

#[test]
fn infeasible_requests_say_which_constraint_failed() {
    let p = Params::default();
    let err = plan(&p, &DesignSpec { spill_max: 1e-5, ..robust_spec(0.3, 0.0, 1.95) }, &[]).unwrap_err();
    assert!(matches!(err, DesignError::Robust(RobustError::Spill { .. })), "{err}");
    assert!(err.to_string().contains("spill_max = 0.00001"), "{err}");
    let err = plan(&p, &robust_spec(0.3, 0.0, 0.3), &[]).unwrap_err().to_string();
    assert!(err.contains("t_a_target = 0.3") && err.contains("too short"), "{err}");
    let err = plan(&p, &DesignSpec { robust_tol: 1e-6, ..robust_spec(0.3, 0.0, 0.0) }, &[])
        .unwrap_err()
        .to_string();
    assert!(err.contains("robust_tol") && err.contains("swing periods"), "{err}");
}
