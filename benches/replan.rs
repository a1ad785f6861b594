//! Speed of one re-plan from a moving state: the linear model's state one second into
//! Table 1's MSIC move (n = 1, 3, 5 modes), re-planned to a new target 1.0 m away from
//! the start, on the 0.01 s grid (bisection on the length, one linear program per length).

use crane::command::{DesignSpec, StartState, linear_state_at, plan, replan};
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
    g.finish();
}

criterion_group!(benches, replan_moving);
criterion_main!(benches);
