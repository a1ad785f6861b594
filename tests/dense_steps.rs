//! The two ways a designed command reaches a communication point (MODEL.md §5): landing the
//! integrator on it, or taking natural steps (still stopping at every switch time) and
//! reading the state there from the dense output; and the linear model stepped exactly
//! through a piecewise-constant command against the adaptive integrator.

mod common;
use common::*;
use crane::command::{Command, Impulses, plan, shaped_torb, torb};
use crane::model::{Modal, ModelKind, Params};
use crane::sim::{Drive, Method, Simulation, Snapshot, Tolerances};

/// Communication step of the comparisons [s].
const H: f64 = 1e-3;

/// The MODEL.md §7 rows (n = 1, nonlinear, mirrored deceleration): Table 2 at h/W = 0.1 and
/// Δτ = 0.24, 0.30, 0.35 s; Table 3 at h/W = 0.1, 0.2, 0.6, 0.8 with the smallest feasible
/// Δτ; and TORB.
fn spec_rows() -> Vec<(String, Params, Command)> {
    let w = Params::default().width;
    let mut rows = Vec::new();
    for dtau in [0.24, 0.30, 0.35] {
        let p = params(0.1 * w, 1);
        rows.push((format!("Table 2, dtau = {dtau}"), p.clone(), mirrored_msic(&p, dtau).command));
    }
    for hw in [0.1, 0.2, 0.6, 0.8] {
        let p = params(hw * w, 1);
        rows.push((format!("Table 3, h/W = {hw}"), p.clone(), mirrored_msic(&p, 0.0).command));
    }
    let p = params(0.1 * w, 1);
    rows.push(("TORB".into(), p.clone(), torb(p.distance, p.v_max, p.a_max).unwrap()));
    rows
}

fn simulation(p: &Params, kind: ModelKind, command: &Command, tol: Tolerances) -> Simulation {
    let pl = plant(p, kind);
    let x0 = vec![0.0; pl.state_len()];
    Simulation::new(pl, Drive::Command(command.clone()), &x0, tol).unwrap()
}

/// Every state component and Ψ at `t`, for the comparisons.
fn outputs(sim: &Simulation) -> Vec<f64> {
    let mut v = sim.state().to_vec();
    v.push(sim.psi());
    v
}

/// Largest |value| of each column of `rows`.
fn column_scales(rows: &[Vec<f64>]) -> Vec<f64> {
    (0..rows[0].len()).map(|j| rows.iter().fold(0.0f64, |m, r| m.max(r[j].abs()))).collect()
}

#[test]
fn dense_output_matches_landing_on_every_point_for_every_spec_row() {
    let tol = Tolerances::default();
    for (name, p, command) in spec_rows() {
        let mut landing = simulation(&p, ModelKind::Nonlinear, &command, tol);
        let mut dense = simulation(&p, ModelKind::Nonlinear, &command, tol);
        let steps = ((command.duration() + 2.0) / H).round() as usize;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for k in 1..=steps {
            let t = k as f64 * H;
            landing.advance_to(t).unwrap();
            dense.advance_dense(t).unwrap();
            assert_eq!(dense.time(), t);
            a.push(outputs(&landing));
            b.push(outputs(&dense));
        }
        let scale = column_scales(&a);
        for (k, (ra, rb)) in a.iter().zip(&b).enumerate() {
            for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
                let diff = (x - y).abs() / scale[j];
                assert!(
                    diff < 10.0 * tol.rtol,
                    "{name}: output {j} at t = {} s differs by {diff:e} of its range (landing {x}, dense {y})",
                    (k + 1) as f64 * H
                );
            }
        }
        let (landed, natural) = (landing.step_counts().0, dense.step_counts().0);
        assert!(natural < landed, "{name}: natural steps {natural}, landing on every point {landed}");
    }
}

#[test]
fn a_snapshot_of_an_integrator_ahead_repeats_the_same_future_bit_for_bit() {
    let p = params(0.1 * Params::default().width, 5);
    let command =
        plan(&p, &crane::command::DesignSpec { dtau: 0.10, ..Default::default() }, &[]).unwrap().command;
    let mut sim = simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default());
    let mut k = 0;
    let mut saved: Option<Snapshot> = None;
    // save at a point where the integrator stands ahead, inside the command
    while saved.is_none() {
        k += 1;
        sim.advance_dense(k as f64 * H).unwrap();
        let s = sim.snapshot();
        if s.ahead.is_some() && k as f64 * H > 0.5 {
            saved = Some(s);
        }
    }
    let saved = saved.unwrap();
    let bytes = postcard::to_stdvec(&saved).unwrap();
    let decoded: Snapshot = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(decoded, saved);
    let future = |sim: &mut Simulation| -> Vec<u64> {
        (1..=3000)
            .flat_map(|j| {
                sim.advance_dense((k + j) as f64 * H).unwrap();
                outputs(sim).into_iter().map(f64::to_bits).collect::<Vec<_>>()
            })
            .collect()
    };
    let first = future(&mut sim);
    sim.restore(&decoded).unwrap();
    assert_eq!(sim.time(), k as f64 * H);
    let again = future(&mut sim);
    assert_eq!(first, again, "the restored simulation repeats its future bit for bit");
}

#[test]
fn short_pieces_go_to_dormand_prince_long_ones_to_dop853_and_a_snapshot_in_either_repeats_bit_for_bit() {
    let p = params(0.1 * Params::default().width, 2);
    // TORB in three copies, the second 4 ms after the first: pieces of 4 ms among long ones
    let shaper = Impulses::new(vec![0.0, 0.004, 0.5], vec![0.3, 0.3, 0.4]).unwrap();
    let command = shaped_torb(&shaper, p.distance, p.v_max, p.a_max).unwrap();
    let short = |s: &crane::command::Segment| s.end - s.start < Method::DOP853_SHORTEST_PIECE;
    let segments = command.segments();
    assert!(segments.iter().any(short) && !segments.iter().all(short), "both kinds of piece");
    let steps = ((command.duration() + 1.0) / H).round() as usize;
    let bits = |sim: &Simulation| outputs(sim).into_iter().map(f64::to_bits).collect::<Vec<_>>();
    let mut sim = simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default());
    let mut trajectory = Vec::new();
    // a snapshot with the integrator ahead, per method: (step, snapshot)
    let mut saved: [Option<(usize, Snapshot)>; 2] = [None, None];
    for k in 1..=steps {
        let t = k as f64 * H;
        sim.advance_dense(t).unwrap();
        trajectory.push(bits(&sim));
        // an integrator ahead steps inside the piece of the reported time (none after the last)
        if let Some(ahead) = sim.snapshot().ahead {
            let piece = segments.iter().find(|s| s.start <= t && t < s.end);
            assert!(piece.is_none_or(|s| ahead.t <= s.end), "t = {t} s: a step across a switch");
            let expected = if piece.is_some_and(short) { Method::Dopri5 } else { Method::Dop853 };
            assert_eq!(sim.method(), expected, "t = {t} s");
            saved[sim.method() as usize].get_or_insert((k, sim.snapshot()));
        }
    }
    for (method, entry) in saved.into_iter().enumerate() {
        let (k, snapshot) = entry.unwrap_or_else(|| panic!("no snapshot ahead with method {method}"));
        let mut again = simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default());
        again.restore(&snapshot).unwrap();
        for j in k + 1..=steps {
            again.advance_dense(j as f64 * H).unwrap();
            assert_eq!(bits(&again), trajectory[j - 1], "method {method}: restored at step {k}, step {j}");
        }
    }
}

#[test]
fn a_snapshot_with_an_inconsistent_integrator_step_is_refused() {
    let p = params(0.1 * Params::default().width, 1);
    let command = mirrored_msic(&p, 0.0).command;
    let mut sim = simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default());
    let mut k = 1;
    sim.advance_dense(H).unwrap();
    while sim.snapshot().ahead.is_none() {
        k += 1;
        sim.advance_dense(k as f64 * H).unwrap();
    }
    let good = sim.snapshot();
    type Edit = fn(&mut Snapshot);
    let edits: &[(&str, Edit)] = &[
        ("short dense coefficients", |s| {
            s.ahead.as_mut().unwrap().cont.pop();
        }),
        ("NaN coefficient", |s| s.ahead.as_mut().unwrap().cont[3] = f64::NAN),
        ("step before the time", |s| {
            let a = s.ahead.as_mut().unwrap();
            a.t = s.t - 1e-3;
            a.t_old = a.t - a.h_done;
        }),
        ("zero length", |s| s.ahead.as_mut().unwrap().h_done = 0.0),
        ("length not the ends' difference", |s| s.ahead.as_mut().unwrap().h_done *= 2.0),
        ("negative quadrature", |s| *s.ahead.as_mut().unwrap().y.last_mut().unwrap() = -1.0),
    ];
    for (name, edit) in edits {
        let mut bad = good.clone();
        edit(&mut bad);
        let before = sim.snapshot();
        assert!(sim.restore(&bad).is_err(), "{name}: accepted");
        assert_eq!(sim.snapshot(), before, "{name}: a refused snapshot changes nothing");
    }
    sim.restore(&good).unwrap();
}

#[test]
fn exact_linear_stepping_matches_the_adaptive_integrator_to_1e_10() {
    let tight = Tolerances { rtol: 1e-13, atol: 1e-16 };
    // n = 2: a state of 6, which the stepper's 4-wide loops do not divide
    for n in [1, 2, 3, 5] {
        let p = params(0.1 * Params::default().width, n);
        let msic = plan(&p, &crane::command::DesignSpec::default(), &[]).unwrap().command;
        for (name, command) in [("MSIC", msic), ("TORB", torb(p.distance, p.v_max, p.a_max).unwrap())] {
            let mut exact = simulation(&p, ModelKind::Linear, &command, Tolerances::default());
            assert!(exact.step_linear_exactly(), "n = {n}, {name}: a piecewise-constant command");
            let mut adaptive = simulation(&p, ModelKind::Linear, &command, tight);
            let mut x0 = vec![0.0; 2 * n + 2];
            x0[0] = 0.01;
            x0[1] = 0.002;
            exact.restore(&Snapshot { y: [x0.clone(), vec![0.0]].concat(), ..exact.snapshot() }).unwrap();
            adaptive.restore(&Snapshot { y: [x0, vec![0.0]].concat(), ..adaptive.snapshot() }).unwrap();
            let steps = ((command.duration() + 2.0) / H).round() as usize;
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for k in 1..=steps {
                let t = k as f64 * H;
                exact.advance_dense(t).unwrap();
                adaptive.advance_to(t).unwrap();
                a.push(outputs(&exact));
                b.push(outputs(&adaptive));
            }
            let scale = column_scales(&b);
            for (k, (ra, rb)) in a.iter().zip(&b).enumerate() {
                for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
                    let diff = (x - y).abs() / scale[j];
                    assert!(
                        diff <= 1e-10,
                        "n = {n}, {name}: output {j} at t = {} s: exact {x}, adaptive {y} ({diff:e} of its range)",
                        (k + 1) as f64 * H
                    );
                }
            }
            assert_eq!(exact.step_counts(), (0, 0), "n = {n}, {name}: no integrator step");
        }
    }
}

/// A communication step inside the piece of the last exact step is one exact step with the
/// piece's acceleration, taken without looking the piece up (`advance_dense`); landing on the
/// same times through `advance_to`, which looks every piece up, gives the same bits, also
/// when the communication points do not fall on the switch times (0.7 ms steps cross them)
/// and through the coast after the command's end.
#[test]
fn exact_steps_inside_a_piece_are_the_bits_of_landing_on_each_time() {
    let p = params(0.1 * Params::default().width, 5);
    let command =
        plan(&p, &crane::command::DesignSpec { dtau: 0.10, ..Default::default() }, &[]).unwrap().command;
    for h in [H, 0.7e-3] {
        let mut within = simulation(&p, ModelKind::Linear, &command, Tolerances::default());
        let mut landing = simulation(&p, ModelKind::Linear, &command, Tolerances::default());
        assert!(within.step_linear_exactly() && landing.step_linear_exactly());
        let steps = ((command.duration() + 1.0) / h).round() as usize;
        for k in 1..=steps {
            let t = k as f64 * h;
            within.advance_dense(t).unwrap();
            landing.advance_to(t).unwrap();
            let bits = |sim: &Simulation| {
                let (a, v, x) = sim.jib();
                [outputs(sim), vec![sim.time(), a, v, x]]
                    .concat()
                    .into_iter()
                    .map(f64::to_bits)
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&within), bits(&landing), "h = {h} s, t = {t} s");
        }
    }
}

/// Ψ's window ends at the acceleration stage's last switch time. For n = 2 the Table 1 design
/// gives t_a = m·Δτ an ulp after the sum of its m pieces, and a window that ended there took
/// the cruise piece after it as inside: Ψ came out too large by as much of the cruise as the
/// step after the switch covered (1.6e-7 of it through the dense output, 1.3e-6 in a tight
/// integration's longer steps). The dense output, landing on every point and a tight
/// integration agree to their tolerances for every n up to 6.
#[test]
fn psi_ends_at_the_acceleration_stages_last_switch_for_every_mode_count() {
    let tight = Tolerances { rtol: 1e-13, atol: 1e-16 };
    for n in 1..=6 {
        let p = params(0.1 * Params::default().width, n);
        let command = plan(&p, &crane::command::DesignSpec::default(), &[]).unwrap().command;
        assert!(
            command.switch_times().any(|t| t == command.accel_end()),
            "n = {n}: t_a = {} s is not a switch time",
            command.accel_end()
        );
        let mut dense = simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default());
        let mut landing = simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default());
        let mut reference = simulation(&p, ModelKind::Nonlinear, &command, tight);
        let steps = (command.duration() / H).floor() as usize;
        for k in 1..=steps {
            dense.advance_dense(k as f64 * H).unwrap();
            landing.advance_to(k as f64 * H).unwrap();
        }
        reference.advance_to(steps as f64 * H).unwrap();
        let psi = reference.psi();
        for (name, sim) in [("dense", &dense), ("landing", &landing)] {
            let rel = (sim.psi() - psi).abs() / psi;
            assert!(
                rel <= 1e-9,
                "n = {n}, {name}: Ψ = {} mm, reference {psi} mm ({rel:e} relative)",
                sim.psi()
            );
        }
    }
}

#[test]
fn exact_stepping_is_refused_for_the_nonlinear_model_and_a_smooth_command() {
    let p = params(0.1 * Params::default().width, 1);
    let command = mirrored_msic(&p, 0.0).command;
    assert!(!simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default()).step_linear_exactly());
    let spec =
        crane::command::DesignSpec { command: crane::command::CommandKind::Sine, ..Default::default() };
    let sine = plan(&p, &spec, &[]).unwrap().command;
    assert!(!simulation(&p, ModelKind::Linear, &sine, Tolerances::default()).step_linear_exactly());
}

/// Stepping exactly with a modal decomposition at hand is stepping with the simulation's own:
/// the same bits at every 1 ms point over the whole move when it is the plant's, and one given
/// for another plant (twice the depth) is not taken.
#[test]
fn a_decomposition_at_hand_steps_the_linear_model_as_its_own() {
    let p = params(0.1 * Params::default().width, 5);
    let command =
        plan(&p, &crane::command::DesignSpec { dtau: 0.10, ..Default::default() }, &[]).unwrap().command;
    let new = || simulation(&p, ModelKind::Linear, &command, Tolerances::default());
    let own = plant(&p, ModelKind::Linear);
    let other = plant(&Params { level: 2.0 * p.level, ..p.clone() }, ModelKind::Linear);
    let mut reference = new();
    assert!(reference.step_linear_exactly());
    let mut given = new();
    assert!(given.step_linear_exactly_with(&own, &Modal::new(&own).unwrap()));
    let mut foreign = new();
    assert!(foreign.step_linear_exactly_with(&other, &Modal::new(&other).unwrap()));
    let end = command.duration() + 1.0;
    let bits =
        |s: &Simulation| (s.state().iter().map(|x| x.to_bits()).collect::<Vec<_>>(), s.psi().to_bits());
    for k in 1..=(end / H).round() as usize {
        let t = k as f64 * H;
        for s in [&mut reference, &mut given, &mut foreign] {
            s.advance_dense(t).unwrap();
        }
        assert_eq!(bits(&given), bits(&reference), "t = {t} s: the plant's own decomposition");
        assert_eq!(bits(&foreign), bits(&reference), "t = {t} s: another plant's decomposition");
    }
}

/// The exact stepper steps a length it meets for the first time through the modal coordinates
/// and builds its maps when it meets it again: the two agree to rounding, not bit for bit, so
/// what it has met is part of the state. A snapshot taken with nothing met (at the start),
/// restored after a run, and one taken mid-run, restored into a new simulation, each repeat
/// their future bit for bit.
#[test]
fn a_snapshot_of_the_exact_linear_stepper_repeats_the_same_future_bit_for_bit() {
    let p = params(0.1 * Params::default().width, 5);
    let command =
        plan(&p, &crane::command::DesignSpec { dtau: 0.10, ..Default::default() }, &[]).unwrap().command;
    let new = || {
        let mut sim = simulation(&p, ModelKind::Linear, &command, Tolerances::default());
        assert!(sim.step_linear_exactly());
        sim
    };
    let future = |sim: &mut Simulation, from: usize, steps: usize| -> Vec<u64> {
        (1..=steps)
            .flat_map(|j| {
                sim.advance_dense((from + j) as f64 * H).unwrap();
                outputs(sim).into_iter().map(f64::to_bits).collect::<Vec<_>>()
            })
            .collect()
    };
    let steps = ((command.duration() + 1.0) / H).round() as usize;
    let mut sim = new();
    let start = sim.snapshot();
    let first = future(&mut sim, 0, steps);
    sim.restore(&start).unwrap();
    assert_eq!(future(&mut sim, 0, steps), first, "restored at the start, after the run");

    let mut sim = new();
    let mid = 1234;
    future(&mut sim, 0, mid);
    let saved: Snapshot = postcard::from_bytes(&postcard::to_stdvec(&sim.snapshot()).unwrap()).unwrap();
    let rest = future(&mut sim, mid, steps - mid);
    let mut fresh = new();
    fresh.restore(&saved).unwrap();
    assert_eq!(future(&mut fresh, mid, steps - mid), rest, "restored mid-run into a new simulation");
}

#[test]
fn a_snapshot_with_impossible_exact_step_lengths_is_refused() {
    let p = params(0.1 * Params::default().width, 2);
    let command = mirrored_msic(&p, 0.0).command;
    let mut sim = simulation(&p, ModelKind::Linear, &command, Tolerances::default());
    assert!(sim.step_linear_exactly());
    for k in 1..=50 {
        sim.advance_dense(k as f64 * H).unwrap();
    }
    let good = sim.snapshot();
    assert!(good.exact.unwrap().cached.iter().any(|t| (t - H).abs() < 1e-12), "the step's maps are cached");
    type Edit = fn(&mut Snapshot);
    let edits: &[(&str, Edit)] = &[
        ("negative length", |s| s.exact.as_mut().unwrap().cached[1] = -1e-3),
        ("zero length", |s| s.exact.as_mut().unwrap().once[0] = 0.0),
        ("infinite length", |s| s.exact.as_mut().unwrap().cached[0] = f64::INFINITY),
        ("next place out of range", |s| s.exact.as_mut().unwrap().next_cached = 4),
        ("no lengths", |s| s.exact = None),
    ];
    let bytes = |s: &Snapshot| postcard::to_stdvec(s).unwrap();
    for (name, edit) in edits {
        let mut bad = good.clone();
        edit(&mut bad);
        let before = bytes(&sim.snapshot());
        assert!(sim.restore(&bad).is_err(), "{name}: accepted");
        assert_eq!(bytes(&sim.snapshot()), before, "{name}: a refused snapshot changes nothing");
    }
    sim.restore(&good).unwrap();
    // the nonlinear model's simulation has no exact stepper: lengths in its state are refused
    let mut nonlinear = simulation(&p, ModelKind::Nonlinear, &command, Tolerances::default());
    assert!(nonlinear.restore(&Snapshot { ahead: None, ..good }).is_err());
}

/// A call of the dense path that fails leaves the simulation where the last call reported
/// it, also when that call landed on its time (where the reported state is the
/// integrator's own, not a copy): a held acceleration keeps the pendulum swinging, so a
/// call to t = 1e300 s stops at the step limit.
#[test]
fn a_failed_dense_call_settles_back_to_the_state_last_reported() {
    let p = params(0.1 * Params::default().width, 1);
    let pl = plant(&p, ModelKind::Nonlinear);
    let x0 = vec![0.0; pl.state_len()];
    let drive = Drive::Hold { accel: 0.1, since: 0.0, x: 0.0, v: 0.0 };
    let mut sim = Simulation::new(pl, drive, &x0, Tolerances::default()).unwrap();
    // landed on 0.5 s (advance_to lands), then ahead of 0.75 s (the dense path)
    for (t, lands) in [(0.5, true), (0.75, false)] {
        if lands {
            sim.advance_to(t).unwrap();
        } else {
            sim.advance_dense(t).unwrap();
        }
        let before = sim.snapshot();
        assert!(before.y[0] > 0.0, "t = {t} s: the pendulum swings ({:?})", before.y);
        assert!(sim.advance_dense(1e300).is_err(), "t = {t} s: the call to 1e300 s returned");
        let after = sim.snapshot();
        assert_eq!(after.t, t);
        let bits = |y: &[f64]| y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&after.y), bits(&before.y), "t = {t} s: the state after the failed call");
        assert_eq!(sim.state(), &before.y[..before.y.len() - 1]);
    }
}
