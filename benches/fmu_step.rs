//! Cost of one fmi2DoStep through the C ABI, in process, at a 1 ms communication step:
//! the instance is created and initialized with fmi2Instantiate … fmi2ExitInitializationMode
//! exactly as an importer does, then every iteration is one fmi2DoStep plus the fmi2GetReal
//! of the outputs an importer records. The maneuver (6 s: command and coast) is replayed from
//! an fmi2FMUstate saved at t = 0 each time it ends, so the mix of steps is that of a run.
//!
//! A second group runs one whole maneuver per iteration: the n = 5 MSIC command with
//! Δτ = 0.10 s over T + 5 s = 8.3 s, 8300 fmi2DoStep + fmi2GetReal at 1 ms from a state saved
//! at t = 0, for `model = nonlinear` and `model = linear`.
//!
//! A third group times a linear unit's start: its initialization, and its first three steps.
//!
//! `cargo bench --bench fmu_step`; per-step medians are in the report as `time`.

#[path = "../tests/common/logged.rs"]
mod logged;

use crane::fmi::abi::*;
use crane::fmi::c_types::*;
use crane::fmi::variables::reference_of;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const H: f64 = 1e-3;
const STEPS_PER_RUN: usize = 6000;

struct Unit {
    /// The instance, freed when the unit is dropped (after its saved state).
    f: logged::Logged,
    start: fmi2FMUstate,
    k: usize,
    outputs: Vec<fmi2ValueReference>,
    values: Vec<f64>,
}

impl Unit {
    fn new(n_modes: i32) -> Unit {
        let f = logged::Logged::initialized(&[("n_modes", n_modes)], 0.0, None);
        let c = f.c;
        let vr = |n: &str| reference_of(n).unwrap();
        let mut start = std::ptr::null_mut();
        // SAFETY: `start` is a writable local fmi2FMUstate holding NULL (so the unit makes a new state);
        // `c` is the live instance `f` owns.
        assert_eq!(unsafe { fmi2GetFMUstate(c, &mut start) }, fmi2OK);
        let outputs: Vec<u32> =
            ["x", "v", "u_acc", "theta", "theta_dot", "delta", "F_wall", "vib_amp", "psi"].map(vr).to_vec();
        let values = vec![0.0; outputs.len()];
        Unit { f, start, k: 0, outputs, values }
    }

    fn step(&mut self) {
        if self.k == STEPS_PER_RUN {
            assert_eq!(fmi2SetFMUstate(self.f.c, self.start), fmi2OK);
            self.k = 0;
        }
        let t = self.k as f64 * H;
        assert_eq!(fmi2DoStep(self.f.c, black_box(t), H, fmi2True), fmi2OK);
        // SAFETY: `outputs` and `values` are the unit's vectors of the same length (nine), alive across the
        // call; `self.f.c` is the live instance this Unit owns.
        let s = unsafe {
            fmi2GetReal(self.f.c, self.outputs.as_ptr(), self.outputs.len(), self.values.as_mut_ptr())
        };
        assert_eq!(s, fmi2OK);
        black_box(&self.values);
        self.k += 1;
    }
}

impl Drop for Unit {
    fn drop(&mut self) {
        // SAFETY: `self.start` is the state fmi2GetFMUstate made for `self.f.c` in Unit::new, freed only
        // here, before the Logged frees the instance.
        unsafe { fmi2FreeFMUstate(self.f.c, &mut self.start) };
    }
}

fn do_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("fmi2DoStep_1ms");
    for n in [1, 5, 30] {
        let mut unit = Unit::new(n);
        g.bench_function(format!("n_modes={n}"), |b| b.iter(|| unit.step()));
    }
    g.finish();
}

/// One instance of `n_modes = 5`, `dtau = 0.10` s and the given `model` (1 nonlinear, 2
/// linear), initialized, with its state at t = 0 saved; the maneuver's `T` [s].
fn maneuver_unit(model: i32) -> (logged::Logged, fmi2FMUstate, f64) {
    let f = logged::Logged::new();
    assert_eq!(f.set_integer("n_modes", 5), fmi2OK);
    assert_eq!(f.set_integer("model", model), fmi2OK);
    assert_eq!(f.set_real("dtau", 0.10), fmi2OK);
    assert_eq!(f.initialize(), fmi2OK, "{}", f.last_error());
    let c = f.c;
    let mut start = std::ptr::null_mut();
    // SAFETY: `start` is a writable local fmi2FMUstate holding NULL (so the unit makes a new state); `c` is
    // the live instance `f` owns.
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut start) }, fmi2OK);
    let t_vr = reference_of("T").unwrap();
    let mut duration = 0.0;
    // SAFETY: `t_vr` is one reference and `duration` one writable f64 for `nvr` = 1; `c` is the live
    // instance `f` owns.
    assert_eq!(unsafe { fmi2GetReal(c, &t_vr, 1, &mut duration) }, fmi2OK);
    (f, start, duration)
}

fn maneuver(c: &mut Criterion) {
    let mut g = c.benchmark_group("maneuver_n5_dtau0.10_8.3s_1ms");
    g.sample_size(30);
    for (name, model) in [("nonlinear", 1), ("linear", 2)] {
        let (f, start, duration) = maneuver_unit(model);
        let unit = f.c;
        let steps = ((duration + 5.0) / H).round() as usize;
        assert_eq!(steps, 8300, "T = {duration} s");
        let vr = |n: &str| reference_of(n).unwrap();
        let outputs: Vec<u32> =
            ["x", "v", "u_acc", "theta", "theta_dot", "delta", "F_wall", "vib_amp", "psi"].map(vr).to_vec();
        let mut values = vec![0.0; outputs.len()];
        g.bench_function(name, |b| {
            b.iter(|| {
                assert_eq!(fmi2SetFMUstate(unit, start), fmi2OK);
                for k in 0..steps {
                    assert_eq!(fmi2DoStep(unit, k as f64 * H, H, fmi2True), fmi2OK);
                    let s =
                        // SAFETY: `outputs` and `values` have the same length (nine) and outlive the bench;
                        // `unit` is the live instance `f` owns for the whole group.
                        unsafe { fmi2GetReal(unit, outputs.as_ptr(), outputs.len(), values.as_mut_ptr()) };
                    assert_eq!(s, fmi2OK);
                }
                black_box(values[0])
            })
        });
    }
    g.finish();
}

/// An instance of `model = linear` with `n_modes = n`, initialized.
fn linear_unit(n: i32) -> logged::Logged {
    logged::Logged::initialized(&[("n_modes", n), ("model", 2)], 0.0, None)
}

/// The start of a linear unit, which a sweep through the unit pays once per case: fmi2Instantiate
/// … fmi2ExitInitializationMode (the design and the modal decompositions), and apart from it
/// the first three 1 ms steps (the length met the first time steps through the modal
/// coordinates, the second time builds its maps, the third steps by them), for n = 1, 5, 30.
fn linear_start(c: &mut Criterion) {
    let mut g = c.benchmark_group("linear_unit_start");
    g.sample_size(20);
    for n in [1, 5, 30] {
        g.bench_function(format!("initialize/n_modes={n}"), |b| b.iter_with_large_drop(|| linear_unit(n)));
        g.bench_function(format!("first_3_steps/n_modes={n}"), |b| {
            b.iter_batched(
                || linear_unit(n),
                |f| {
                    for k in 0..3 {
                        assert_eq!(fmi2DoStep(f.c, k as f64 * H, H, fmi2True), fmi2OK);
                    }
                    f
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, do_step, maneuver, linear_start);
criterion_main!(benches);
