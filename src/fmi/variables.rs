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

use super::model_exchange::{JIB, STATES};
use super::run::{Run, Signal};
use super::settings::{FMU_MAX_MODES, Inputs, Settings, position};
pub use crate::registry::{ENUMERATIONS as ENUM_TYPES, Enumeration, Item, Unit, Value as Start};
use crate::registry::{Kind, SETTINGS};

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    /// Model Exchange's derivative variables and the Ψ quadrature state.
    Local,
    /// The independent variable `time` (FMI 3.0 requires one; FMI 2.0 allows it).
    Independent,
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    /// Changes at communication points only (Integer and Boolean outputs).
    Discrete,
    Continuous,
}

/// FMI `initial` (None: no attribute, as for inputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
    None,
}

/// The FMI type of a variable.
#[derive(Clone, Copy, Debug)]
pub enum Type {
    Real(Unit),
    Integer { min: i32, max: i32 },
    Boolean,
    Enumeration(&'static Enumeration),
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

    /// The FMI 3.0 type name (the element in the XML and the `fmi3Get…` that reads it).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            Type::Real(_) => "Float64",
            Type::Integer { .. } => "Int32",
            Type::Boolean => "Boolean",
            Type::Enumeration(_) => "Enumeration (get and set as Int64)",
            Type::String => "String",
        }
    }
}

/// A variable's type and how its value is read and written, in one.
#[derive(Clone, Copy)]
pub enum Access {
    /// A parameter: the registry's setting at this position of [`SETTINGS`]; its type,
    /// unit and range are the setting's.
    Setting(usize),
    /// A Real input.
    Input { unit: Unit, get: fn(&Inputs) -> f64, set: fn(&mut Inputs, f64) },
    /// A Real output or calculated parameter; the `usize` is the element index of an array.
    Real { unit: Unit, get: fn(&Run, &Inputs, usize) -> f64 },
    /// An Integer calculated parameter or output.
    Integer { min: i32, max: i32, get: fn(&Run, usize) -> i32 },
    /// An Enumeration calculated parameter: an item value of `of`.
    Enumeration { of: &'static Enumeration, get: fn(&Run) -> i32 },
    /// A Boolean output.
    Boolean { get: fn(&Run, &Inputs) -> bool },
    /// The independent variable: the instance's time \[s\].
    Time,
}

/// A known an output or a derivative depends on (`<ModelStructure>`): the input or a group
/// of continuous states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Known {
    /// `u_acc_ext`.
    Input,
    /// `x_target` (a change re-plans `command = target` at the communication point).
    XTarget,
    Theta,
    ThetaDot,
    /// Every `q[k]`.
    Q,
    /// Every `q_dot[k]`.
    QDot,
    /// The `q_dot[k]` of the row's own element.
    SameQDot,
    V,
    PsiIntegral,
}

/// The plant's states and the input: what the accelerations (eqs. 3a, 3b) depend on.
const ACCELERATIONS: &[Known] = &[Known::Theta, Known::Q, Known::ThetaDot, Known::QDot, Known::Input];

/// One ScalarVariable.
#[derive(Clone, Copy)]
pub struct Variable {
    pub name: &'static str,
    /// The value reference (published: never changes, see the module docs).
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    pub description: &'static str,
    /// Element index (0-based) for array elements such as `q[3]` (2), a signal's place in
    /// [`Run::signals`], else 0.
    pub element: usize,
    pub access: Access,
    /// Model Exchange: the value reference of the continuous state this variable is the
    /// derivative of.
    pub derivative_of: Option<u32>,
    /// What an output or a derivative depends on (`dependencies` in `<ModelStructure>`); the
    /// outputs that are continuous states depend on nothing else.
    pub depends: &'static [Known],
}

impl Variable {
    /// The FMI type (for a parameter: its setting's, with the FMU's range).
    pub fn ty(&self) -> Type {
        match self.access {
            Access::Setting(at) => match SETTINGS[at].kind {
                Kind::Real { unit, .. } => Type::Real(unit),
                Kind::Count { min, fmu_max, .. } => Type::Integer { min, max: fmu_max },
                Kind::Choice { of, .. } => Type::Enumeration(of),
                Kind::Flag { .. } => Type::Boolean,
                Kind::Text { .. } => Type::String,
            },
            Access::Input { unit, .. } | Access::Real { unit, .. } => Type::Real(unit),
            Access::Integer { min, max, .. } => Type::Integer { min, max },
            Access::Enumeration { of, .. } => Type::Enumeration(of),
            Access::Boolean { .. } => Type::Boolean,
            Access::Time => Type::Real(Unit::S),
        }
    }

    /// The start value (from the defaults), for variables that have one.
    pub fn start(&self) -> Option<Start> {
        match self.access {
            Access::Setting(at) => Settings::default().get(at).cloned(),
            Access::Input { get, .. } => Some(Start::Real(get(&Inputs::default()))),
            Access::Real { .. }
            | Access::Integer { .. }
            | Access::Enumeration { .. }
            | Access::Boolean { .. }
            | Access::Time => None,
        }
    }

    /// The registry position of a parameter's setting.
    pub fn access_setting(&self) -> Option<usize> {
        match self.access {
            Access::Setting(at) => Some(at),
            _ => None,
        }
    }

    /// The unit, for Reals.
    pub fn unit(&self) -> Option<Unit> {
        match self.ty() {
            Type::Real(u) => Some(u),
            _ => None,
        }
    }
}

/// Largest number of acceleration steps: `2·30 + 3`.
pub const MAX_STEPS: usize = 2 * FMU_MAX_MODES + 3;
/// Largest number of coupled natural frequencies: `30 + 1`.
pub const MAX_FREQUENCIES: usize = FMU_MAX_MODES + 1;

/// The parameter row of the registry's setting `name`: its name and description.
const fn param(name: &'static str, vr: u32, variability: Variability) -> Variable {
    let at = position(name);
    Variable {
        name: SETTINGS[at].name,
        vr,
        causality: Causality::Parameter,
        variability,
        initial: Initial::Exact,
        description: SETTINGS[at].description,
        element: 0,
        access: Access::Setting(at),
        derivative_of: None,
        depends: &[],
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
        description,
        element,
        access: Access::Real { unit, get },
        derivative_of: None,
        depends: &[],
    }
}

/// The output row `v` depending on `depends`.
const fn depending(v: Variable, depends: &'static [Known]) -> Variable {
    Variable { depends, ..v }
}

/// A Model Exchange derivative variable: `der(state)`, the derivative of the continuous state
/// with value reference `of` (a local, otherwise read like an output).
#[allow(clippy::too_many_arguments)]
const fn derivative(
    name: &'static str,
    vr: u32,
    unit: Unit,
    description: &'static str,
    element: usize,
    get: fn(&Run, &Inputs, usize) -> f64,
    of: u32,
    depends: &'static [Known],
) -> Variable {
    Variable {
        causality: Causality::Local,
        derivative_of: Some(of),
        depends,
        ..output(name, vr, unit, description, element, get)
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
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        ..output(name, vr, unit, description, element, get)
    }
}

/// Parameters (the registry's settings the FMU carries) and the input, in the order of the XML.
const PARAMETERS: [Variable; 37] = {
    use Variability::{Fixed, Tunable};
    [
        param("W", 0, Fixed),
        param("H", 1, Fixed),
        param("h", 2, Fixed),
        param("a", 3, Fixed),
        param("m_c", 4, Fixed),
        param("I_c", 5, Fixed),
        param("rho", 6, Fixed),
        param("zeta", 7, Fixed),
        param("g", 8, Fixed),
        param("d", 9, Fixed),
        param("v_max", 10, Fixed),
        param("a_max", 11, Fixed),
        param("n_modes", 12, Fixed),
        param("n_design", 13, Fixed),
        param("h_design", 14, Fixed),
        param("a_design", 15, Fixed),
        param("command", 16, Fixed),
        param("sine_terms", 17, Fixed),
        param("shaper_modes", 18, Fixed),
        param("v_tol", 19, Fixed),
        param("robust_h", 20, Fixed),
        param("robust_a", 21, Fixed),
        param("robust_samples", 22, Fixed),
        param("robust_tol", 23, Fixed),
        param("spill_max", 24, Fixed),
        param("t_a_target", 25, Fixed),
        param("dtau", 26, Fixed),
        param("dtau_grid", 27, Fixed),
        param("decel", 28, Fixed),
        param("model", 29, Fixed),
        param("replan", 30, Fixed),
        param("maneuver", 31, Fixed),
        param("theta_0", 32, Fixed),
        param("theta_dot_0", 33, Fixed),
        param("q1_0", 34, Fixed),
        param("rtol", 35, Tunable),
        Variable {
            name: "u_acc_ext",
            vr: 36,
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: Initial::None,
            description: "Jib acceleration when command = external, held constant over each communication step",
            element: 0,
            access: Access::Input { unit: Unit::MPerS2, get: |i| i.u_acc_ext, set: |i, v| i.u_acc_ext = v },
            derivative_of: None,
            depends: &[],
        },
    ]
};

/// A signal's value: its element is its place in [`Run::signals`].
fn signal(r: &Run, i: &Inputs, k: usize) -> f64 {
    r.signals(i)[k]
}

/// The value reference of the first signal: the signals' are consecutive from it on.
pub const FIRST_SIGNAL: u32 = SIGNALS[0].vr;

/// The signals, in the order of the XML and of [`Signal`] (each one's element is its place).
const SIGNALS: [Variable; 9] = {
    use Unit::*;
    [
        output("x", 37, M, "Jib position", Signal::X as usize, signal),
        output("v", 38, MPerS, "Jib velocity", Signal::V as usize, signal),
        depending(
            output(
                "u_acc",
                39,
                MPerS2,
                "Jib acceleration (target, joystick: the piece in force over the coming communication step)",
                Signal::UAcc as usize,
                signal,
            ),
            &[Known::Input, Known::XTarget],
        ),
        output("theta", 40, Rad, "Swing angle of the container", Signal::Theta as usize, signal),
        output("theta_dot", 41, RadPerS, "Swing rate of the container", Signal::ThetaDot as usize, signal),
        depending(
            output(
                "delta",
                42,
                M,
                "Wave height at the wall, sum of q_i (eq. 2)",
                Signal::Delta as usize,
                signal,
            ),
            &[Known::Q],
        ),
        depending(
            output(
                "F_wall",
                43,
                NPerM,
                "Sloshing force on the wall per metre of container depth (the liquid mass m_f = rho W h is per metre), m_f g sin(theta) + (1/2) sum(k_i q_i + c_i q_dot_i) (eq. 11)",
                Signal::FWall as usize,
                signal,
            ),
            &[Known::Theta, Known::Q, Known::QDot],
        ),
        depending(
            output(
                "vib_amp",
                44,
                One,
                "Residual vibration amplitude of the current state (eq. 15): sqrt(theta^2 + (theta_dot/omega_n1)^2) + (1/h) sum sqrt(q_i^2 + (q_dot_i/omega_n,i+1)^2)",
                Signal::VibAmp as usize,
                signal,
            ),
            &[Known::Theta, Known::Q, Known::ThetaDot, Known::QDot],
        ),
        depending(
            output(
                "psi",
                45,
                Mm,
                "RMS of delta over [0, min(t, t_a)] (over the whole run so far for command = external)",
                Signal::Psi as usize,
                signal,
            ),
            &[Known::PsiIntegral],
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
            "Step length of the acceleration stage (TORB: its acceleration time, v_f/a_max: v_max/a_max, or sqrt(d/a_max) for a move shorter than v_max^2/a_max; sine: the fitted MSIC's; robust: dtau_grid; 0 for external, tozv and the shaped commands zvmm, zv, zvd, zvdd, ei, ei2, mzv, which have no equal steps)",
            0,
            |r, _, _| r.dtau(),
        ),
        calculated(
            "robust_worst",
            109,
            Percent,
            "robust and auto: worst residual of the command used over the sampled plants (linear model), in percent of TORB's on each (0 for the other commands)",
            0,
            |r, _, _| r.robust_worst,
        ),
        Variable {
            name: "steps",
            vr: 110,
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            initial: Initial::Calculated,
            description: "Number m of acceleration steps (MSIC: 2 n_design + 3; TORB: 1; sine: the 63 of the fitted 30-mode MSIC; robust: t_a/dtau_grid, the first 63 in A[k]; external, tozv and the shaped commands: 0) [-]",
            element: 0,
            access: Access::Integer { min: 0, max: i32::MAX, get: |r, _| r.amplitudes().len() as i32 },
            derivative_of: None,
            depends: &[],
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

/// Rows `der(NAME[k])` of Model Exchange, derivative of the state with value reference
/// `OF + k - 1`, made like [`array_rows`].
macro_rules! derivative_rows {
    ($name:literal, $first:literal, $of:literal, $unit:expr, $head:literal, $tail:literal, $get:expr, $depends:expr; $($k:literal)*) => {
        [$(derivative(concat!("der(", $name, "[", $k, "])"), $first + $k - 1, $unit, concat!($head, $k, $tail), $k - 1, $get, $of + $k - 1, $depends)),*]
    };
}

/// Model Exchange: `der(theta)`; its order with the other derivative rows is the order of the
/// continuous states ([`super::model_exchange`]).
const DER_THETA: [Variable; 1] = [derivative(
    "der(theta)",
    205,
    Unit::RadPerS,
    "Derivative of theta, the swing rate (Model Exchange)",
    0,
    |r, i, _| r.derivative(i, 0),
    40,
    &[Known::ThetaDot],
)];

/// `der(q[1..30])`.
const DER_Q: [Variable; FMU_MAX_MODES] = derivative_rows!("q", 206, 46, Unit::MPerS, "Derivative of sloshing mode ",
    "'s displacement (Model Exchange; 0 beyond n_modes)", |r, i, k| r.derivative(i, 1 + k), &[Known::SameQDot];
    1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30);

/// `der(theta_dot)`.
const DER_THETA_DOT: [Variable; 1] = [derivative(
    "der(theta_dot)",
    236,
    Unit::RadPerS2,
    "Swing acceleration of the container, eq. (3a) (Model Exchange)",
    0,
    |r, i, _| r.derivative(i, FMU_MAX_MODES + 1),
    41,
    ACCELERATIONS,
)];

/// `der(q_dot[1..30])`.
const DER_Q_DOT: [Variable; FMU_MAX_MODES] = derivative_rows!("q_dot", 237, 76, Unit::MPerS2, "Acceleration of sloshing mode ",
    ", eq. (3b) (Model Exchange; 0 beyond n_modes)", |r, i, k| r.derivative(i, FMU_MAX_MODES + 2 + k), ACCELERATIONS;
    1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30);

/// `der(x)`, `der(v)`, the Ψ quadrature and its derivative.
const DER_JIB_PSI: [Variable; 4] = [
    derivative(
        "der(x)",
        267,
        Unit::MPerS,
        "Derivative of x, the jib velocity (Model Exchange)",
        0,
        |r, i, _| r.derivative(i, JIB),
        37,
        &[Known::V],
    ),
    derivative(
        "der(v)",
        268,
        Unit::MPerS2,
        "Derivative of v, the jib acceleration: the command's, or u_acc_ext for command = external (Model Exchange)",
        0,
        |r, i, _| r.derivative(i, JIB + 1),
        38,
        &[Known::Input],
    ),
    Variable {
        name: "psi_integral",
        vr: 269,
        causality: Causality::Local,
        variability: Variability::Continuous,
        initial: Initial::Calculated,
        description: "Integral of delta^2 over [0, min(t, t_a)], a continuous state of Model Exchange (psi = sqrt(psi_integral / min(t, t_a)))",
        element: 0,
        access: Access::Real { unit: Unit::M2S, get: |r, _, _| r.state(STATES - 1) },
        derivative_of: None,
        depends: &[],
    },
    derivative(
        "der(psi_integral)",
        270,
        Unit::M2,
        "delta^2 before t_a, 0 after it (Model Exchange)",
        0,
        |r, i, _| r.derivative(i, STATES - 1),
        269,
        &[Known::Q],
    ),
];

/// The independent variable. FMI 3.0 requires one (`causality="independent"`); FMI 2.0
/// allows it too, so both descriptions carry the same row. Read-only: the time moves with
/// the steps (and starts at the experiment's start time).
const TIME: [Variable; 1] = [Variable {
    name: "time",
    vr: 271,
    causality: Causality::Independent,
    variability: Variability::Continuous,
    initial: Initial::None,
    description: "Simulation time",
    element: 0,
    access: Access::Time,
    derivative_of: None,
    depends: &[],
}];

/// The live commands `target` and `joystick`: their parameter, inputs and outputs.
const LIVE: [Variable; 8] = {
    use Unit::*;
    const fn input(
        name: &'static str,
        vr: u32,
        unit: Unit,
        description: &'static str,
        get: fn(&Inputs) -> f64,
        set: fn(&mut Inputs, f64),
    ) -> Variable {
        Variable {
            name,
            vr,
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: Initial::None,
            description,
            element: 0,
            access: Access::Input { unit, get, set },
            derivative_of: None,
            depends: &[],
        }
    }
    const fn discrete(v: Variable) -> Variable {
        Variable { variability: Variability::Discrete, depends: &[Known::XTarget], ..v }
    }
    [
        param("live_shaper", 272, Variability::Fixed),
        input(
            "x_target",
            273,
            M,
            "command = target: the target position. Whenever it differs at a communication point from the last target tried by more than 1e-12 max(1, |x_target|) (and at initialization), the unit re-plans from its own state (jib x and v, swing and slosh as simulated) the shortest move on dtau_grid to rest at x_target on the linear design model, |u_acc| <= a_max, |v| <= v_max (robust over robust_h, robust_a when either is > 0); at most MAX_REPLAN_STEPS = 20000 grid steps, a feasibility LP per length tried by galloping and bisection. Corrections of the moving plan every replan_interval are re-plans to the same target. A step that re-plans may allocate and takes about 0.04 s for a move of 1.2 m (robust: 0.08 s), growing with the plan's length to about 3 s near the bound (a 57 m move; robust, 30 m: 5 s); a correction about 5 ms; steps without a change allocate nothing. A target that cannot be re-planned keeps the plan in force: fmi2Warning and a logStatusWarning message with the reason; it is not tried again until x_target changes",
            |i| i.x_target,
            |i, v| i.x_target = v,
        ),
        input(
            "v_demand",
            274,
            MPerS,
            "command = joystick: the operator's speed demand, limited to v_max, ramped at a_max and convolved with the positive shaper live_shaper on the plant's coupled frequencies; sampled every dtau_grid, each sample taking the value held over the communication step that reaches it (a delay of at most one communication step)",
            |i| i.v_demand,
            |i, v| i.v_demand = v,
        ),
        depending(
            output(
                "x_target_used",
                275,
                M,
                "command = target: the target of the plan in force (the last x_target re-planned successfully); 0 for the other commands",
                0,
                |r, _, _| r.x_target_used(),
            ),
            &[Known::XTarget],
        ),
        Variable {
            name: "moving",
            vr: 276,
            causality: Causality::Output,
            variability: Variability::Discrete,
            initial: Initial::Calculated,
            description: "Whether the jib still moves: target: before the planned arrival; joystick: while the ramp or the shaper's delayed accelerations are nonzero; a designed command: before its end; external: while u_acc_ext or v is nonzero",
            element: 0,
            access: Access::Boolean { get: |r, i| r.moving(i) },
            derivative_of: None,
            depends: &[Known::XTarget],
        },
        discrete(output(
            "t_arrival",
            277,
            S,
            "command = target: the planned arrival at rest of the plan in force; a designed command: its end (start time + T); 0 for external and joystick",
            0,
            |r, _, _| r.arrival(),
        )),
        Variable {
            name: "replans",
            vr: 278,
            causality: Causality::Output,
            variability: Variability::Discrete,
            initial: Initial::Calculated,
            description: "command = target: successful re-plans to a new target so far, the one at initialization included (corrections every replan_interval not counted); 0 for the other commands [-]",
            element: 0,
            access: Access::Integer { min: 0, max: i32::MAX, get: |r, _| r.replans() },
            derivative_of: None,
            depends: &[Known::XTarget],
        },
        param("replan_interval", 279, Variability::Fixed),
    ]
};

/// `command = auto`: the command it chose.
const CHOICE: [Variable; 1] = [Variable {
    name: "command_used",
    vr: 280,
    causality: Causality::CalculatedParameter,
    variability: Variability::Fixed,
    initial: Initial::Calculated,
    description: "The command that drives the jib: for command = auto the one it chose (the fastest whose worst residual over the sampled plants of robust_h, robust_a and robust_samples is within robust_tol; robust_worst is that worst case), for a maneuver script its first move's command, otherwise command itself",
    element: 0,
    access: Access::Enumeration { of: &crate::registry::COMMAND_ENUM, get: |r| r.command_used },
    derivative_of: None,
    depends: &[],
}];

/// The groups of rows, in the order of the XML.
const GROUPS: [&[Variable]; 16] = [
    &PARAMETERS,
    &SIGNALS,
    &Q,
    &Q_DOT,
    &DESIGN,
    &AMPLITUDES,
    &OMEGA_N_SWING,
    &OMEGA_N_SLOSH,
    &DER_THETA,
    &DER_Q,
    &DER_THETA_DOT,
    &DER_Q_DOT,
    &DER_JIB_PSI,
    &TIME,
    &LIVE,
    &CHOICE,
];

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

    /// The fast read of a signal takes its value reference's offset from the first as its place.
    #[test]
    fn the_signals_are_consecutive_in_the_order_of_their_places() {
        for (k, v) in SIGNALS.iter().enumerate() {
            assert_eq!((v.vr, v.element), (FIRST_SIGNAL + k as u32, k), "{}", v.name);
            assert_eq!(by_reference(v.vr).map(|v| v.name), Some(v.name));
        }
        assert_eq!(SIGNALS.len(), Signal::COUNT);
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
            match v.access {
                Access::Setting(at) => {
                    let mut s = Settings::default();
                    let new = match v.ty() {
                        Type::Real(_) => Start::Real(12.5),
                        Type::Integer { .. } | Type::Enumeration(_) => Start::Integer(17),
                        Type::Boolean => Start::Boolean(true),
                        Type::String => Start::String("x.rhai".into()),
                    };
                    assert!(s.set(at, new.clone()).is_some(), "{}: the row's type is the setting's", v.name);
                    assert_eq!(s.get(at), Some(&new), "{}", v.name);
                }
                Access::Input { get, set, .. } => {
                    let mut i = Inputs::default();
                    set(&mut i, 0.25);
                    assert_eq!(get(&i), 0.25, "{}", v.name);
                }
                Access::Real { .. }
                | Access::Integer { .. }
                | Access::Enumeration { .. }
                | Access::Boolean { .. }
                | Access::Time => {}
            }
        }
    }

    #[test]
    fn every_fmu_setting_of_the_registry_has_one_row_with_its_name() {
        for (at, s) in SETTINGS.iter().enumerate() {
            let rows: Vec<&Variable> = table().iter().filter(|v| v.access_setting() == Some(at)).collect();
            if s.on.fmu {
                assert_eq!(rows.len(), 1, "{} must have one parameter row", s.name);
                assert_eq!(rows[0].name, s.name);
                assert_eq!(rows[0].description, s.description);
            } else {
                assert!(rows.is_empty(), "{} is not an FMU setting", s.name);
            }
        }
    }
}
