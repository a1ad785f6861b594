//! Loads the packaged `crane.fmu` with the `fmi` crate (an importer written by others) and
//! checks MODEL.md's Table 2 row (h = 0.025, dtau = 0.24 s, mirrored deceleration) against
//! the library called directly: the amplitudes A[k], T, Ψ and the final state.
//!
//! The test packages the FMU itself, with `crane::package::write_fmu`, from the cdylib that
//! Cargo builds next to this test executable (`target/<profile>/deps/libcrane.so`, built by
//! the same `cargo test` because the library's crate types include `cdylib`); so a plain
//! `cargo test` in a fresh clone needs no earlier `cargo build`.

use crane::command::{Decel, DesignSpec, plan};
use crane::model::{Equivalent, ModelKind, Params, Plant};
use crane::sim::{Drive, Simulation, Tolerances};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::schema::traits::DefaultExperiment;
use fmi::traits::{FmiImport, FmiStatus};
use std::path::PathBuf;
use std::sync::OnceLock;

/// Packages the FMU once per test process (the tests run in parallel and share it).
fn package() -> &'static PathBuf {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let library = crane::package::library_next_to_executable().expect("the cdylib is built");
        // target/<profile>/fmu-import/crane.fmu, overwritten by every run
        let fmu = library.parent().and_then(|d| d.parent()).unwrap_or(&library).join("fmu-import/crane.fmu");
        crane::package::write_fmu(
            &fmu,
            &[crane::package::Binary { platform: crane::package::Platform::Linux64, path: library }],
        )
        .expect("packaging");
        fmu
    })
}

struct Unit {
    import: Fmi2Import,
    inst: InstanceCS,
}

impl Unit {
    fn new() -> Unit {
        let import: Fmi2Import = fmi::import::from_path(package()).expect("the fmi crate reads crane.fmu");
        let inst = import.instantiate_cs("table2", false, true).expect("instantiate");
        Unit { import, inst }
    }

    fn vr(&self, name: &str) -> u32 {
        self.import
            .model_description()
            .model_variable_by_name(name)
            .unwrap_or_else(|_| panic!("no variable {name}"))
            .value_reference
    }

    fn real(&mut self, name: &str) -> f64 {
        let mut v = [0.0];
        let vr = self.vr(name);
        self.inst.get_real(&[vr], &mut v).expect(name);
        v[0]
    }

    fn reals(&mut self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| self.vr(n)).collect();
        let mut v = vec![0.0; vrs.len()];
        self.inst.get_real(&vrs, &mut v).expect("get_real");
        v
    }
}

const SIGNALS: [&str; 9] = ["x", "v", "u_acc", "theta", "theta_dot", "q[1]", "q_dot[1]", "delta", "psi"];

#[test]
fn table_2_row_through_the_packaged_fmu_matches_the_library() {
    let mut u = Unit::new();
    let md = u.import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    assert!(md.co_simulation.is_some());
    let step = md.step_size().unwrap_or(1e-3);
    let stop = md.stop_time().expect("DefaultExperiment stopTime");
    assert_eq!((step, stop), (1e-3, 6.0));

    Common::set_debug_logging(&mut u.inst, true, &[]).expect("debug logging");
    let (h, dtau) = (u.vr("h"), u.vr("dtau"));
    u.inst.set_real(&[h, dtau], &[0.025, 0.24]).expect("set h, dtau");
    let decel = u.vr("decel");
    u.inst.set_integer(&[decel], &[2]).expect("set decel = mirrored");
    Common::setup_experiment(&mut u.inst, None, 0.0, Some(stop)).expect("setup");
    Common::enter_initialization_mode(&mut u.inst).expect("enter initialization");
    Common::exit_initialization_mode(&mut u.inst).expect("exit initialization");

    // The library, called directly.
    let p = Params { level: 0.025, ..Params::default() };
    let spec = DesignSpec { dtau: 0.24, decel: Decel::Mirrored, ..DesignSpec::default() };
    let x0 = [0.0; 4];
    let design = plan(&p, &spec, &x0).expect("design");
    let steps = u.vr("steps");
    let mut m = [0];
    u.inst.get_integer(&[steps], &mut m).expect("steps");
    assert_eq!(m[0] as usize, design.amplitudes.len());
    for (k, a) in design.amplitudes.iter().enumerate() {
        assert_eq!(u.real(&format!("A[{}]", k + 1)), *a, "A[{}]", k + 1);
    }
    let spec_row = [0.6544, -0.4807, 0.8958, -0.4412, 0.6218];
    for (a, b) in design.amplitudes.iter().zip(spec_row) {
        assert!((a - b).abs() <= 1e-4, "{a} vs MODEL.md {b}");
    }
    assert_eq!(u.real("T"), design.command.duration());
    assert!((u.real("T") - 3.19).abs() <= 0.01);
    assert_eq!(u.real("t_a"), design.command.accel_end());

    let plant = Plant::new(Equivalent::new(&p), ModelKind::Nonlinear);
    let mut sim = Simulation::new(plant, Drive::Command(design.command.clone()), &x0, Tolerances::default())
        .expect("simulation");
    let n = (stop / step).round() as usize;
    for k in 0..n {
        let t = k as f64 * step;
        u.inst.do_step(t, step, true).expect("do_step");
        // a designed command: fmi2DoStep reads the state from the dense output
        sim.advance_dense(t + step).expect("library step");
    }
    let fmu = u.reals(&SIGNALS);
    let (acc, vel, pos) = sim.jib();
    let s = sim.state();
    let lib = [pos, vel, acc, s[0], s[2], s[1], s[3], s[1], sim.psi()];
    for ((name, a), b) in SIGNALS.iter().zip(&fmu).zip(lib) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{name}: FMU {a}, library {b}");
    }
    assert!((fmu[0] - 0.6).abs() < 1e-9, "the jib ends at x = d");
    assert!((fmu[8] - 3.53).abs() <= 0.05 * 3.53, "psi = {} mm, MODEL.md 3.53", fmu[8]);
    Common::terminate(&mut u.inst).expect("terminate");
}

#[test]
fn serialized_state_through_the_fmi_crate_restores_bit_for_bit() {
    let mut u = Unit::new();
    let n_modes = u.vr("n_modes");
    u.inst.set_integer(&[n_modes], &[2]).expect("n_modes");
    Common::setup_experiment(&mut u.inst, None, 0.0, None).expect("setup");
    Common::enter_initialization_mode(&mut u.inst).expect("enter");
    Common::exit_initialization_mode(&mut u.inst).expect("exit");
    for k in 0..800 {
        u.inst.do_step(k as f64 * 1e-3, 1e-3, true).expect("step");
    }
    let state = u.inst.get_fmu_state().expect("get state");
    let bytes = u.inst.serialize_fmu_state(&state).expect("serialize");
    let run = |u: &mut Unit| {
        (800..1400)
            .map(|k| {
                u.inst.do_step(k as f64 * 1e-3, 1e-3, true).expect("step");
                u.reals(&SIGNALS).iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            })
            .collect::<Vec<_>>()
    };
    let first = run(&mut u);
    let restored = u.inst.deserialize_fmu_state(&bytes).expect("deserialize");
    u.inst.set_fmu_state(&restored).ok().expect("set state");
    assert_eq!(run(&mut u), first);
}

#[test]
fn a_bad_parameter_fails_initialization_and_the_importer_goes_on() {
    let mut u = Unit::new();
    let h = u.vr("h");
    u.inst.set_real(&[h], &[0.7]).expect("setting is accepted; initialization judges it");
    Common::setup_experiment(&mut u.inst, None, 0.0, None).expect("setup");
    Common::enter_initialization_mode(&mut u.inst).expect("enter");
    assert!(Common::exit_initialization_mode(&mut u.inst).is_err());
    Common::reset(&mut u.inst).expect("reset after the error");
    Common::setup_experiment(&mut u.inst, None, 0.0, None).expect("setup");
    Common::enter_initialization_mode(&mut u.inst).expect("enter again");
    Common::exit_initialization_mode(&mut u.inst).expect("defaults initialize");
    assert_eq!(u.real("h"), Params::default().level);
}
