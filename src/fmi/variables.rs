//! THE table of the FMU's variables: name, value reference, causality,
//! variability, initial, type and unit, description, and how to get and set
//! the value. fmi2Get*/fmi2Set* dispatch on it and `modelDescription.xml` is
//! generated from it ([`super::description`]); nothing else lists variables.
//!
//! The value reference of a variable is its index in [`table`] (a test says
//! so), its ScalarVariable index in the XML is that plus one. Start values are
//! not written here: they are read through the getters from
//! `Settings::default()`, which takes them from the core's `Params::default()`,
//! `DesignSpec::default()` and `Tolerances::default()`.
//!
//! Units: SI, angles in rad, Ψ in mm. Sign conventions are the core's
//! (`model::eom`): θ > 0 when the container lags behind a jib accelerating
//! in +x; `q_i` along the container's lateral axis relative to the wall.

use super::run::Run;
use super::settings::{
    FMU_MAX_MODES, FMU_MAX_ROBUST_SAMPLES, FMU_MAX_SHAPER_MODES, FMU_MAX_SINE_TERMS, FmuCommand, FmuDecel,
    FmuModel, Inputs, Settings,
};
use std::sync::LazyLock;

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Continuous,
}

/// FMI `initial` (None: no attribute, as for inputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
    None,
}

/// A unit of `<UnitDefinitions>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Unit {
    One,
    M,
    Mm,
    S,
    Kg,
    KgM2,
    KgPerM3,
    MPerS,
    MPerS2,
    Rad,
    RadPerS,
    N,
    Percent,
}

impl Unit {
    /// The unit's name in the modelDescription.
    pub fn name(self) -> &'static str {
        match self {
            Unit::One => "1",
            Unit::M => "m",
            Unit::Mm => "mm",
            Unit::S => "s",
            Unit::Kg => "kg",
            Unit::KgM2 => "kg.m2",
            Unit::KgPerM3 => "kg/m3",
            Unit::MPerS => "m/s",
            Unit::MPerS2 => "m/s2",
            Unit::Rad => "rad",
            Unit::RadPerS => "rad/s",
            Unit::N => "N",
            Unit::Percent => "%",
        }
    }

    /// SI base-unit exponents `(kg, m, s, rad)` and the factor to the base unit.
    pub fn base(self) -> ([i32; 4], f64) {
        match self {
            Unit::One => ([0, 0, 0, 0], 1.0),
            Unit::M => ([0, 1, 0, 0], 1.0),
            Unit::Mm => ([0, 1, 0, 0], 1e-3),
            Unit::S => ([0, 0, 1, 0], 1.0),
            Unit::Kg => ([1, 0, 0, 0], 1.0),
            Unit::KgM2 => ([1, 2, 0, 0], 1.0),
            Unit::KgPerM3 => ([1, -3, 0, 0], 1.0),
            Unit::MPerS => ([0, 1, -1, 0], 1.0),
            Unit::MPerS2 => ([0, 1, -2, 0], 1.0),
            Unit::Rad => ([0, 0, 0, 1], 1.0),
            Unit::RadPerS => ([0, 0, -1, 1], 1.0),
            Unit::N => ([1, 1, -2, 0], 1.0),
            Unit::Percent => ([0, 0, 0, 0], 0.01),
        }
    }
}

/// One item of an enumeration type.
#[derive(Clone, Copy, Debug)]
pub struct Item {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// An enumeration type of `<TypeDefinitions>`.
#[derive(Debug)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [Item],
}

/// `CommandKind`: which command drives the jib.
pub static COMMAND_KIND: EnumType = EnumType {
    name: "CommandKind",
    description: "Jib acceleration command",
    items: &[
        Item {
            name: "torb",
            value: FmuCommand::Torb as i32,
            description: "time-optimal rigid-body bang-coast-bang (the unshaped reference)",
        },
        Item {
            name: "msic",
            value: FmuCommand::Msic as i32,
            description: "multistep input command, 2n+3 steps designed on the linear model",
        },
        Item {
            name: "external",
            value: FmuCommand::External as i32,
            description: "the input u_acc_ext, held constant over each communication step",
        },
        Item {
            name: "sine",
            value: FmuCommand::Sine as i32,
            description: "smooth sine command (eq. 12): sine_terms sines fitted to a 30-mode MSIC",
        },
        Item {
            name: "zvmm",
            value: FmuCommand::Zvmm as i32,
            description: "multimode zero-vibration impulse sequence (eq. 13) convolved with TORB",
        },
        Item {
            name: "tozv",
            value: FmuCommand::ToZv as i32,
            description: "time-optimal bang-bang zero-vibration command (eq. 14), switch times by Newton",
        },
        Item {
            name: "zv",
            value: FmuCommand::Zv as i32,
            description: "ZV shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        },
        Item {
            name: "zvd",
            value: FmuCommand::Zvd as i32,
            description: "ZVD shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        },
        Item {
            name: "zvdd",
            value: FmuCommand::Zvdd as i32,
            description: "ZVDD shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        },
        Item {
            name: "ei",
            value: FmuCommand::Ei as i32,
            description: "extra-insensitive shaper (v_tol) per coupled mode, convolved, applied to TORB",
        },
        Item {
            name: "ei2",
            value: FmuCommand::Ei2 as i32,
            description: "two-hump EI shaper (v_tol) per coupled mode, convolved, applied to TORB",
        },
        Item {
            name: "mzv",
            value: FmuCommand::Mzv as i32,
            description: "modified ZV shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        },
        Item {
            name: "robust",
            value: FmuCommand::Robust as i32,
            description: "robust spill-limited stage on the dtau_grid sampling grid: worst residual over depths h(1 +- robust_h) and cable lengths a(1 +- robust_a) minimised by a cone program",
        },
    ],
};

/// `DecelKind`: how the deceleration stage is built from the acceleration steps.
pub static DECEL_KIND: EnumType = EnumType {
    name: "DecelKind",
    description: "Deceleration stage of the MSIC",
    items: &[
        Item {
            name: "negated",
            value: FmuDecel::Negated as i32,
            description: "-A_1..-A_m: cancels the acceleration stage on the linear model",
        },
        Item {
            name: "mirrored",
            value: FmuDecel::Mirrored as i32,
            description: "-A_m..-A_1: the paper's mirrored velocity profile",
        },
    ],
};

/// `ModelKind`: which equations of motion the plant integrates.
pub static MODEL_KIND: EnumType = EnumType {
    name: "ModelKind",
    description: "Equations of motion of the plant",
    items: &[
        Item {
            name: "nonlinear",
            value: FmuModel::Nonlinear as i32,
            description: "the paper's eqs. (3a), (3b)",
        },
        Item {
            name: "linear",
            value: FmuModel::Linear as i32,
            description: "the linearised eqs. (5a), (5b)",
        },
    ],
};

/// The enumeration types, in the order of `<TypeDefinitions>`.
pub static ENUM_TYPES: [&EnumType; 3] = [&COMMAND_KIND, &DECEL_KIND, &MODEL_KIND];

/// The FMI type of a variable.
#[derive(Clone, Copy, Debug)]
pub enum Type {
    Real(Unit),
    Integer { min: i32, max: i32 },
    Boolean,
    Enumeration(&'static EnumType),
    String,
}

impl Type {
    /// The C-API type name used in messages.
    pub fn api_name(self) -> &'static str {
        match self {
            Type::Real(_) => "Real",
            Type::Integer { .. } => "Integer",
            Type::Boolean => "Boolean",
            Type::Enumeration(_) => "Enumeration (get and set as Integer)",
            Type::String => "String",
        }
    }
}

/// How a variable's value is read and written.
#[derive(Clone, Copy)]
pub enum Access {
    /// A Real parameter.
    RealParam { get: fn(&Settings) -> f64, set: fn(&mut Settings, f64) },
    /// An Integer or Enumeration parameter.
    IntParam { get: fn(&Settings) -> i32, set: fn(&mut Settings, i32) },
    /// A Boolean parameter.
    BoolParam { get: fn(&Settings) -> bool, set: fn(&mut Settings, bool) },
    /// A String parameter.
    StrParam { get: fn(&Settings) -> &str, set: fn(&mut Settings, &str) },
    /// A Real input.
    RealInput { get: fn(&Inputs) -> f64, set: fn(&mut Inputs, f64) },
    /// A Real output or calculated parameter; the `usize` is the element index of an array.
    RealOut(fn(&Run, &Inputs, usize) -> f64),
    /// An Integer calculated parameter.
    IntOut(fn(&Run, usize) -> i32),
}

/// One ScalarVariable.
pub struct Variable {
    pub name: String,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    pub ty: Type,
    pub description: String,
    /// Element index (0-based) for array elements such as `q[3]` (2), else 0.
    pub element: usize,
    pub access: Access,
}

/// A start value, for the XML and the documentation.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Variable {
    /// The start value (from the defaults), for variables that have one.
    pub fn start(&self) -> Option<Start> {
        let s = Settings::default();
        let i = Inputs::default();
        match self.access {
            Access::RealParam { get, .. } => Some(Start::Real(get(&s))),
            Access::IntParam { get, .. } => Some(Start::Integer(get(&s))),
            Access::BoolParam { get, .. } => Some(Start::Boolean(get(&s))),
            Access::StrParam { get, .. } => Some(Start::String(get(&s).to_string())),
            Access::RealInput { get, .. } => Some(Start::Real(get(&i))),
            Access::RealOut(_) | Access::IntOut(_) => None,
        }
    }

    /// The unit, for Reals.
    pub fn unit(&self) -> Option<Unit> {
        match self.ty {
            Type::Real(u) => Some(u),
            _ => None,
        }
    }
}

/// Largest number of acceleration steps: `2·30 + 3`.
pub const MAX_STEPS: usize = 2 * FMU_MAX_MODES + 3;
/// Largest number of coupled natural frequencies: `30 + 1`.
pub const MAX_FREQUENCIES: usize = FMU_MAX_MODES + 1;

fn real(
    name: &str,
    unit: Unit,
    variability: Variability,
    description: &str,
    get: fn(&Settings) -> f64,
    set: fn(&mut Settings, f64),
) -> Variable {
    Variable {
        name: name.into(),
        causality: Causality::Parameter,
        variability,
        initial: Initial::Exact,
        ty: Type::Real(unit),
        description: description.into(),
        element: 0,
        access: Access::RealParam { get, set },
    }
}

fn integer(
    name: &str,
    ty: Type,
    description: &str,
    get: fn(&Settings) -> i32,
    set: fn(&mut Settings, i32),
) -> Variable {
    Variable {
        name: name.into(),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Initial::Exact,
        ty,
        description: description.into(),
        element: 0,
        access: Access::IntParam { get, set },
    }
}

fn output(
    name: String,
    unit: Unit,
    description: String,
    element: usize,
    get: fn(&Run, &Inputs, usize) -> f64,
) -> Variable {
    Variable {
        name,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Initial::Calculated,
        ty: Type::Real(unit),
        description,
        element,
        access: Access::RealOut(get),
    }
}

fn calculated(
    name: String,
    unit: Unit,
    description: String,
    element: usize,
    get: fn(&Run, &Inputs, usize) -> f64,
) -> Variable {
    Variable {
        name,
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        initial: Initial::Calculated,
        ty: Type::Real(unit),
        description,
        element,
        access: Access::RealOut(get),
    }
}

fn build() -> Vec<Variable> {
    use Unit::*;
    use Variability::{Fixed, Tunable};
    let mut t = vec![
        // Plant (SPEC §1, Table 1)
        real("W", M, Fixed, "Container width in the direction of motion", |s| s.params.width, |s, v| s.params.width = v),
        real("H", M, Fixed, "Container height", |s| s.params.height, |s, v| s.params.height = v),
        real("h", M, Fixed, "Liquid fill level (0 < h < H)", |s| s.params.level, |s, v| s.params.level = v),
        real("a", M, Fixed, "Cable length from the jib to the container top", |s| s.params.cable, |s, v| s.params.cable = v),
        real("m_c", Kg, Fixed, "Container mass", |s| s.params.m_c, |s, v| s.params.m_c = v),
        real("I_c", KgM2, Fixed, "Container moment of inertia about its centre of mass", |s| s.params.i_c, |s, v| s.params.i_c = v),
        real("rho", KgPerM3, Fixed, "Liquid density (liquid mass m_f = rho W h per metre of depth)", |s| s.params.rho, |s, v| s.params.rho = v),
        real("zeta", One, Fixed, "Damping ratio of every sloshing mode (0 <= zeta < 1)", |s| s.params.zeta, |s, v| s.params.zeta = v),
        real("g", MPerS2, Fixed, "Gravitational acceleration", |s| s.params.g, |s, v| s.params.g = v),
        // Maneuver
        real("d", M, Fixed, "Travel distance of the rest-to-rest move", |s| s.params.distance, |s, v| s.params.distance = v),
        real("v_max", MPerS, Fixed, "Maximum (cruise) jib velocity v_f", |s| s.params.v_max, |s, v| s.params.v_max = v),
        real("a_max", MPerS2, Fixed, "Maximum jib acceleration: bound on every |A_k|, TORB's acceleration", |s| s.params.a_max, |s, v| s.params.a_max = v),
        integer("n_modes", Type::Integer { min: 1, max: FMU_MAX_MODES as i32 }, "Number of sloshing modes n of the plant's equivalent model [-], 1..30", |s| s.n_modes, |s, v| s.n_modes = v),
        // Design
        integer("n_design", Type::Integer { min: 0, max: FMU_MAX_MODES as i32 }, "Modes of the model the MSIC is designed on [-], 0..30 (0: n_modes)", |s| s.n_design, |s, v| s.n_design = v),
        real("h_design", M, Fixed, "Liquid level the MSIC is designed for (0: h)", |s| s.spec.h_design, |s, v| s.spec.h_design = v),
        real("a_design", M, Fixed, "Cable length the MSIC is designed for (0: a)", |s| s.spec.a_design, |s, v| s.spec.a_design = v),
        integer("command", Type::Enumeration(&COMMAND_KIND), "Jib command: torb, msic, external (the input u_acc_ext), a comparison command: sine, zvmm, tozv, zv, zvd, zvdd, ei, ei2, mzv, or robust", |s| s.command, |s, v| s.command = v),
        integer("sine_terms", Type::Integer { min: 1, max: FMU_MAX_SINE_TERMS }, "Sine command: number M of fitted sines [-], 1..64", |s| s.sine_terms, |s, v| s.sine_terms = v),
        integer("shaper_modes", Type::Integer { min: 0, max: FMU_MAX_SHAPER_MODES }, "zvmm, tozv and the shapers: how many coupled modes, lowest first, are cancelled [-], 0..31 (0: all n_design + 1)", |s| s.shaper_modes, |s, v| s.shaper_modes = v),
        real("v_tol", One, Fixed, "ei and ei2: vibration tolerance, the residual ratio left at the design frequency (0 < v_tol < 1)", |s| s.spec.v_tol, |s, v| s.spec.v_tol = v),
        real("robust_h", One, Fixed, "robust: relative range of liquid depths the command is robust to, h(1 - robust_h)..h(1 + robust_h) (0 <= robust_h < 0.9)", |s| s.spec.robust_h, |s, v| s.spec.robust_h = v),
        real("robust_a", One, Fixed, "robust: relative range of cable lengths, a(1 - robust_a)..a(1 + robust_a) (0 <= robust_a < 0.9)", |s| s.spec.robust_a, |s, v| s.spec.robust_a = v),
        integer("robust_samples", Type::Integer { min: 1, max: FMU_MAX_ROBUST_SAMPLES }, "robust: sampled plants per range [-], 1..25", |s| s.robust_samples, |s, v| s.robust_samples = v),
        real("robust_tol", One, Fixed, "robust with t_a_target = 0: worst-case residual allowed, fraction of TORB's (0 < robust_tol <= 1)", |s| s.spec.robust_tol, |s, v| s.spec.robust_tol = v),
        real("spill_max", M, Fixed, "robust: limit on the nominal wall wave height |delta| during the move (0: none)", |s| s.spec.spill_max, |s, v| s.spec.spill_max = v),
        real("t_a_target", S, Fixed, "robust: acceleration stage length (0: the shortest whose worst case is within robust_tol)", |s| s.spec.t_a_target, |s, v| s.spec.t_a_target = v),
        real("dtau", S, Fixed, "MSIC step length (0: the smallest feasible multiple of dtau_grid)", |s| s.spec.dtau, |s, v| s.spec.dtau = v),
        real("dtau_grid", S, Fixed, "Grid of the smallest-feasible step-length scan (the actuator's sampling time)", |s| s.spec.dtau_grid, |s, v| s.spec.dtau_grid = v),
        integer("decel", Type::Enumeration(&DECEL_KIND), "MSIC deceleration stage: negated (-A_1..-A_m) or mirrored (-A_m..-A_1)", |s| s.decel, |s, v| s.decel = v),
        integer("model", Type::Enumeration(&MODEL_KIND), "Plant equations: nonlinear (3a, 3b) or linear (5a, 5b)", |s| s.model, |s, v| s.model = v),
        Variable {
            name: "replan".into(),
            causality: Causality::Parameter,
            variability: Fixed,
            initial: Initial::Exact,
            ty: Type::Boolean,
            description: "Design the MSIC to cancel the initial state as well (false: design from rest, the initial disturbance stays)".into(),
            element: 0,
            access: Access::BoolParam { get: |s| s.spec.replan, set: |s, v| s.spec.replan = v },
        },
        Variable {
            name: "maneuver".into(),
            causality: Causality::Parameter,
            variability: Fixed,
            initial: Initial::Exact,
            ty: Type::String,
            description: "Maneuver script (rhai) whose legs drive the jib: a file in the unit's resources/ (e.g. pick_place.rhai) or an absolute path; empty: one move over d with command".into(),
            element: 0,
            access: Access::StrParam { get: |s| &s.maneuver, set: |s, v| s.maneuver = v.to_string() },
        },
        // Initial state
        real("theta_0", Rad, Fixed, "Initial swing angle", |s| s.theta_0, |s, v| s.theta_0 = v),
        real("theta_dot_0", RadPerS, Fixed, "Initial swing rate", |s| s.theta_dot_0, |s, v| s.theta_dot_0 = v),
        real("q1_0", M, Fixed, "Initial displacement of sloshing mode 1", |s| s.q1_0, |s, v| s.q1_0 = v),
        // Integrator
        real("rtol", One, Tunable, "Relative tolerance of the Dormand-Prince 5(4) integrator (absolute tolerance 1e-12)", |s| s.rtol, |s, v| s.rtol = v),
        // Input
        Variable {
            name: "u_acc_ext".into(),
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: Initial::None,
            ty: Type::Real(MPerS2),
            description: "Jib acceleration when command = external, held constant over each communication step".into(),
            element: 0,
            access: Access::RealInput { get: |i| i.u_acc_ext, set: |i, v| i.u_acc_ext = v },
        },
    ];
    // Outputs
    t.push(output("x".into(), M, "Jib position".into(), 0, |r, i, _| r.jib(i).2));
    t.push(output("v".into(), MPerS, "Jib velocity".into(), 0, |r, i, _| r.jib(i).1));
    t.push(output("u_acc".into(), MPerS2, "Jib acceleration".into(), 0, |r, i, _| r.jib(i).0));
    t.push(output("theta".into(), Rad, "Swing angle of the container".into(), 0, |r, _, _| r.theta()));
    t.push(output("theta_dot".into(), RadPerS, "Swing rate of the container".into(), 0, |r, _, _| {
        r.theta_dot()
    }));
    t.push(output("delta".into(), M, "Wave height at the wall, sum of q_i (eq. 2)".into(), 0, |r, _, _| {
        r.sim.plant().wave_height(r.sim.state())
    }));
    t.push(output(
        "F_wall".into(),
        N,
        "Sloshing force on the wall, m_f g sin(theta) + (1/2) sum(k_i q_i + c_i q_dot_i) (eq. 11)".into(),
        0,
        |r, _, _| r.sim.plant().wall_force(r.sim.state()),
    ));
    t.push(output("vib_amp".into(), One, "Residual vibration amplitude of the current state (eq. 15): sqrt(theta^2 + (theta_dot/omega_n1)^2) + (1/h) sum sqrt(q_i^2 + (q_dot_i/omega_n,i+1)^2)".into(), 0, |r, _, _| r.vibration_amplitude()));
    t.push(output(
        "psi".into(),
        Mm,
        "RMS of delta over [0, min(t, t_a)] (over the whole run so far for command = external)".into(),
        0,
        |r, _, _| r.sim.psi(),
    ));
    for k in 0..FMU_MAX_MODES {
        t.push(output(
            format!("q[{}]", k + 1),
            M,
            format!("Displacement of sloshing mode {} (0 beyond n_modes)", k + 1),
            k,
            |r, _, k| r.q(k),
        ));
    }
    for k in 0..FMU_MAX_MODES {
        t.push(output(
            format!("q_dot[{}]", k + 1),
            MPerS,
            format!("Rate of sloshing mode {} (0 beyond n_modes)", k + 1),
            k,
            |r, _, k| r.q_dot(k),
        ));
    }
    // Calculated parameters
    t.push(calculated(
        "T".into(),
        S,
        "Duration of the command (0 for command = external)".into(),
        0,
        |r, _, _| r.duration(),
    ));
    t.push(calculated(
        "t_a".into(),
        S,
        "End of the acceleration stage (0 for command = external)".into(),
        0,
        |r, _, _| r.accel_end(),
    ));
    t.push(calculated(
        "dtau_used".into(),
        S,
        "Step length of the acceleration stage (TORB: v_max/a_max; sine: the fitted MSIC's; robust: dtau_grid; 0 for external, tozv and the shaped commands zvmm, zv, zvd, zvdd, ei, ei2, mzv, which have no equal steps)".into(),
        0,
        |r, _, _| r.dtau(),
    ));
    t.push(calculated(
        "robust_worst".into(),
        Percent,
        "robust: worst residual over the sampled plants (linear model), in percent of TORB's on each (0 for the other commands)".into(),
        0,
        |r, _, _| r.robust_worst,
    ));
    t.push(Variable {
        name: "steps".into(),
        causality: Causality::CalculatedParameter,
        variability: Fixed,
        initial: Initial::Calculated,
        ty: Type::Integer { min: 0, max: i32::MAX },
        description: "Number m of acceleration steps (MSIC: 2 n_design + 3; TORB: 1; sine: the 63 of the fitted 30-mode MSIC; robust: t_a/dtau_grid, the first 63 in A[k]; external, tozv and the shaped commands: 0) [-]".into(),
        element: 0,
        access: Access::IntOut(|r, _| r.amplitudes().len() as i32),
    });
    for k in 0..MAX_STEPS {
        t.push(calculated(
            format!("A[{}]", k + 1),
            MPerS2,
            format!("Amplitude of acceleration step {} (0 beyond steps; always 0 for external, tozv and the shaped commands)", k + 1),
            k,
            |r, _, k| r.amplitudes().get(k).copied().unwrap_or(0.0),
        ));
    }
    for k in 0..MAX_FREQUENCIES {
        let what = if k == 0 { " (the swing mode)".to_string() } else { format!(" (sloshing mode {k})") };
        t.push(calculated(
            format!("omega_n[{}]", k + 1),
            RadPerS,
            format!("Coupled natural frequency {}{} of the plant (0 beyond n_modes + 1)", k + 1, what),
            k,
            |r, _, k| r.omega_n.get(k).copied().unwrap_or(0.0),
        ));
    }
    t
}

static TABLE: LazyLock<Vec<Variable>> = LazyLock::new(build);

/// Every variable; the value reference of `table()[i]` is `i`.
pub fn table() -> &'static [Variable] {
    &TABLE
}

/// The variable with value reference `vr`.
pub fn by_reference(vr: u32) -> Option<&'static Variable> {
    TABLE.get(vr as usize)
}

/// The value reference of the variable called `name`.
pub fn reference_of(name: &str) -> Option<u32> {
    TABLE.iter().position(|v| v.name == name).map(|i| i as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::DesignSpec;
    use crate::model::Params;
    use std::collections::HashSet;

    #[test]
    fn value_reference_is_the_index_in_the_table() {
        for (i, v) in table().iter().enumerate() {
            assert_eq!(reference_of(&v.name), Some(i as u32), "{}", v.name);
            assert_eq!(by_reference(i as u32).map(|v| &v.name), Some(&v.name));
        }
        assert!(by_reference(table().len() as u32).is_none());
    }

    #[test]
    fn names_are_unique_and_every_variable_is_described() {
        let mut seen = HashSet::new();
        for v in table() {
            assert!(seen.insert(&v.name), "duplicate {}", v.name);
            assert!(!v.description.is_empty(), "{} has no description", v.name);
        }
    }

    #[test]
    fn the_interface_names_exist() {
        for name in [
            "W",
            "H",
            "h",
            "a",
            "m_c",
            "I_c",
            "rho",
            "zeta",
            "g",
            "d",
            "v_max",
            "a_max",
            "n_modes",
            "n_design",
            "h_design",
            "a_design",
            "command",
            "sine_terms",
            "shaper_modes",
            "v_tol",
            "robust_h",
            "robust_a",
            "robust_samples",
            "robust_tol",
            "spill_max",
            "t_a_target",
            "dtau",
            "dtau_grid",
            "decel",
            "model",
            "theta_0",
            "theta_dot_0",
            "q1_0",
            "rtol",
            "u_acc_ext",
            "x",
            "v",
            "u_acc",
            "theta",
            "theta_dot",
            "delta",
            "F_wall",
            "vib_amp",
            "psi",
            "q[1]",
            "q[30]",
            "q_dot[1]",
            "q_dot[30]",
            "T",
            "t_a",
            "dtau_used",
            "steps",
            "A[1]",
            "A[63]",
            "omega_n[1]",
            "omega_n[31]",
        ] {
            assert!(reference_of(name).is_some(), "{name} is missing");
        }
        assert!(reference_of("q[31]").is_none());
        assert!(reference_of("A[64]").is_none());
    }

    #[test]
    fn start_values_are_the_core_defaults() {
        let p = Params::default();
        let d = DesignSpec::default();
        let start = |n: &str| table()[reference_of(n).unwrap() as usize].start();
        assert_eq!(start("W"), Some(Start::Real(p.width)));
        assert_eq!(start("h"), Some(Start::Real(p.level)));
        assert_eq!(start("a_max"), Some(Start::Real(p.a_max)));
        assert_eq!(start("n_modes"), Some(Start::Integer(p.n_modes as i32)));
        assert_eq!(start("dtau_grid"), Some(Start::Real(d.dtau_grid)));
        assert_eq!(start("command"), Some(Start::Integer(2)));
        assert_eq!(start("decel"), Some(Start::Integer(1)));
        assert_eq!(start("model"), Some(Start::Integer(1)));
        assert_eq!(start("replan"), Some(Start::Boolean(false)));
        assert_eq!(start("v_tol"), Some(Start::Real(d.v_tol)));
        assert_eq!(start("shaper_modes"), Some(Start::Integer(d.shaper_modes as i32)));
        assert_eq!(start("sine_terms"), Some(Start::Integer(d.sine_terms as i32)));
        assert_eq!(start("rtol"), Some(Start::Real(1e-9)));
        assert_eq!(start("u_acc_ext"), Some(Start::Real(0.0)));
        assert_eq!(start("x"), None);
        assert_eq!(start("T"), None);
    }

    #[test]
    fn setters_write_what_getters_read() {
        for v in table() {
            let mut s = Settings::default();
            match v.access {
                Access::RealParam { get, set } => {
                    set(&mut s, 12.5);
                    assert_eq!(get(&s), 12.5, "{}", v.name);
                }
                Access::IntParam { get, set } => {
                    set(&mut s, 17);
                    assert_eq!(get(&s), 17, "{}", v.name);
                }
                Access::BoolParam { get, set } => {
                    set(&mut s, true);
                    assert!(get(&s), "{}", v.name);
                }
                Access::StrParam { get, set } => {
                    set(&mut s, "x.rhai");
                    assert_eq!(get(&s), "x.rhai", "{}", v.name);
                }
                Access::RealInput { get, set } => {
                    let mut i = Inputs::default();
                    set(&mut i, 0.25);
                    assert_eq!(get(&i), 0.25, "{}", v.name);
                }
                Access::RealOut(_) | Access::IntOut(_) => {}
            }
        }
    }
}
