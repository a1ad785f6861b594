//! Shared set-up of the core tests: the paper's Table 1 plant at a given
//! level, a design, and a nonlinear run over the whole command.
#![allow(dead_code)]

pub mod child;
pub mod logged;
pub mod version;

use crane::command::{Decel, DesignSpec, Plan, plan};
use crane::model::{Equivalent, ModelKind, Params, Plant};
use crane::sim::{Drive, Simulation, Tolerances};

/// Runs the `crane` command line with `args`: (success, standard output, standard error).
pub fn crane(args: &[&str]) -> (bool, String, String) {
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_crane")).args(args).output().expect("crane runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Table 1 with liquid level `h` and `n` modes.
pub fn params(h: f64, n: usize) -> Params {
    Params { level: h, n_modes: n, ..Params::default() }
}

pub fn plant(p: &Params, kind: ModelKind) -> Plant {
    Plant::new(Equivalent::new(p), kind)
}

/// The MSIC with mirrored deceleration (the paper's) at `dtau` (0: smallest feasible).
pub fn mirrored_msic(p: &Params, dtau: f64) -> Plan {
    let spec = DesignSpec { dtau, decel: Decel::Mirrored, ..DesignSpec::default() };
    plan(p, &spec, &[]).expect("MODEL.md's designs are feasible")
}

/// Runs the nonlinear plant over the whole command from rest; returns the simulation at T.
pub fn run_nonlinear(p: &Params, plan: &Plan) -> Simulation {
    let plant = plant(p, ModelKind::Nonlinear);
    let x0 = vec![0.0; plant.state_len()];
    let mut sim =
        Simulation::new(plant, Drive::Command(plan.command.clone()), &x0, Tolerances::default()).unwrap();
    sim.advance_to(plan.command.duration()).unwrap();
    sim
}

/// |a − b| ≤ tol, with a message naming what is compared.
pub fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() <= tol, "{what}: got {got}, MODEL.md says {want} (tolerance {tol})");
}

/// Relative closeness within `rel` (e.g. 0.05 for 5 %).
pub fn assert_rel(what: &str, got: f64, want: f64, rel: f64) {
    assert!(
        ((got - want) / want).abs() <= rel,
        "{what}: got {got}, MODEL.md says {want} (tolerance {} %)",
        rel * 100.0
    );
}

/// One row of MODEL.md §7: level h, step length, amplitudes, Ψ [mm], T [s] (mirrored).
pub fn check_row(h: f64, dtau: f64, smallest: bool, amps: [f64; 5], psi: f64, t: f64) {
    let p = params(h, 1);
    let plan = mirrored_msic(&p, if smallest { 0.0 } else { dtau });
    assert_close("dtau", plan.dtau, dtau, 1e-12);
    assert_eq!(plan.amplitudes.len(), 5, "m = 2n + 3 steps for n = 1");
    for (k, (&got, &want)) in plan.amplitudes.iter().zip(&amps).enumerate() {
        assert_close(&format!("A_{}", k + 1), got, want, 1e-4);
    }
    assert_close("T", plan.command.duration(), t, 0.01);
    let sim = run_nonlinear(&p, &plan);
    assert_rel("Psi [mm]", sim.psi(), psi, 0.05);
    // The jib ends where it should, at rest.
    let (a, v, x) = sim.jib();
    assert_close("x(T)", x, p.distance, 1e-12);
    assert_close("v(T)", v, 0.0, 1e-12);
    assert_eq!(a, 0.0);
}
