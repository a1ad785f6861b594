//! Dormand–Prince 5(4) against DOP853 at rtol = 1e-9 on the n = 1, 5 and 30 MSIC maneuvers
//! (Δτ = 0.24, 0.10, 0.03 s) of the nonlinear plant over T + 5 s, stopping at every switch
//! time: the time per run (criterion), and printed once per case the accepted and rejected
//! steps, the right-hand-side evaluations and the largest error of the final state against
//! a reference at rtol = 1e-13 (DOP853; Dormand–Prince 5(4) at 1e-13 agrees with it, also
//! printed), relative to the largest |component|.

use crane::command::{Command, DesignSpec, plan};
use crane::model::{Equivalent, ModelKind, Params, Plant};
use crane::sim::{Dop853, Dopri5, SimError, Tolerances};
use criterion::{Criterion, criterion_group, criterion_main};
use std::cell::Cell;

/// The two integrators behind one driver.
enum Method {
    Dopri5(Dopri5),
    Dop853(Dop853),
}

impl Method {
    fn new(which: &str, dim: usize, tol: Tolerances) -> Method {
        match which {
            "dopri5" => Method::Dopri5(Dopri5::new(dim, dim, tol)),
            _ => Method::Dop853(Dop853::new(dim, dim, tol)),
        }
    }
    fn restart(&mut self) {
        match self {
            Method::Dopri5(m) => m.restart(),
            Method::Dop853(m) => m.restart(),
        }
    }
    fn step<F: FnMut(f64, &[f64], &mut [f64])>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        stop: f64,
    ) -> Result<f64, SimError> {
        match self {
            Method::Dopri5(m) => m.step(f, t, y, stop),
            Method::Dop853(m) => m.step(f, t, y, stop),
        }
    }
    fn counts(&self) -> (u64, u64) {
        match self {
            Method::Dopri5(m) => (m.accepted, m.rejected),
            Method::Dop853(m) => (m.accepted, m.rejected),
        }
    }
}

/// Runs the plant from rest over `[0, t_end]`, a stop at every switch time; returns the final
/// state, (accepted, rejected) steps and right-hand-side evaluations.
fn run(
    which: &str,
    plant: &Plant,
    command: &Command,
    t_end: f64,
    tol: Tolerances,
) -> (Vec<f64>, (u64, u64), u64) {
    let dim = plant.state_len();
    let mut m = Method::new(which, dim, tol);
    let mut y = vec![0.0; dim];
    let mut t = 0.0;
    let evaluations = Cell::new(0u64);
    while t < t_end {
        let (end, shape) = command.piece_at(t);
        let stop = end.min(t_end);
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
            evaluations.set(evaluations.get() + 1);
            plant.rhs(y, shape.map_or(0.0, |s| s.accel(t)), dy);
        };
        m.restart();
        while t < stop {
            t = m.step(&mut f, t, &mut y, stop).unwrap();
        }
    }
    (y, m.counts(), evaluations.get())
}

fn integrators(c: &mut Criterion) {
    let mut g = c.benchmark_group("integrators_rtol1e-9");
    g.sample_size(20);
    let tol = Tolerances::default();
    let reference_tol = Tolerances { rtol: 1e-13, atol: 1e-16 };
    eprintln!("| n | method | accepted | rejected | RHS evaluations | error vs rtol 1e-13 |");
    eprintln!("|---|---|---|---|---|---|");
    for (n, dtau) in [(1, 0.24), (5, 0.10), (30, 0.03)] {
        let p = Params { n_modes: n, ..Params::default() };
        let command = plan(&p, &DesignSpec { dtau, ..DesignSpec::default() }, &[]).unwrap().command;
        let t_end = command.duration() + 5.0;
        let plant = Plant::new(Equivalent::new(&p), ModelKind::Nonlinear);
        let (reference, _, _) = run("dop853", &plant, &command, t_end, reference_tol);
        let (reference5, _, _) = run("dopri5", &plant, &command, t_end, reference_tol);
        let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let error =
            |y: &[f64]| y.iter().zip(&reference).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
        eprintln!(
            "| {n} | references (DOP853 vs Dormand–Prince 5(4), both at 1e-13) | | | | {:.1e} |",
            error(&reference5)
        );
        for which in ["dopri5", "dop853"] {
            let (y, (acc, rej), evals) = run(which, &plant, &command, t_end, tol);
            eprintln!("| {n} | {which} | {acc} | {rej} | {evals} | {:.1e} |", error(&y));
            g.bench_function(format!("n={n}/{which}"), |b| {
                b.iter(|| run(which, &plant, &command, t_end, tol))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, integrators);
criterion_main!(benches);
