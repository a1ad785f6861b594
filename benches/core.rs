//! Speed of the core: the MSIC design solve, the smallest-Δτ scan, a full
//! nonlinear simulation with 1 ms output, and a sensitivity sweep on all cores
//! (throughput in runs per second: each run designs nothing new, simulates one
//! command on one plant to its end and reads its residual), and the robust
//! command's cone program and its fastest-t_a search.

use crane::command::{Decel, DesignSpec, Limits, MsicDesigner, ShaperKind, plan};
use crane::model::{Equivalent, ModelKind, Params, Plant};
use crane::sim::{Drive, Simulation, Tolerances};
use crane::study::{Progress, Varied, sensitivity};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn params(n: usize) -> Params {
    Params { n_modes: n, ..Params::default() }
}

fn limits(p: &Params) -> Limits {
    Limits { distance: p.distance, v_max: p.v_max, a_max: p.a_max, decel: Decel::Negated }
}

fn design_solve(c: &mut Criterion) {
    let mut g = c.benchmark_group("msic_design_solve");
    for (n, dtau) in [(1, 0.24), (5, 0.10), (30, 0.03)] {
        let p = params(n);
        let designer = MsicDesigner::new(&Plant::new(Equivalent::new(&p), ModelKind::Linear)).unwrap();
        g.bench_function(format!("n={n}"), |b| b.iter(|| designer.design(black_box(dtau), p.v_max).unwrap()));
    }
    g.finish();
}

fn smallest_dtau_scan(c: &mut Criterion) {
    // The whole scan from the parameters: equivalent model, decomposition, scan.
    let mut g = c.benchmark_group("smallest_dtau_scan");
    for n in [1, 5, 30] {
        let p = params(n);
        g.bench_function(format!("n={n}"), |b| {
            b.iter(|| {
                let designer =
                    MsicDesigner::new(&Plant::new(Equivalent::new(&p), ModelKind::Linear)).unwrap();
                let l = limits(&p);
                designer.smallest_feasible(0.01, designer.scan_bound(&l), &l).unwrap()
            })
        });
    }
    g.finish();
}

fn nonlinear_simulation(c: &mut Criterion) {
    let p = params(5);
    let spec = DesignSpec { dtau: 0.10, ..DesignSpec::default() };
    let command = plan(&p, &spec, &[]).unwrap().command;
    let t_end = command.duration() + 5.0;
    let plant = Plant::new(Equivalent::new(&p), ModelKind::Nonlinear);
    let x0 = vec![0.0; plant.state_len()];
    c.bench_function("nonlinear_sim_n5_dtau0.10_1ms", |b| {
        b.iter(|| {
            let mut sim =
                Simulation::new(plant.clone(), Drive::Command(command.clone()), &x0, Tolerances::default())
                    .unwrap();
            sim.sample(t_end, 1e-3).unwrap()
        })
    });
}

/// The Fig. 13 sweep of one depth: 25 ratios, three MSIC lengths and ZV, plus TORB on each plant.
fn sensitivity_sweep(c: &mut Criterion) {
    let ratios: Vec<f64> = (0..=24).map(|k| 0.7 + 0.025 * k as f64).collect();
    let mut g = c.benchmark_group("sensitivity_sweep");
    g.sample_size(10);
    for n in [1, 5] {
        let p = Params { n_modes: n, ..Params::default() };
        let smallest = plan(&p, &DesignSpec::default(), &[]).unwrap().dtau;
        let mut cases: Vec<(String, DesignSpec)> = [1.0, 1.25, 1.5]
            .iter()
            .map(|f| {
                let dtau = (f * smallest * 100.0_f64).round() / 100.0;
                (format!("MSIC {dtau}"), DesignSpec { dtau, ..DesignSpec::default() })
            })
            .collect();
        cases.push((
            "ZV".into(),
            DesignSpec {
                command: crane::command::CommandKind::Shaped(ShaperKind::Zv),
                ..DesignSpec::default()
            },
        ));
        let runs = (cases.len() + 1) * ratios.len();
        g.throughput(Throughput::Elements(runs as u64));
        g.bench_function(format!("n={n}_{runs}_runs"), |b| {
            b.iter(|| {
                sensitivity(&p, Varied::Level, &ratios, &cases, ModelKind::Nonlinear, Progress::Hidden)
                    .unwrap()
            })
        });
    }
    g.finish();
}

/// The whole Fig. 13 study as `scripts/sensitivity.rhai` runs it (without its plots and
/// tables): depths h/W = 0.1, 0.2, 0.4, the depth and the cable length varied over 25 ratios
/// 0.7…1.3, MSIC on n = 1, 3, 5 design modes at 1, 1.25, 1.5 times the smallest feasible Δτ
/// and the six standard shapers, plus TORB on every plant: 4 500 runs.
fn fig13_study(c: &mut Criterion) {
    use crane::command::CommandKind;
    let ratios: Vec<f64> = (0..=24).map(|k| 0.7 + 0.6 * k as f64 / 24.0).collect();
    let shapers = [
        CommandKind::Shaped(ShaperKind::Zv),
        CommandKind::Shaped(ShaperKind::Zvd),
        CommandKind::Shaped(ShaperKind::Zvdd),
        CommandKind::Shaped(ShaperKind::Ei),
        CommandKind::Shaped(ShaperKind::Ei2),
        CommandKind::Shaped(ShaperKind::Mzv),
    ];
    let mut g = c.benchmark_group("fig13_study");
    g.sample_size(10);
    g.throughput(Throughput::Elements(4500));
    g.bench_function("4500_runs", |b| {
        b.iter(|| {
            let mut runs = 0;
            for hw in [0.1, 0.2, 0.4] {
                for varied in [Varied::Level, Varied::Cable] {
                    let base = Params { level: hw * 0.25, ..Params::default() };
                    for n in [1, 3, 5] {
                        let smallest =
                            plan(&Params { n_modes: n, ..base.clone() }, &DesignSpec::default(), &[])
                                .unwrap()
                                .dtau;
                        let mut cases: Vec<(String, DesignSpec)> = [1.0, 1.25, 1.5]
                            .iter()
                            .map(|f| {
                                let dtau = (f * smallest * 100.0_f64).round() / 100.0;
                                (
                                    format!("MSIC {dtau}"),
                                    DesignSpec { dtau, n_design: n, ..DesignSpec::default() },
                                )
                            })
                            .collect();
                        cases.extend(shapers.iter().map(|&command| {
                            (
                                format!("{command:?}"),
                                DesignSpec { command, n_design: n, ..DesignSpec::default() },
                            )
                        }));
                        let curves = sensitivity(
                            &base,
                            varied,
                            &ratios,
                            &cases,
                            ModelKind::Nonlinear,
                            Progress::Hidden,
                        )
                        .unwrap();
                        runs += (curves.len() + 1) * ratios.len();
                    }
                }
            }
            assert_eq!(runs, 4500);
            runs
        })
    });
    g.finish();
}

/// One robust cone program (t_a = 1.95 s, 7 sampled depths) for n = 1 and 5, and the
/// fastest-t_a search (bisection over the cone programs) for n = 1.
fn robust_design(c: &mut Criterion) {
    use crane::command::{RobustSpec, robust};
    let mut g = c.benchmark_group("robust");
    g.sample_size(10);
    for n in [1, 5] {
        let p = Params { n_modes: n, ..Params::default() };
        let spec = RobustSpec { t_a_target: 1.95, ..RobustSpec::default() };
        g.bench_function(format!("solve_n={n}_t_a=1.95_7_samples"), |b| {
            b.iter(|| robust(&p, &spec).unwrap())
        });
    }
    let p = Params::default();
    g.bench_function("fastest_search_n=1", |b| b.iter(|| robust(&p, &RobustSpec::default()).unwrap()));
    g.finish();
}

criterion_group!(
    benches,
    design_solve,
    smallest_dtau_scan,
    nonlinear_simulation,
    sensitivity_sweep,
    fig13_study,
    robust_design
);
criterion_main!(benches);
