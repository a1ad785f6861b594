//! Bad parameters and infeasible requests: each rule gives its own error,
//! naming the parameter, its value and what is allowed.

use crane::command::{CommandKind, Decel, DesignError, DesignSpec, plan};
use crane::model::{ParamError, Params};

fn rejects(p: Params, name: &str, value: f64) {
    let err: ParamError = p.validate().expect_err("the parameters are invalid");
    assert_eq!(err.name, name);
    assert!(err.value == value || (err.value.is_nan() && value.is_nan()), "{err}");
    let msg = err.to_string();
    assert!(msg.contains(name) && msg.contains("must be"), "message names the parameter and the rule: {msg}");
}

fn base() -> Params {
    Params::default()
}

#[test]
fn defaults_are_valid() {
    base().validate().unwrap();
}

#[test]
fn width_must_be_positive() {
    rejects(Params { width: 0.0, ..base() }, "W", 0.0);
}

#[test]
fn height_must_be_positive() {
    rejects(Params { height: -0.5, ..base() }, "H", -0.5);
}

#[test]
fn cable_must_be_positive() {
    rejects(Params { cable: 0.0, ..base() }, "a", 0.0);
}

#[test]
fn container_mass_must_be_positive() {
    rejects(Params { m_c: -1.0, ..base() }, "m_c", -1.0);
}

#[test]
fn density_must_be_positive() {
    rejects(Params { rho: 0.0, ..base() }, "rho", 0.0);
}

#[test]
fn distance_must_be_positive() {
    rejects(Params { distance: 0.0, ..base() }, "d", 0.0);
}

#[test]
fn velocity_must_be_positive() {
    rejects(Params { v_max: -0.3, ..base() }, "v_max", -0.3);
}

#[test]
fn acceleration_must_be_positive() {
    rejects(Params { a_max: 0.0, ..base() }, "a_max", 0.0);
}

#[test]
fn level_must_be_positive() {
    rejects(Params { level: 0.0, ..base() }, "h", 0.0);
}

#[test]
fn level_must_be_below_container_height() {
    rejects(Params { level: 0.5, ..base() }, "h", 0.5);
    let msg = Params { level: 0.6, ..base() }.validate().unwrap_err().to_string();
    assert!(msg.contains("h < H = 0.5"), "{msg}");
}

#[test]
fn container_inertia_must_not_be_negative() {
    rejects(Params { i_c: -0.01, ..base() }, "I_c", -0.01);
    Params { i_c: 0.0, ..base() }.validate().unwrap();
}

#[test]
fn damping_ratio_must_be_in_unit_interval() {
    rejects(Params { zeta: -0.1, ..base() }, "zeta", -0.1);
    rejects(Params { zeta: 1.0, ..base() }, "zeta", 1.0);
    Params { zeta: 0.0, ..base() }.validate().unwrap();
}

#[test]
fn mode_count_must_be_from_1_to_40() {
    rejects(Params { n_modes: 0, ..base() }, "n_modes", 0.0);
    rejects(Params { n_modes: 41, ..base() }, "n_modes", 41.0);
    Params { n_modes: 40, ..base() }.validate().unwrap();
}

#[test]
fn values_must_be_finite() {
    rejects(Params { width: f64::NAN, ..base() }, "W", f64::NAN);
    rejects(Params { g: f64::INFINITY, ..base() }, "g", f64::INFINITY);
    rejects(Params { i_c: f64::NAN, ..base() }, "I_c", f64::NAN);
    rejects(Params { zeta: f64::NAN, ..base() }, "zeta", f64::NAN);
}

#[test]
fn too_short_step_names_amplitude_limit_and_smallest_feasible() {
    let spec = DesignSpec { dtau: 0.05, ..DesignSpec::default() };
    let err = plan(&base(), &spec, &[]).unwrap_err();
    match &err {
        DesignError::Amplitude { value, a_max, smallest, .. } => {
            assert!(*value > *a_max);
            assert_eq!(*smallest, Some(0.24), "MODEL.md §7: 0.24 s is the smallest feasible Δτ at h/W = 0.1");
        }
        e => panic!("expected an amplitude error, got {e}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("dtau = 0.05 s") && msg.contains("a_max = 0.9") && msg.contains("0.24 s"), "{msg}");
}

#[test]
fn a_step_too_long_for_d_at_v_max_cruises_slower() {
    // 5 steps of 0.5 s at v_max would cover 1.5 m > d = 0.6 m: v_f = d/t_a = 0.24 m/s instead
    let spec = DesignSpec { dtau: 0.5, ..DesignSpec::default() };
    let c = plan(&base(), &spec, &[]).unwrap().command;
    let (v_f, _) = c.kinematics(2.5);
    assert!((v_f - 0.24).abs() < 1e-12, "v_f = {v_f}");
    let (v, x) = c.kinematics(c.duration());
    assert!(v.abs() < 1e-12 && (x - 0.6).abs() < 1e-12 && (c.duration() - 5.0).abs() < 1e-12);
}

#[test]
fn a_low_a_max_is_met_at_a_lower_cruise_velocity() {
    // with a_max = 0.05 m/s² no stage reaching v_max = 0.3 m/s fits in d = 0.6 m
    // (it lasts at least v_max/a_max = 6 s): the cruise velocity is lowered
    let p = Params { a_max: 0.05, ..base() };
    let pl = plan(&p, &DesignSpec::default(), &[]).unwrap();
    assert!(pl.amplitudes.iter().all(|a| a.abs() <= 0.05 * (1.0 + 1e-12)), "{:?}", pl.amplitudes);
    let c = pl.command;
    let (v_f, _) = c.kinematics(c.accel_end());
    assert!(v_f < 0.3 && v_f * c.accel_end() <= 0.6 * (1.0 + 1e-12));
    let (v, x) = c.kinematics(c.duration());
    assert!(v.abs() < 1e-12 && (x - 0.6).abs() < 1e-12);
}

#[test]
fn a_grid_too_fine_for_the_scan_is_refused() {
    let spec = DesignSpec { dtau_grid: 1e-6, ..DesignSpec::default() };
    let err = plan(&base(), &spec, &[]).unwrap_err();
    assert!(matches!(err, DesignError::ScanPoints { .. }), "{err}");
}

#[test]
fn torb_below_v_max_squared_over_a_max_is_triangular() {
    // v_max²/a_max = 0.1 m: a 0.05 m move peaks at sqrt(d a_max) = 0.212 m/s
    let p = Params { distance: 0.05, ..base() };
    let spec = DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() };
    let c = plan(&p, &spec, &[]).unwrap().command;
    assert!((c.duration() - 2.0 * (0.05f64 / 0.9).sqrt()).abs() < 1e-12);
    let (v_peak, _) = c.kinematics(0.5 * c.duration());
    assert!((v_peak - (0.05f64 * 0.9).sqrt()).abs() < 1e-12);
}

#[test]
fn bad_design_settings_are_named() {
    for (spec, name) in [
        (DesignSpec { dtau: -0.1, ..DesignSpec::default() }, "dtau"),
        (DesignSpec { dtau_grid: 0.0, ..DesignSpec::default() }, "dtau_grid"),
        (DesignSpec { h_design: f64::NAN, ..DesignSpec::default() }, "h_design"),
        (DesignSpec { a_design: -1.0, ..DesignSpec::default() }, "a_design"),
    ] {
        let msg = plan(&base(), &spec, &[]).unwrap_err().to_string();
        assert!(msg.contains(name), "{msg}");
    }
    // a design level above the container is a parameter error of the design model
    let spec = DesignSpec { h_design: 0.7, decel: Decel::Negated, ..DesignSpec::default() };
    let msg = plan(&base(), &spec, &[]).unwrap_err().to_string();
    assert!(msg.contains("h_design = 0.7"), "{msg}");
    let spec = DesignSpec { n_design: 41, ..DesignSpec::default() };
    let msg = plan(&base(), &spec, &[]).unwrap_err().to_string();
    assert!(msg.contains("n_design = 41"), "{msg}");
}
