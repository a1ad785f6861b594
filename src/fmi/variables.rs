//! THE table of the FMU's variables: name, value reference, causality,
//! variability, initial, type and unit, description, and how to get and set
//! the value. fmi2Get*/fmi2Set* dispatch on it and `modelDescription.xml` is
//! generated from it ([`super::description`]); nothing else lists variables.
//!
//! Every row carries its value reference explicitly. Published references
//! never change: `modelDescription/value_references.txt` lists them and a test
//! holds the table against it; a new variable gets a new number. A row's
//! ScalarVariable index in the XML is its position in [`table`] plus one.
//! The table is compile-time data (`static`s built by `const fn`s), so loading
//! the library allocates nothing that an unload could not give back. Start values are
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
#[derive(Clone, Copy)]
pub struct Variable {
    pub name: &'static str,
    /// The value reference (published: never changes, see the module docs).
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    pub ty: Type,
    pub description: &'static str,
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

const fn real(
    name: &'static str,
    vr: u32,
    unit: Unit,
    variability: Variability,
    description: &'static str,
    get: fn(&Settings) -> f64,
    set: fn(&mut Settings, f64),
) -> Variable {
    Variable {
        name,
        vr,
        causality: Causality::Parameter,
        variability,
        initial: Initial::Exact,
        ty: Type::Real(unit),
        description,
        element: 0,
        access: Access::RealParam { get, set },
    }
}

const fn integer(
    name: &'static str,
    vr: u32,
    ty: Type,
    description: &'static str,
    get: fn(&Settings) -> i32,
    set: fn(&mut Settings, i32),
) -> Variable {
    Variable {
        name,
        vr,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Initial::Exact,
        ty,
        description,
        element: 0,
        access: Access::IntParam { get, set },
    }
}

const fn output(
    name: &'static str,
    vr: u32,
    unit: Unit,
    description: &'static str,
    element: usize,
    get: fn(&Run, &Inputs, usize) -> f64,
) -> Variable {
    Variable {
        name,
        vr,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Initial::Calculated,
        ty: Type::Real(unit),
        description,
        element,
        access: Access::RealOut(get),
    }
}

const fn calculated(
    name: &'static str,
    vr: u32,
    unit: Unit,
    description: &'static str,
    element: usize,
    get: fn(&Run, &Inputs, usize) -> f64,
) -> Variable {
    Variable {
        name,
        vr,
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        initial: Initial::Calculated,
        ty: Type::Real(unit),
        description,
        element,
        access: Access::RealOut(get),
    }
}

/// Parameters and the input, in the order of the XML.
const PARAMETERS: [Variable; 37] = {
    use Unit::*;
    use Variability::{Fixed, Tunable};
    [
        // Plant (SPEC §1, Table 1)
        real(
            "W",
            0,
            M,
            Fixed,
            "Container width in the direction of motion",
            |s| s.params.width,
            |s, v| s.params.width = v,
        ),
        real("H", 1, M, Fixed, "Container height", |s| s.params.height, |s, v| s.params.height = v),
        real(
            "h",
            2,
            M,
            Fixed,
            "Liquid fill level (0 < h < H)",
            |s| s.params.level,
            |s, v| s.params.level = v,
        ),
        real(
            "a",
            3,
            M,
            Fixed,
            "Cable length from the jib to the container top",
            |s| s.params.cable,
            |s, v| s.params.cable = v,
        ),
        real("m_c", 4, Kg, Fixed, "Container mass", |s| s.params.m_c, |s, v| s.params.m_c = v),
        real(
            "I_c",
            5,
            KgM2,
            Fixed,
            "Container moment of inertia about its centre of mass",
            |s| s.params.i_c,
            |s, v| s.params.i_c = v,
        ),
        real(
            "rho",
            6,
            KgPerM3,
            Fixed,
            "Liquid density (liquid mass m_f = rho W h per metre of depth)",
            |s| s.params.rho,
            |s, v| s.params.rho = v,
        ),
        real(
            "zeta",
            7,
            One,
            Fixed,
            "Damping ratio of every sloshing mode (0 <= zeta < 1)",
            |s| s.params.zeta,
            |s, v| s.params.zeta = v,
        ),
        real("g", 8, MPerS2, Fixed, "Gravitational acceleration", |s| s.params.g, |s, v| s.params.g = v),
        // Maneuver
        real(
            "d",
            9,
            M,
            Fixed,
            "Travel distance of the rest-to-rest move",
            |s| s.params.distance,
            |s, v| s.params.distance = v,
        ),
        real(
            "v_max",
            10,
            MPerS,
            Fixed,
            "Maximum (cruise) jib velocity v_f",
            |s| s.params.v_max,
            |s, v| s.params.v_max = v,
        ),
        real(
            "a_max",
            11,
            MPerS2,
            Fixed,
            "Maximum jib acceleration: bound on every |A_k|, TORB's acceleration",
            |s| s.params.a_max,
            |s, v| s.params.a_max = v,
        ),
        integer(
            "n_modes",
            12,
            Type::Integer { min: 1, max: FMU_MAX_MODES as i32 },
            "Number of sloshing modes n of the plant's equivalent model [-], 1..30",
            |s| s.n_modes,
            |s, v| s.n_modes = v,
        ),
        // Design
        integer(
            "n_design",
            13,
            Type::Integer { min: 0, max: FMU_MAX_MODES as i32 },
            "Modes of the model the MSIC is designed on [-], 0..30 (0: n_modes)",
            |s| s.n_design,
            |s, v| s.n_design = v,
        ),
        real(
            "h_design",
            14,
            M,
            Fixed,
            "Liquid level the MSIC is designed for (0: h)",
            |s| s.spec.h_design,
            |s, v| s.spec.h_design = v,
        ),
        real(
            "a_design",
            15,
            M,
            Fixed,
            "Cable length the MSIC is designed for (0: a)",
            |s| s.spec.a_design,
            |s, v| s.spec.a_design = v,
        ),
        integer(
            "command",
            16,
            Type::Enumeration(&COMMAND_KIND),
            "Jib command: torb, msic, external (the input u_acc_ext), a comparison command: sine, zvmm, tozv, zv, zvd, zvdd, ei, ei2, mzv, or robust",
            |s| s.command,
            |s, v| s.command = v,
        ),
        integer(
            "sine_terms",
            17,
            Type::Integer { min: 1, max: FMU_MAX_SINE_TERMS },
            "Sine command: number M of fitted sines [-], 1..64",
            |s| s.sine_terms,
            |s, v| s.sine_terms = v,
        ),
        integer(
            "shaper_modes",
            18,
            Type::Integer { min: 0, max: FMU_MAX_SHAPER_MODES },
            "zvmm, tozv and the shapers: how many coupled modes, lowest first, are cancelled [-], 0..31 (0: all n_design + 1)",
            |s| s.shaper_modes,
            |s, v| s.shaper_modes = v,
        ),
        real(
            "v_tol",
            19,
            One,
            Fixed,
            "ei and ei2: vibration tolerance, the residual ratio left at the design frequency (0 < v_tol < 1)",
            |s| s.spec.v_tol,
            |s, v| s.spec.v_tol = v,
        ),
        real(
            "robust_h",
            20,
            One,
            Fixed,
            "robust: relative range of liquid depths the command is robust to, h(1 - robust_h)..h(1 + robust_h) (0 <= robust_h < 0.9)",
            |s| s.spec.robust_h,
            |s, v| s.spec.robust_h = v,
        ),
        real(
            "robust_a",
            21,
            One,
            Fixed,
            "robust: relative range of cable lengths, a(1 - robust_a)..a(1 + robust_a) (0 <= robust_a < 0.9)",
            |s| s.spec.robust_a,
            |s, v| s.spec.robust_a = v,
        ),
        integer(
            "robust_samples",
            22,
            Type::Integer { min: 1, max: FMU_MAX_ROBUST_SAMPLES },
            "robust: sampled plants per range [-], 1..25",
            |s| s.robust_samples,
            |s, v| s.robust_samples = v,
        ),
        real(
            "robust_tol",
            23,
            One,
            Fixed,
            "robust with t_a_target = 0: worst-case residual allowed, fraction of TORB's (0 < robust_tol <= 1)",
            |s| s.spec.robust_tol,
            |s, v| s.spec.robust_tol = v,
        ),
        real(
            "spill_max",
            24,
            M,
            Fixed,
            "robust: limit on the nominal wall wave height |delta| during the move (0: none)",
            |s| s.spec.spill_max,
            |s, v| s.spec.spill_max = v,
        ),
        real(
            "t_a_target",
            25,
            S,
            Fixed,
            "robust: acceleration stage length (0: the shortest whose worst case is within robust_tol)",
            |s| s.spec.t_a_target,
            |s, v| s.spec.t_a_target = v,
        ),
        real(
            "dtau",
            26,
            S,
            Fixed,
            "MSIC step length (0: the smallest feasible multiple of dtau_grid)",
            |s| s.spec.dtau,
            |s, v| s.spec.dtau = v,
        ),
        real(
            "dtau_grid",
            27,
            S,
            Fixed,
            "Grid of the smallest-feasible step-length scan (the actuator's sampling time)",
            |s| s.spec.dtau_grid,
            |s, v| s.spec.dtau_grid = v,
        ),
        integer(
            "decel",
            28,
            Type::Enumeration(&DECEL_KIND),
            "MSIC deceleration stage: negated (-A_1..-A_m) or mirrored (-A_m..-A_1)",
            |s| s.decel,
            |s, v| s.decel = v,
        ),
        integer(
            "model",
            29,
            Type::Enumeration(&MODEL_KIND),
            "Plant equations: nonlinear (3a, 3b) or linear (5a, 5b)",
            |s| s.model,
            |s, v| s.model = v,
        ),
        Variable {
            name: "replan",
            vr: 30,
            causality: Causality::Parameter,
            variability: Fixed,
            initial: Initial::Exact,
            ty: Type::Boolean,
            description: "Design the MSIC to cancel the initial state as well (false: design from rest, the initial disturbance stays)",
            element: 0,
            access: Access::BoolParam { get: |s| s.spec.replan, set: |s, v| s.spec.replan = v },
        },
        Variable {
            name: "maneuver",
            vr: 31,
            causality: Causality::Parameter,
            variability: Fixed,
            initial: Initial::Exact,
            ty: Type::String,
            description: "Maneuver script (rhai) whose legs drive the jib: a file in the unit's resources/ (e.g. pick_place.rhai) or an absolute path; empty: one move over d with command",
            element: 0,
            access: Access::StrParam { get: |s| &s.maneuver, set: |s, v| s.maneuver = v.to_string() },
        },
        // Initial state
        real("theta_0", 32, Rad, Fixed, "Initial swing angle", |s| s.theta_0, |s, v| s.theta_0 = v),
        real(
            "theta_dot_0",
            33,
            RadPerS,
            Fixed,
            "Initial swing rate",
            |s| s.theta_dot_0,
            |s, v| s.theta_dot_0 = v,
        ),
        real("q1_0", 34, M, Fixed, "Initial displacement of sloshing mode 1", |s| s.q1_0, |s, v| s.q1_0 = v),
        // Integrator
        real(
            "rtol",
            35,
            One,
            Tunable,
            "Relative tolerance of the Dormand-Prince 5(4) integrator (absolute tolerance 1e-12)",
            |s| s.rtol,
            |s, v| s.rtol = v,
        ),
        // Input
        Variable {
            name: "u_acc_ext",
            vr: 36,
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: Initial::None,
            ty: Type::Real(MPerS2),
            description: "Jib acceleration when command = external, held constant over each communication step",
            element: 0,
            access: Access::RealInput { get: |i| i.u_acc_ext, set: |i, v| i.u_acc_ext = v },
        },
    ]
};

/// The signals, in the order of the XML.
const SIGNALS: [Variable; 9] = {
    use Unit::*;
    [
        output("x", 37, M, "Jib position", 0, |r, i, _| r.jib(i).2),
        output("v", 38, MPerS, "Jib velocity", 0, |r, i, _| r.jib(i).1),
        output("u_acc", 39, MPerS2, "Jib acceleration", 0, |r, i, _| r.jib(i).0),
        output("theta", 40, Rad, "Swing angle of the container", 0, |r, _, _| r.theta()),
        output("theta_dot", 41, RadPerS, "Swing rate of the container", 0, |r, _, _| r.theta_dot()),
        output("delta", 42, M, "Wave height at the wall, sum of q_i (eq. 2)", 0, |r, _, _| {
            r.sim.plant().wave_height(r.sim.state())
        }),
        output(
            "F_wall",
            43,
            N,
            "Sloshing force on the wall, m_f g sin(theta) + (1/2) sum(k_i q_i + c_i q_dot_i) (eq. 11)",
            0,
            |r, _, _| r.sim.plant().wall_force(r.sim.state()),
        ),
        output(
            "vib_amp",
            44,
            One,
            "Residual vibration amplitude of the current state (eq. 15): sqrt(theta^2 + (theta_dot/omega_n1)^2) + (1/h) sum sqrt(q_i^2 + (q_dot_i/omega_n,i+1)^2)",
            0,
            |r, _, _| r.vibration_amplitude(),
        ),
        output(
            "psi",
            45,
            Mm,
            "RMS of delta over [0, min(t, t_a)] (over the whole run so far for command = external)",
            0,
            |r, _, _| r.sim.psi(),
        ),
    ]
};

/// Rows `NAME[k]` for the listed k (1-based literals: `concat!` needs them written out), value
/// reference `FIRST + k - 1`, element `k - 1`, made by `MAKE(name, vr, unit, description,
/// element, get)` with the description `HEAD k TAIL`.
macro_rules! array_rows {
    ($make:ident, $name:literal, $first:literal, $unit:expr, $head:literal, $tail:literal, $get:expr; $($k:literal)*) => {
        [$($make(concat!($name, "[", $k, "]"), $first + $k - 1, $unit, concat!($head, $k, $tail), $k - 1, $get)),*]
    };
}

/// `q[1..30]`.
const Q: [Variable; FMU_MAX_MODES] = array_rows!(output, "q", 46, Unit::M, "Displacement of sloshing mode ",
    " (0 beyond n_modes)", |r, _, k| r.q(k); 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30);

/// `q_dot[1..30]`.
const Q_DOT: [Variable; FMU_MAX_MODES] = array_rows!(output, "q_dot", 76, Unit::MPerS, "Rate of sloshing mode ",
    " (0 beyond n_modes)", |r, _, k| r.q_dot(k); 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30);

/// The calculated scalars of the design.
const DESIGN: [Variable; 5] = {
    use Unit::*;
    [
        calculated("T", 106, S, "Duration of the command (0 for command = external)", 0, |r, _, _| {
            r.duration()
        }),
        calculated(
            "t_a",
            107,
            S,
            "End of the acceleration stage (0 for command = external)",
            0,
            |r, _, _| r.accel_end(),
        ),
        calculated(
            "dtau_used",
            108,
            S,
            "Step length of the acceleration stage (TORB: v_max/a_max; sine: the fitted MSIC's; robust: dtau_grid; 0 for external, tozv and the shaped commands zvmm, zv, zvd, zvdd, ei, ei2, mzv, which have no equal steps)",
            0,
            |r, _, _| r.dtau(),
        ),
        calculated(
            "robust_worst",
            109,
            Percent,
            "robust: worst residual over the sampled plants (linear model), in percent of TORB's on each (0 for the other commands)",
            0,
            |r, _, _| r.robust_worst,
        ),
        Variable {
            name: "steps",
            vr: 110,
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            initial: Initial::Calculated,
            ty: Type::Integer { min: 0, max: i32::MAX },
            description: "Number m of acceleration steps (MSIC: 2 n_design + 3; TORB: 1; sine: the 63 of the fitted 30-mode MSIC; robust: t_a/dtau_grid, the first 63 in A[k]; external, tozv and the shaped commands: 0) [-]",
            element: 0,
            access: Access::IntOut(|r, _| r.amplitudes().len() as i32),
        },
    ]
};

/// `A[1..63]`.
const AMPLITUDES: [Variable; MAX_STEPS] = array_rows!(calculated, "A", 111, Unit::MPerS2, "Amplitude of acceleration step ",
    " (0 beyond steps; always 0 for external, tozv and the shaped commands)",
    |r, _, k| r.amplitudes().get(k).copied().unwrap_or(0.0); 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63);

/// `omega_n[1]`, the swing mode's; the sloshing modes' follow in [`OMEGA_N_SLOSH`].
const OMEGA_N_SWING: [Variable; 1] = [calculated(
    "omega_n[1]",
    174,
    Unit::RadPerS,
    "Coupled natural frequency 1 (the swing mode) of the plant (0 beyond n_modes + 1)",
    0,
    |r, _, k| r.omega_n.get(k).copied().unwrap_or(0.0),
)];

/// `omega_n[2..31]`: `omega_n[k + 1]` belongs to sloshing mode k.
const OMEGA_N_SLOSH: [Variable; FMU_MAX_MODES] = {
    macro_rules! slosh_rows {
        ($($k:literal $mode:literal)*) => {
            [$(calculated(
                concat!("omega_n[", $k, "]"),
                174 + $k - 1,
                Unit::RadPerS,
                concat!("Coupled natural frequency ", $k, " (sloshing mode ", $mode, ") of the plant (0 beyond n_modes + 1)"),
                $k - 1,
                |r, _, k| r.omega_n.get(k).copied().unwrap_or(0.0),
            )),*]
        };
    }
    slosh_rows!(2 1 3 2 4 3 5 4 6 5 7 6 8 7 9 8 10 9 11 10 12 11 13 12 14 13 15 14 16 15 17 16 18 17 19 18 20 19 21 20 22 21 23 22 24 23 25 24 26 25 27 26 28 27 29 28 30 29 31 30)
};

/// The groups of rows, in the order of the XML.
const GROUPS: [&[Variable]; 8] =
    [&PARAMETERS, &SIGNALS, &Q, &Q_DOT, &DESIGN, &AMPLITUDES, &OMEGA_N_SWING, &OMEGA_N_SLOSH];

const fn row_count(groups: &[&[Variable]]) -> usize {
    let mut n = 0;
    let mut g = 0;
    while g < groups.len() {
        n += groups[g].len();
        g += 1;
    }
    n
}

/// Number of variables.
pub const COUNT: usize = row_count(&GROUPS);

const fn joined(groups: &[&[Variable]]) -> [Variable; COUNT] {
    let mut out = [PARAMETERS[0]; COUNT];
    let mut n = 0;
    let mut g = 0;
    while g < groups.len() {
        let mut i = 0;
        while i < groups[g].len() {
            out[n] = groups[g][i];
            n += 1;
            i += 1;
        }
        g += 1;
    }
    out
}

static TABLE: [Variable; COUNT] = joined(&GROUPS);

/// The largest value reference in use.
pub const LAST_REFERENCE: u32 = {
    let mut last = 0;
    let mut i = 0;
    while i < COUNT {
        if TABLE[i].vr > last {
            last = TABLE[i].vr;
        }
        i += 1;
    }
    last
};

/// No row: a hole in the value references.
const NO_ROW: u16 = u16::MAX;

/// Position in the table of each value reference (`NO_ROW` for none). Two rows with one
/// value reference stop the build.
static POSITION_OF_REFERENCE: [u16; LAST_REFERENCE as usize + 1] = {
    let mut at = [NO_ROW; LAST_REFERENCE as usize + 1];
    let mut i = 0;
    while i < COUNT {
        let vr = TABLE[i].vr as usize;
        assert!(at[vr] == NO_ROW, "two variables share a value reference");
        at[vr] = i as u16;
        i += 1;
    }
    at
};

/// Every variable, in the order of the XML.
pub fn table() -> &'static [Variable] {
    &TABLE
}

/// The variable with value reference `vr`.
pub fn by_reference(vr: u32) -> Option<&'static Variable> {
    let at = *POSITION_OF_REFERENCE.get(usize::try_from(vr).ok()?)?;
    TABLE.get(usize::from(at))
}

/// The value reference of the variable called `name`.
pub fn reference_of(name: &str) -> Option<u32> {
    TABLE.iter().find(|v| v.name == name).map(|v| v.vr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::DesignSpec;
    use crate::model::Params;
    use std::collections::HashSet;

    #[test]
    fn every_row_is_found_by_its_value_reference() {
        for v in table() {
            assert_eq!(reference_of(v.name), Some(v.vr), "{}", v.name);
            assert_eq!(by_reference(v.vr).map(|v| v.name), Some(v.name));
        }
        assert_eq!(table().iter().map(|v| v.vr).max(), Some(LAST_REFERENCE));
        assert!(by_reference(LAST_REFERENCE + 1).is_none());
        assert!(by_reference(u32::MAX).is_none());
    }

    /// `modelDescription/value_references.txt`: the published `(name, vr)` pairs.
    fn published() -> Vec<(String, u32)> {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/value_references.txt");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        text.lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
            .map(|l| {
                let (name, vr) = l.split_once(' ').unwrap_or_else(|| panic!("`name vr` expected: {l}"));
                (name.to_string(), vr.trim().parse().unwrap_or_else(|e| panic!("{l}: {e}")))
            })
            .collect()
    }

    #[test]
    fn published_value_references_never_change() {
        let published = published();
        assert!(published.len() >= 205, "the list published with 205 variables only grows");
        for (name, vr) in &published {
            assert_eq!(
                reference_of(name),
                Some(*vr),
                "{name} was published with value reference {vr}: it may neither change nor disappear"
            );
        }
        // a row not in the list is new: it must take a number above every published one
        let last_published = published.iter().map(|(_, vr)| *vr).max().unwrap_or(0);
        for v in table() {
            if !published.iter().any(|(n, _)| n == v.name) {
                assert!(
                    v.vr > last_published,
                    "new variable {} must be appended with a value reference above {last_published}, not {}",
                    v.name,
                    v.vr
                );
            }
        }
    }

    #[test]
    fn array_rows_follow_their_element() {
        for (base, len) in
            [("q", FMU_MAX_MODES), ("q_dot", FMU_MAX_MODES), ("A", MAX_STEPS), ("omega_n", MAX_FREQUENCIES)]
        {
            for k in 0..len {
                let v = by_reference(reference_of(&format!("{base}[{}]", k + 1)).unwrap()).unwrap();
                assert_eq!(v.element, k, "{}", v.name);
            }
            assert!(reference_of(&format!("{base}[{}]", len + 1)).is_none());
        }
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
