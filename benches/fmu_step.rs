//! Cost of one fmi2DoStep through the C ABI, in process, at a 1 ms communication step:
//! the instance is created and initialized with fmi2Instantiate … fmi2ExitInitializationMode
//! exactly as an importer does, then every iteration is one fmi2DoStep plus the fmi2GetReal
//! of the outputs an importer records. The maneuver (6 s: command and coast) is replayed from
//! an fmi2FMUstate saved at t = 0 each time it ends, so the mix of steps is that of a run.
//!
//! `cargo bench --bench fmu_step`; per-step medians are in the report as `time`.

#[path = "../tests/common/logged.rs"]
mod logged;

use crane::fmi::abi::*;
use crane::fmi::c_types::*;
use crane::fmi::variables::reference_of;
use criterion::{Criterion, criterion_group, criterion_main};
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

criterion_group!(benches, do_step);
criterion_main!(benches);
