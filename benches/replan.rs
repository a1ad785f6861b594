//! Speed of one re-plan from a moving state: the linear model's state one second into
//! Table 1's MSIC move (n = 1, 3, 5 modes), re-planned to a new target 1.0 m away from
//! the start, on the 0.01 s grid (bisection on the length, one linear program per length);
//! a correction of each of those plans a second later (re-planned to the same target from its
//! own state, searched from the steps it has left); and n = 1 robust over five depths h
//! (1 ± 0.3) (a cone program per length).

use crane::command::{
    DesignSpec, ReplanSpec, RobustReplan, StartState, correction, linear_state_at, plan, replan, replan_with,
};
use crane::model::{Equivalent, ModelKind, Params, Plant};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn moving_state(p: &Params, t: f64) -> StartState {
    let msic = plan(p, &DesignSpec::default(), &[]).unwrap().command;
    let plant = Plant::new(Equivalent::new(p), ModelKind::Linear);
    let modes = linear_state_at(&plant, &msic, &vec![0.0; plant.state_len()], t);
    let (v, x) = msic.kinematics(t);
    StartState { time: t, x, v, modes }
}

fn replan_moving(c: &mut Criterion) {
    let mut g = c.benchmark_group("replan_moving");
    g.sample_size(10);
    for n in [1, 3, 5] {
        let p = Params { n_modes: n, ..Params::default() };
        let start = moving_state(&p, 1.0);
        let r = replan(&p, 0.01, &start, 1.0).unwrap();
        eprintln!(
            "n = {n}: N = {} steps ({} s), {} programs, {} iterations",
            r.steps,
            r.steps as f64 * 0.01,
            r.solves,
            r.iterations
        );
        g.bench_function(format!("n={n}"), |b| b.iter(|| replan(&p, 0.01, black_box(&start), 1.0).unwrap()));
    }
    // a correction: the plan above, re-planned to the same target from its own state 1 s
    // later (the search starts from the steps it has left)
    for n in [1, 3, 5] {
        let p = Params { n_modes: n, ..Params::default() };
        let r = replan(&p, 0.01, &moving_state(&p, 1.0), 1.0).unwrap();
        let plant = Plant::new(Equivalent::new(&p), ModelKind::Linear);
        let modes = linear_state_at(&plant, &r.command, &r.start.modes, 1.0);
        let (_, v, x) = r.kinematics(r.start.time + 1.0);
        let later = StartState { time: r.start.time + 1.0, x, v, modes };
        let spec = ReplanSpec::on_grid(0.01);
        let c = correction(&p, &spec, &later, 1.0, r.arrival()).unwrap();
        eprintln!("correction n = {n}: N = {} steps, {} programs", c.steps, c.solves);
        g.bench_function(format!("correction n={n}"), |b| {
            b.iter(|| correction(&p, &spec, black_box(&later), 1.0, r.arrival()).unwrap())
        });
    }
    // robust: 5 depths h (1 ± 0.3), each within 5 % of TORB's residual
    let p = Params::default();
    let start = moving_state(&p, 1.0);
    let spec = ReplanSpec {
        robust: Some(RobustReplan { eps_h: 0.3, eps_a: 0.0, samples: 5, tol: 0.05 }),
        ..ReplanSpec::on_grid(0.01)
    };
    let r = replan_with(&p, &spec, &start, 1.0).unwrap();
    eprintln!("robust n = 1: N = {} steps, {} programs", r.steps, r.solves);
    g.bench_function("robust n=1", |b| b.iter(|| replan_with(&p, &spec, black_box(&start), 1.0).unwrap()));
    g.finish();
}

criterion_group!(benches, replan_moving);
criterion_main!(benches);
