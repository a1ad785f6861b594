//! Physics and numerics checks against independent references (MODEL.md §3–§5):
//! the O(n) solve against a dense solve, ZOH stepping against the adaptive
//! integrator, the MSIC's rest condition, the swing frequency of the
//! nonlinear model, the two deceleration forms, and the switch-time stops.

mod common;
use common::*;
use crane::command::{Decel, DesignSpec, plan, rest_to_rest, torb, torb_stage};
use crane::model::{Modal, ModelKind, Params, Plant};
use crane::sim::{Dopri5, Drive, Simulation, Stop, Tolerances, linear_state_at, residual_amplitude};
use nalgebra::{DMatrix, SymmetricEigen};

/// A deterministic pseudo-random sequence in [-1, 1) (xorshift), for test states.
fn pseudo_random(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn residual_with(plant: &Plant, x: &[f64]) -> f64 {
    let omega = Modal::new(plant).unwrap().natural_frequencies();
    residual_amplitude(x, &omega, plant.model.level)
}

#[test]
fn arrow_solve_matches_dense_solve() {
    let mut rnd = pseudo_random(0x9e3779b97f4a7c15);
    for n in [1, 2, 3, 5, 7, 12, 30] {
        for kind in [ModelKind::Nonlinear, ModelKind::Linear] {
            let p = params(0.05, n);
            let pl = plant(&p, kind);
            for _ in 0..20 {
                let mut x: Vec<f64> = (0..pl.state_len()).map(|_| rnd()).collect();
                x[0] *= 0.5; // swing angle up to ~30°
                for q in &mut x[1..=n] {
                    *q *= 0.02; // slosh displacements up to 2 cm
                }
                let u = 2.0 * rnd();
                let mut dx = vec![0.0; pl.state_len()];
                let delta = pl.rhs(&x, u, &mut dx);
                let summed: f64 = x[1..=n].iter().sum();
                assert_eq!(delta, summed, "the right-hand side's wave height is Σ q_i");
                let dense = pl.dense_accelerations(&x, u);
                let scale = dense.amax();
                for k in 0..=n {
                    let err = (dx[n + 1 + k] - dense[k]).abs() / scale;
                    assert!(
                        err <= 1e-12,
                        "n = {n}, {kind:?}: acceleration {k} differs by {err:e} (relative)"
                    );
                }
                assert_eq!(&dx[..=n], &x[n + 1..], "the position derivatives are the velocities");
            }
        }
    }
}

#[test]
fn zoh_stepping_matches_adaptive_integration_on_linear_model() {
    for n in [1, 3, 5] {
        let p = params(0.025, n);
        let pl = plant(&p, ModelKind::Linear);
        let command = torb(p.distance, p.v_max, p.a_max).unwrap();
        let t_end = command.duration() + 2.0;
        let mut x0 = vec![0.0; pl.state_len()];
        x0[0] = 0.01;
        x0[1] = 0.001;
        let exact = linear_state_at(&pl, &command, &x0, t_end);
        let mut sim = Simulation::new(pl, Drive::Command(command), &x0, Tolerances::default()).unwrap();
        sim.advance_to(t_end).unwrap();
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (a, b)) in sim.state().iter().zip(&exact).enumerate() {
            assert!((a - b).abs() <= 1e-8 * scale, "n = {n}: state {k}: adaptive {a}, ZOH {b}");
        }
    }
}

#[test]
fn msic_leaves_linear_model_at_rest_at_t_a() {
    for n in 1..=7 {
        let p = params(0.025, n);
        let lin = plant(&p, ModelKind::Linear);
        let x0 = vec![0.0; lin.state_len()];
        let spec = DesignSpec { decel: Decel::Negated, ..DesignSpec::default() };
        let msic = plan(&p, &spec, &[]).unwrap();
        let t_a = msic.command.accel_end();
        let shaped = residual_with(&lin, &linear_state_at(&lin, &msic.command, &x0, t_a));
        let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
        let unshaped = residual_with(&lin, &linear_state_at(&lin, &reference, &x0, reference.accel_end()));
        assert!(shaped <= 1e-9 * unshaped, "n = {n}: MSIC leaves {shaped:e} at t_a, TORB {unshaped:e}");
        // and the jib has reached v_f exactly
        assert_close("v(t_a)", msic.command.kinematics(t_a).0, p.v_max, 1e-12);
    }
}

/// The swing frequency from the symmetric generalized eigenproblem `K φ = ω² M φ` of (5a), (5b)
/// with ζ = 0 (q rows multiplied by m_i make M and K symmetric), independent of [`Modal`].
fn swing_mode_symmetric(pl: &Plant) -> (f64, Vec<f64>) {
    let e = &pl.model;
    let n = e.n();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    let mut k = DMatrix::zeros(n + 1, n + 1);
    m[(0, 0)] = e.i_eq;
    k[(0, 0)] = e.m_l * e.g;
    for (i, s) in e.modes.iter().enumerate() {
        m[(0, i + 1)] = -s.mass * s.arm;
        m[(i + 1, 0)] = -s.mass * s.arm;
        m[(i + 1, i + 1)] = s.mass;
        k[(0, i + 1)] = -e.g * s.mass;
        k[(i + 1, 0)] = -e.g * s.mass;
        k[(i + 1, i + 1)] = s.mass * s.omega * s.omega;
    }
    let l = m.clone().cholesky().expect("M is positive definite").l();
    let l_inv = l.clone().try_inverse().unwrap();
    let eig = SymmetricEigen::new(&l_inv * &k * l_inv.transpose());
    let (idx, w2) = eig.eigenvalues.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap();
    let phi = l_inv.transpose() * eig.eigenvectors.column(idx);
    (w2.sqrt(), phi.as_slice().to_vec())
}

#[test]
fn nonlinear_free_swing_oscillates_at_first_coupled_frequency() {
    for (h, n) in [(0.025, 1), (0.15, 3)] {
        let p = Params { zeta: 0.0, ..params(h, n) };
        let pl = plant(&p, ModelKind::Nonlinear);
        let (w_sym, phi) = swing_mode_symmetric(&pl);
        let w_modal = Modal::new(&pl).unwrap().natural_frequencies()[0];
        assert!(
            (w_modal - w_sym).abs() <= 1e-10 * w_sym,
            "Modal {w_modal} vs symmetric eigenproblem {w_sym}"
        );
        // tiny amplitude along the swing mode: θ_0 = 1e-6 rad
        let scale = 1e-6 / phi[0];
        let mut x0 = vec![0.0; pl.state_len()];
        for (k, v) in phi.iter().enumerate() {
            x0[k] = v * scale;
        }
        let hold = Drive::Hold { accel: 0.0, since: 0.0, x: 0.0, v: 0.0 };
        let period = 2.0 * std::f64::consts::PI / w_sym;
        let resp = Simulation::new(pl, hold, &x0, Tolerances { rtol: 1e-11, atol: 1e-20 })
            .unwrap()
            .sample(10.5 * period, period / 400.0)
            .unwrap();
        // downward zero crossings of θ, interpolated linearly
        let theta = resp.theta();
        let crossings: Vec<f64> = (1..resp.len())
            .filter(|&i| theta[i - 1] > 0.0 && theta[i] <= 0.0)
            .map(|i| {
                let (t0, t1, a, b) = (resp.t[i - 1], resp.t[i], theta[i - 1], theta[i]);
                t0 + (t1 - t0) * a / (a - b)
            })
            .collect();
        assert!(crossings.len() >= 10);
        let measured = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
        let w = 2.0 * std::f64::consts::PI / measured;
        assert!((w - w_sym).abs() <= 1e-4 * w_sym, "h = {h}, n = {n}: swing at {w} rad/s, ω_n1 = {w_sym}");
    }
}

#[test]
fn negated_deceleration_is_exact_and_mirrored_is_not_with_damping() {
    let p = params(0.025, 1);
    let lin = plant(&p, ModelKind::Linear);
    let x0 = vec![0.0; lin.state_len()];
    let reference = torb(p.distance, p.v_max, p.a_max).unwrap();
    let unshaped = residual_with(&lin, &linear_state_at(&lin, &reference, &x0, reference.duration()));
    let residual = |decel| {
        let spec = DesignSpec { dtau: 0.24, decel, ..DesignSpec::default() };
        let c = plan(&p, &spec, &[]).unwrap().command;
        residual_with(&lin, &linear_state_at(&lin, &c, &x0, c.duration())) / unshaped
    };
    let negated = residual(Decel::Negated);
    let mirrored = residual(Decel::Mirrored);
    assert!(negated <= 1e-9, "negated deceleration leaves {negated:e} of TORB's residual");
    // MODEL.md §4: the mirrored form leaves about 5 % of TORB's residual at Δτ = 0.24.
    assert!(
        (0.03..=0.08).contains(&mirrored),
        "mirrored deceleration leaves {} % of TORB's",
        100.0 * mirrored
    );
    // Without damping the mirrored form is exact too (the reversed sequence meets the conjugate conditions).
    let p0 = Params { zeta: 0.0, ..p.clone() };
    let lin0 = plant(&p0, ModelKind::Linear);
    let spec = DesignSpec { dtau: 0.24, decel: Decel::Mirrored, ..DesignSpec::default() };
    let c = plan(&p0, &spec, &[]).unwrap().command;
    let undamped = residual_with(&lin0, &linear_state_at(&lin0, &c, &x0, c.duration()));
    assert!(undamped <= 1e-9 * unshaped, "undamped mirrored residual {undamped:e}");
}

#[test]
fn simulation_stops_at_every_switch_time() {
    let p = params(0.05, 3);
    let pl = plant(&p, ModelKind::Nonlinear);
    let c = plan(&p, &DesignSpec::default(), &[]).unwrap().command;
    let switches: Vec<f64> = c.switch_times().collect();
    let x0 = vec![0.0; pl.state_len()];
    let mut sim = Simulation::new(pl, Drive::Command(c.clone()), &x0, Tolerances::default()).unwrap();
    let mut stops = Vec::new();
    let t_end = c.duration() + 1.0;
    while let Stop::Switch(t) = sim.advance(t_end).unwrap() {
        assert_eq!(t, sim.time());
        stops.push(t);
    }
    assert_eq!(stops, switches, "advance stops exactly at each switch time, in order");
    assert_eq!(sim.time(), t_end);
}

#[test]
fn integrator_never_evaluates_beyond_the_stop_time() {
    // ẏ = −y with a stop at 0.3: every stage of every step lies in [t, t_stop].
    let mut dopri = Dopri5::new(1, 1, Tolerances::default());
    let mut y = [1.0];
    let mut t = 0.0;
    let t_stop = 0.3;
    let mut latest = 0.0f64;
    let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
        latest = latest.max(t);
        dy[0] = -y[0];
    };
    while t < t_stop {
        t = dopri.step(&mut f, t, &mut y, t_stop).unwrap();
    }
    assert_eq!(t, t_stop);
    assert!(latest <= t_stop, "a stage was evaluated at {latest} > {t_stop}");
    assert!((y[0] - (-t_stop).exp()).abs() <= 1e-9, "y(0.3) = {} vs e^-0.3", y[0]);
}

#[test]
fn integrators_match_harmonic_oscillator_and_their_dense_output() {
    // ẍ = −ω²x: x = cos ωt, at the steps' ends and, from the interpolant, inside them; and
    // ∫x² over each step from the interpolant against ∫cos² ωs ds
    use crane::sim::{Integrator, Method};
    let w = 7.0;
    let exact_square = |a: f64| 0.5 * a + (2.0 * w * a).sin() / (4.0 * w);
    for method in [Method::Dopri5, Method::Dop853] {
        let mut m = Integrator::new(method, 2, 2, Tolerances { rtol: 1e-10, atol: 1e-12 });
        let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[1];
            dy[1] = -w * w * y[0];
        };
        let mut y = [1.0, 0.0];
        let mut t = 0.0;
        let mut out = [0.0; 2];
        while t < 5.0 {
            let t_old = t;
            t = m.step(&mut f, t, &mut y, 5.0, f64::NEG_INFINITY).unwrap();
            for s in [0.25, 0.5, 0.75] {
                let at = t_old + s * (t - t_old);
                m.dense(at, &mut out);
                assert!((out[0] - (w * at).cos()).abs() <= 1e-7, "{method:?}: dense output at {at}");
                assert!((out[1] + w * (w * at).sin()).abs() <= 7e-7, "{method:?}: dense velocity at {at}");
            }
            let square = m.dense_square_integral(t, 0..1);
            let exact = exact_square(t) - exact_square(t_old);
            assert!((square - exact).abs() <= 1e-8 * (t - t_old), "{method:?}: ∫x² over [{t_old}, {t}]");
            assert!((y[0] - (w * t).cos()).abs() <= 1e-7, "{method:?}: solution at {t}");
        }
    }
}

#[test]
fn replanning_cancels_a_known_initial_state() {
    let p = params(0.025, 1);
    let lin = plant(&p, ModelKind::Linear);
    let mut x0 = vec![0.0; lin.state_len()];
    x0[0] = 1f64.to_radians();
    x0[1] = 0.1 * p.level;
    let spec = DesignSpec { replan: true, ..DesignSpec::default() };
    let c = plan(&p, &spec, &x0).unwrap().command;
    let free = residual_with(&lin, &x0);
    let left = residual_with(&lin, &linear_state_at(&lin, &c, &x0, c.accel_end()));
    assert!(left <= 1e-9 * free, "re-planned stage leaves {left:e} of the initial {free:e}");
    // the deceleration starts from rest and leaves it at rest: the whole move ends vibration-free
    let at_end = residual_with(&lin, &linear_state_at(&lin, &c, &x0, c.duration()));
    assert!(at_end <= 1e-9 * free, "re-planned move leaves {at_end:e} at T of the initial {free:e}");
    assert_close("x(T)", c.kinematics(c.duration()).1, p.distance, 1e-12);
    // the plain design leaves the disturbance as it was (damped a little)
    let plain = plan(&p, &DesignSpec::default(), &[]).unwrap().command;
    let kept = residual_with(&lin, &linear_state_at(&lin, &plain, &x0, plain.accel_end()));
    assert!(kept > 0.5 * free, "a command designed for rest does not remove the disturbance");
}

#[test]
fn design_model_may_differ_from_plant() {
    // Designed on 1 mode at the nominal depth, run on a 5-mode plant 20 % deeper.
    let p = params(0.03, 5);
    let spec = DesignSpec { n_design: 1, h_design: 0.025, ..DesignSpec::default() };
    let design = plan(&p, &spec, &[]).unwrap();
    assert_eq!(design.amplitudes.len(), 5, "m = 2·1 + 3");
    let nominal = plan(&params(0.025, 1), &DesignSpec::default(), &[]).unwrap();
    assert_eq!(design.amplitudes, nominal.amplitudes, "the design sees only the design model");
    let sim = run_nonlinear(&p, &design);
    assert_eq!(sim.state().len(), 12);
    assert!(sim.state().iter().all(|v| v.is_finite()));
}

#[test]
fn wall_force_at_rest_angle_is_static_weight_component() {
    // With q = 0 and θ fixed, F_x = m_f g sin θ (eq. 11).
    let p = params(0.05, 2);
    let pl = plant(&p, ModelKind::Nonlinear);
    let mut x = vec![0.0; pl.state_len()];
    x[0] = 0.1;
    assert_close("F_x", pl.wall_force(&x), p.liquid_mass() * p.g * 0.1f64.sin(), 1e-12);
    assert_eq!(pl.wave_height(&x), 0.0);
}

#[test]
fn step_stage_distance_is_exact_for_constant_acceleration() {
    // One step of a for τ from v0: v0 τ + a τ²/2, and the command's own kinematics agree.
    let d = crane::command::step_distance(0.1, 0.5, &[0.4]);
    assert_close("distance", d, 0.1 * 0.5 + 0.5 * 0.4 * 0.25, 1e-15);
    let stage = torb_stage(0.3, 0.9);
    let c = rest_to_rest(&stage, Decel::Mirrored, 0.6).unwrap();
    let (v, x) = c.kinematics(c.duration());
    assert_close("x(T)", x, 0.6, 1e-12);
    assert_close("v(T)", v, 0.0, 1e-12);
}

/// The harmonic oscillator `ẍ = −x` from (1, 0): the exact solution is (cos t, −sin t).
fn oscillator(_: f64, y: &[f64], dy: &mut [f64]) {
    dy[0] = y[1];
    dy[1] = -y[0];
}

#[test]
fn dop853_is_eighth_order_on_the_harmonic_oscillator() {
    use crane::sim::Dop853;
    let error = |h: f64| {
        let steps = (2.0 / h).round() as usize;
        let mut m = Dop853::new(2, 2, Tolerances::default());
        let mut y = [1.0, 0.0];
        for k in 0..steps {
            m.fixed_step(&mut oscillator, k as f64 * h, &mut y, h);
        }
        let t = steps as f64 * h;
        (y[0] - t.cos()).hypot(y[1] + t.sin())
    };
    let (coarse, fine) = (error(0.4), error(0.2));
    let order = (coarse / fine).log2();
    assert!((7.6..=8.6).contains(&order), "observed order {order} (errors {coarse:e}, {fine:e})");
}

#[test]
fn dop853_meets_its_tolerance_and_lands_on_its_stop() {
    use crane::sim::Dop853;
    let tol = Tolerances { rtol: 1e-10, atol: 1e-13 };
    let mut m = Dop853::new(2, 2, tol);
    let mut y = [1.0, 0.0];
    let mut t = 0.0;
    for stop in [0.7, 3.0, 10.0] {
        while t < stop {
            t = m.step(&mut oscillator, t, &mut y, stop).unwrap();
        }
        assert_eq!(t, stop);
        let err = (y[0] - t.cos()).hypot(y[1] + t.sin());
        assert!(err < 1e-8, "t = {t}: error {err:e} at rtol 1e-10");
    }
    assert!(m.accepted < 200, "{} steps for 1.6 periods at rtol 1e-10", m.accepted);
}
