//! Dormand–Prince 5(4) against DOP853 at rtol = 1e-9 on the n = 1, 5 and 30 MSIC maneuvers
//! (Δτ = 0.24, 0.10, 0.03 s) of the nonlinear plant over T + 5 s, and on TORB shaped by a
//! two-hump EI shaper on all six coupled modes of n = 5 (pieces of milliseconds), stopping at every switch time: the
//! time per run (criterion), and printed once per case the accepted and rejected steps, the
//! right-hand-side evaluations and the largest error of the final state against a reference
//! at rtol = 1e-13 (DOP853; Dormand–Prince 5(4) at 1e-13 agrees with it, also printed),
//! relative to the largest |component|. `simulation` is what [`crane::sim::Simulation`]
//! does: DOP853 at a quarter of the tolerances on pieces of 10 ms or more, Dormand–Prince
//! 5(4) on shorter ones ([`Solvers`]).

use crane::command::{Command, DesignSpec, Mode, ShaperKind, multi_mode_shaper, plan, shaped_torb};
use crane::model::{Equivalent, Modal, ModelKind, Params, Plant};
use crane::sim::{Dop853, Dopri5, Method as Choice, SimError, Solvers, Tolerances};
use criterion::{Criterion, criterion_group, criterion_main};
use std::cell::Cell;

/// The two integrators, and the simulation's choice per piece, behind one driver.
enum Method {
    Dopri5(Dopri5),
    Dop853(Dop853),
    Simulation(Box<Solvers>),
}

impl Method {
    fn new(which: &str, dim: usize, tol: Tolerances) -> Method {
        match which {
            "dopri5" => Method::Dopri5(Dopri5::new(dim, dim, tol)),
            "dop853" => Method::Dop853(Dop853::new(dim, dim, tol)),
            _ => Method::Simulation(Box::new(Solvers::new(dim, dim, tol))),
        }
    }
    fn restart(&mut self) {
        match self {
            Method::Dopri5(m) => m.restart(),
            Method::Dop853(m) => m.restart(),
            Method::Simulation(m) => m.restart(),
        }
    }
    /// A new piece `length` seconds long begins.
    fn piece(&mut self, length: f64) {
        if let Method::Simulation(m) = self {
            m.select(Choice::for_piece(length));
        }
        self.restart();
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
            Method::Simulation(m) => m.step(f, t, y, stop, f64::INFINITY),
        }
    }
    fn counts(&self) -> (u64, u64) {
        match self {
            Method::Dopri5(m) => (m.accepted, m.rejected),
            Method::Dop853(m) => (m.accepted, m.rejected),
            Method::Simulation(m) => m.counts(),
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
        let segments = command.segments();
        let k = segments.partition_point(|s| s.end <= t);
        let length = segments.get(k).map_or(f64::INFINITY, |s| s.end - s.start);
        let stop = end.min(t_end);
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
            evaluations.set(evaluations.get() + 1);
            plant.rhs(y, shape.map_or(0.0, |s| s.accel(t)), dy);
        };
        m.piece(length);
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
    let cases: Vec<(String, Params, Command)> = [(1, 0.24), (5, 0.10), (30, 0.03)]
        .into_iter()
        .map(|(n, dtau)| {
            let p = Params { n_modes: n, ..Params::default() };
            let command = plan(&p, &DesignSpec { dtau, ..DesignSpec::default() }, &[]).unwrap().command;
            (format!("{n} (MSIC, Δτ = {dtau} s)"), p, command)
        })
        .chain(std::iter::once({
            let p = Params { n_modes: 5, ..Params::default() };
            let linear = Plant::new(Equivalent::new(&p), ModelKind::Linear);
            let modes = Mode::coupled(&Modal::new(&linear).unwrap());
            let ei2 = multi_mode_shaper(ShaperKind::Ei2, &modes, 0.05).unwrap();
            let command = shaped_torb(&ei2, p.distance, p.v_max, p.a_max).unwrap();
            (
                format!("5 (TORB shaped by 2-hump EI on 6 modes, {} pieces)", command.segments().len()),
                p,
                command,
            )
        }))
        .collect();
    for (n, p, command) in cases {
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
        for which in ["dopri5", "dop853", "simulation"] {
            let (y, (acc, rej), evals) = run(which, &plant, &command, t_end, tol);
            eprintln!("| {n} | {which} | {acc} | {rej} | {evals} | {:.1e} |", error(&y));
            let name =
                n.split(' ').next().unwrap_or("?").to_string() + if n.contains("EI") { "_ei2" } else { "" };
            g.bench_function(format!("n={name}/{which}"), |b| {
                b.iter(|| run(which, &plant, &command, t_end, tol))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, integrators);
criterion_main!(benches);
