//! The live shaper of a speed demand, on the linear model stepped exactly: after the
//! joystick is released each coupled mode keeps exactly the shaper's theoretical fraction
//! `V(ω, ζ)` (Singer & Seering) of what the unshaped ramp leaves, `t_m` later: none for
//! ZV, ZVD, ZVDD and MZV at the design frequencies, `v_tol` for EI; the limits hold at
//! every instant; the shaper keeps the distance of the ramp (`Σ A_j = 1`).

use crane::command::{Command, Impulses, LiveShaper, Mode, Shape, ShaperKind, linear_state_at};
use crane::model::{Equivalent, Modal, ModelKind, Params, Plant, residual_amplitude};

/// Feeds `demand(t)` for `samples` samples; the command of every piece (equal neighbours
/// merged) and the largest |ü| and |u̇| seen.
fn drive(s: &mut LiveShaper, samples: usize, demand: impl Fn(f64) -> f64) -> (Command, f64, f64) {
    let mut pieces: Vec<(f64, f64)> = Vec::new();
    let (mut a_peak, mut v_peak) = (0.0f64, 0.0f64);
    for k in 0..samples {
        for &(d, a) in s.push(demand(k as f64 * s.dt())) {
            a_peak = a_peak.max(a.abs());
            match pieces.last_mut() {
                Some(last) if last.1 == a => last.0 += d,
                _ => pieces.push((d, a)),
            }
        }
        v_peak = v_peak.max(s.velocity().abs());
    }
    (Command::from_pieces(pieces.into_iter().map(|(d, a)| (d, Shape::Const(a))), 0.0), a_peak, v_peak)
}

/// Demand 0.5 m/s (above v_max = 0.3, so limited) for 1.5 s, then released to 0.
fn pulse(t: f64) -> f64 {
    if t < 1.5 { 0.5 } else { 0.0 }
}

fn check(p: &Params, kind: ShaperKind, dt: f64) {
    let plant = Plant::new(Equivalent::new(p), ModelKind::Linear);
    let modal = Modal::new(&plant).unwrap();
    let mut shaped = LiveShaper::for_plant(p, kind, 0.05, dt).unwrap();
    let mut plain = LiveShaper::new(Impulses::identity(), dt, p.v_max, p.a_max).unwrap();
    let t_m = shaped.shaper().duration();
    let samples = ((1.5 + p.v_max / p.a_max + t_m + 1.0) / dt).ceil() as usize;
    let (c_s, a_peak, v_peak) = drive(&mut shaped, samples, pulse);
    let (c_u, _, _) = drive(&mut plain, samples, pulse);
    assert!(!shaped.moving() && !plain.moving(), "{kind:?}: still moving after the release");
    assert!(a_peak <= p.a_max * (1.0 + 1e-12), "{kind:?}: |ü| = {a_peak}");
    assert!(v_peak <= p.v_max * (1.0 + 1e-12), "{kind:?}: |u̇| = {v_peak}");
    assert!(shaped.velocity().abs() < 1e-12, "{kind:?}: final velocity {}", shaped.velocity());
    // the ramp reached v_max: the demand was limited, not passed through
    assert!(plain_peak(p, dt) >= p.v_max - 1e-12);
    let t_end = samples as f64 * dt;
    let (_, x_s) = c_s.kinematics(t_end);
    let (_, x_u) = c_u.kinematics(t_end);
    assert!((x_s - x_u).abs() < 1e-9, "{kind:?}: distance {x_s} vs the ramp's {x_u}");
    let zeros = vec![0.0; plant.state_len()];
    let end_s = linear_state_at(&plant, &c_s, &zeros, t_end);
    let end_u = linear_state_at(&plant, &c_u, &zeros, t_end - t_m);
    let (z_s, z_u) = (modal.coordinates(&end_s), modal.coordinates(&end_u));
    for (i, mode) in Mode::coupled(&modal).into_iter().enumerate() {
        let v = shaped.shaper().vibration(mode);
        let expected = if kind == ShaperKind::Ei { 0.05 } else { 0.0 };
        assert!(v <= expected + 1e-9, "{kind:?}: V = {v} at mode {i}");
        let ratio = z_s[i].norm() / z_u[i].norm();
        assert!(ratio <= v + 1e-7, "{kind:?} mode {i}: kept {ratio}, theory V = {v}");
        assert!((ratio - v).abs() < 1e-7, "{kind:?} mode {i}: kept {ratio}, theory V = {v}");
    }
    if kind != ShaperKind::Ei && kind != ShaperKind::Ei2 {
        let omega = modal.natural_frequencies();
        let r_s = residual_amplitude(&end_s, &omega, p.level);
        let r_u = residual_amplitude(&end_u, &omega, p.level);
        assert!(r_s < 1e-7 * r_u, "{kind:?}: eq. 15 residual {r_s:e} against the ramp's {r_u:e}");
    }
}

/// The unshaped ramp's largest velocity under [`pulse`].
fn plain_peak(p: &Params, dt: f64) -> f64 {
    let mut plain = LiveShaper::new(Impulses::identity(), dt, p.v_max, p.a_max).unwrap();
    let mut peak = 0.0f64;
    for k in 0..(2.0 / dt) as usize {
        plain.push(pulse(k as f64 * dt));
        peak = peak.max(plain.velocity());
    }
    peak
}

#[test]
fn every_live_shaper_leaves_its_theoretical_residual_after_release() {
    let p = Params::default();
    for kind in ShaperKind::ALL {
        check(&p, kind, 0.01);
    }
}

#[test]
fn a_sample_step_that_does_not_divide_the_impulse_times_is_still_exact() {
    let p = Params::default();
    for kind in [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Ei] {
        check(&p, kind, 0.0137);
    }
}

#[test]
fn three_modes_zvd_live() {
    let p = Params { n_modes: 3, level: 0.1, ..Params::default() };
    check(&p, ShaperKind::Zvd, 0.02);
}

#[test]
fn a_non_finite_demand_is_a_stop_and_bad_settings_are_named() {
    let p = Params::default();
    let mut s = LiveShaper::for_plant(&p, ShaperKind::Zv, 0.05, 0.01).unwrap();
    for _ in 0..50 {
        s.push(0.2);
    }
    for _ in 0..500 {
        s.push(f64::NAN);
    }
    assert!(!s.moving() && s.velocity().abs() < 1e-12);
    let err = LiveShaper::for_plant(&p, ShaperKind::Zv, 0.05, 0.0).unwrap_err().to_string();
    assert!(err.contains("live sample step"), "{err}");
    let negative = Impulses::new(vec![0.0, 0.1], vec![1.5, -0.5]).unwrap();
    let err = LiveShaper::new(negative, 0.01, 0.3, 0.9).unwrap_err().to_string();
    assert!(err.contains("positive shaper"), "{err}");
}

#[test]
fn a_random_demand_released_leaves_the_shapers_fraction() {
    // an operator's random demand, changed every 0.1 to 0.5 s, then released: the identity
    // of the convolution holds for any ramp, not only a pulse
    let p = Params::default();
    let plant = Plant::new(Equivalent::new(&p), ModelKind::Linear);
    let modal = Modal::new(&plant).unwrap();
    let mut rng = fastrand::Rng::with_seed(15);
    let mut changes = Vec::new();
    let mut t = 0.0;
    while t < 4.0 {
        changes.push((t, -0.4 + 0.8 * rng.f64()));
        t += 0.1 + 0.4 * rng.f64();
    }
    let demand = |t: f64| {
        if t >= 4.0 { 0.0 } else { changes.iter().rev().find(|(from, _)| *from <= t).map_or(0.0, |c| c.1) }
    };
    for kind in [ShaperKind::Zvd, ShaperKind::Ei] {
        let dt = 0.01;
        let mut shaped = LiveShaper::for_plant(&p, kind, 0.05, dt).unwrap();
        let mut plain = LiveShaper::new(Impulses::identity(), dt, p.v_max, p.a_max).unwrap();
        let t_m = shaped.shaper().duration();
        let samples = ((4.0 + 2.0 * p.v_max / p.a_max + t_m + 0.5) / dt).ceil() as usize;
        let (c_s, a_peak, v_peak) = drive(&mut shaped, samples, demand);
        let (c_u, _, _) = drive(&mut plain, samples, demand);
        assert!(a_peak <= p.a_max * (1.0 + 1e-12) && v_peak <= p.v_max * (1.0 + 1e-12));
        assert!(!shaped.moving() && shaped.velocity().abs() < 1e-12);
        let t_end = samples as f64 * dt;
        let zeros = vec![0.0; plant.state_len()];
        let z_s = modal.coordinates(&linear_state_at(&plant, &c_s, &zeros, t_end));
        let z_u = modal.coordinates(&linear_state_at(&plant, &c_u, &zeros, t_end - t_m));
        for (i, mode) in Mode::coupled(&modal).into_iter().enumerate() {
            let v = shaped.shaper().vibration(mode);
            let ratio = z_s[i].norm() / z_u[i].norm();
            assert!((ratio - v).abs() < 1e-7, "{kind:?} mode {i}: kept {ratio}, theory V = {v}");
        }
    }
}
