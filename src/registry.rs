//! Every setting and every command, declared once (metadata only: no FMI
//! types). The FMU's parameter rows, enumerations and range checks, the
//! command line's options, the rhai constructors and the documentation are
//! built from this module or checked against it by tests.
//!
//! A setting has a name (the same in the FMU, rhai's maps, the command line
//! and serde), a kind that carries its type, unit, range and how to read and
//! write it in a [`Config`], a description, and the interfaces it appears in.
//! Defaults are not written here: they are read from [`Config::default`],
//! which takes them from the core's `Default` impls. Integer ranges are the
//! core's constants; the FMU narrows `n_modes` and `n_design` to the 30 modes
//! whose outputs it exposes (`q[1]..q[30]`, `A[1]..A[63]`), and says so.
//!
//! Adding a parameter: its field in the core type that holds it (`Params`,
//! `DesignSpec` or [`RunSettings`]) with its default, one [`Setting`] in
//! [`SETTINGS`], and (if the FMU carries it) one row in `fmi/variables.rs`
//! with a new value reference.

pub use crate::command::catalog::{
    COMMANDS, CommandEntry, CommandKind, EXTERNAL, INPUT_COMMANDS, JOYSTICK, TARGET,
};
use crate::command::{Decel, DesignSpec, MAX_ROBUST_SAMPLES, MAX_SINE_TERMS, ShaperKind};
use crate::model::{MAX_MODES, ModelKind, Params};
use crate::sim::Tolerances;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Most sloshing modes the FMU exposes (`q[1]..q[30]`).
pub const FMU_MODES: usize = 30;

/// A unit of the settings and signals.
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
    RadPerS2,
    M2,
    M2S,
    N,
    /// Newton per metre: a force per metre of container depth (the 2-D model's `m_f = ρWh`).
    NPerM,
    Percent,
}

impl Unit {
    /// The unit's name (FMI's `<Unit name>`).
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
            Unit::RadPerS2 => "rad/s2",
            Unit::M2 => "m2",
            Unit::M2S => "m2.s",
            Unit::N => "N",
            Unit::NPerM => "N/m",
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
            Unit::RadPerS2 => ([0, 0, -2, 1], 1.0),
            Unit::M2 => ([0, 2, 0, 0], 1.0),
            Unit::M2S => ([0, 2, 1, 0], 1.0),
            Unit::N => ([1, 1, -2, 0], 1.0),
            Unit::NPerM => ([1, 0, -2, 0], 1.0),
            Unit::Percent => ([0, 0, 0, 0], 0.01),
        }
    }
}

/// One item of an enumeration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Item {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// An enumeration: its items by name and value.
#[derive(Debug)]
pub struct Enumeration {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [Item],
}

impl Enumeration {
    /// The item with value `v`.
    pub fn by_value(&self, v: i32) -> Option<&'static Item> {
        self.items.iter().find(|i| i.value == v)
    }

    /// The item called `name`.
    pub fn by_name(&self, name: &str) -> Option<&'static Item> {
        self.items.iter().find(|i| i.name == name)
    }

    /// What is allowed, for messages: `1 (negated) or 2 (mirrored)`, `one of 1 (torb), …`.
    pub fn allowed(&self) -> String {
        let items: Vec<String> = self.items.iter().map(|i| format!("{} ({})", i.value, i.name)).collect();
        match items.as_slice() {
            [a, b] => format!("{a} or {b}"),
            _ => format!("one of {}", items.join(", ")),
        }
    }

    /// The item names, comma-separated.
    pub fn names(&self) -> String {
        self.items.iter().map(|i| i.name).collect::<Vec<_>>().join(", ")
    }
}

/// The FMU's `CommandKind`: the catalogue's commands and the input-driven `external`,
/// `target` and `joystick`, by value.
pub static COMMAND_ENUM: Enumeration =
    Enumeration { name: "CommandKind", description: "Jib acceleration command", items: &COMMAND_ITEMS };

static COMMAND_ITEMS: [Item; COMMANDS.len() + INPUT_COMMANDS.len()] = {
    let mut items = [Item { name: EXTERNAL.0, value: EXTERNAL.1, description: EXTERNAL.2 };
        COMMANDS.len() + INPUT_COMMANDS.len()];
    // in the order of the values, the input-driven ones at their own
    let mut value = 1;
    while value <= items.len() as i32 {
        let mut i = 0;
        while i < COMMANDS.len() {
            if COMMANDS[i].value == value {
                let e = &COMMANDS[i];
                items[value as usize - 1] = Item { name: e.name, value: e.value, description: e.description };
            }
            i += 1;
        }
        let mut i = 0;
        while i < INPUT_COMMANDS.len() {
            let (name, v, description) = INPUT_COMMANDS[i];
            if v == value {
                items[value as usize - 1] = Item { name, value: v, description };
            }
            i += 1;
        }
        value += 1;
    }
    items
};

/// `ShaperKind`: the positive shaper of `command = joystick` (`live_shaper`).
pub static SHAPER_ENUM: Enumeration = Enumeration {
    name: "ShaperKind",
    description: "Positive input shaper of a live speed demand",
    items: &[
        Item { name: "zv", value: 1, description: "zero vibration: 2 impulses over half a period per mode" },
        Item {
            name: "zvd",
            value: 2,
            description: "zero vibration and derivative: 3 impulses over a period",
        },
        Item {
            name: "zvdd",
            value: 3,
            description: "ZVD and second derivative: 4 impulses over 1.5 periods",
        },
        Item {
            name: "ei",
            value: 4,
            description: "extra-insensitive: v_tol at the design frequency, 3 impulses",
        },
        Item {
            name: "ei2",
            value: 5,
            description: "two-hump extra-insensitive: 4 impulses over 1.5 periods",
        },
        Item { name: "mzv", value: 6, description: "modified ZV: 3 impulses over 0.75 periods" },
    ],
};

/// `DecelKind`: how the deceleration stage is built from the acceleration steps.
pub static DECEL_ENUM: Enumeration = Enumeration {
    name: "DecelKind",
    description: "Deceleration stage of the MSIC",
    items: &[
        Item {
            name: "negated",
            value: 1,
            description: "-A_1..-A_m: cancels the acceleration stage on the linear model",
        },
        Item { name: "mirrored", value: 2, description: "-A_m..-A_1: the paper's mirrored velocity profile" },
    ],
};

/// `ModelKind`: which equations of motion the plant integrates.
pub static MODEL_ENUM: Enumeration = Enumeration {
    name: "ModelKind",
    description: "Equations of motion of the plant",
    items: &[
        Item { name: "nonlinear", value: 1, description: "the paper's eqs. (3a), (3b)" },
        Item { name: "linear", value: 2, description: "the linearised eqs. (5a), (5b)" },
    ],
};

/// The enumerations, in the order of the FMU's `<TypeDefinitions>`.
pub static ENUMERATIONS: [&Enumeration; 4] = [&COMMAND_ENUM, &DECEL_ENUM, &MODEL_ENUM, &SHAPER_ENUM];

/// A core enumeration and its registry items.
pub trait Choice: Copy + PartialEq + 'static {
    const ENUM: &'static Enumeration;
    /// Every variant, in the order of `ENUM.items` (a test holds the two in step).
    const ALL: &'static [Self];

    /// The place of this variant's item in `ENUM.items`: an exhaustive match in each impl,
    /// so a new variant does not compile without its item.
    fn index(self) -> usize;

    /// The item of this variant.
    fn item(self) -> &'static Item {
        &Self::ENUM.items[self.index()]
    }

    /// The variant with value `v`, None for a value that names no item.
    fn from_value(v: i32) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.item().value == v)
    }

    /// The variant called `name`.
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.item().name == name)
    }
}

impl Choice for Decel {
    const ENUM: &'static Enumeration = &DECEL_ENUM;
    const ALL: &'static [Self] = &[Decel::Negated, Decel::Mirrored];

    fn index(self) -> usize {
        match self {
            Decel::Negated => 0,
            Decel::Mirrored => 1,
        }
    }
}

impl Choice for ModelKind {
    const ENUM: &'static Enumeration = &MODEL_ENUM;
    const ALL: &'static [Self] = &[ModelKind::Nonlinear, ModelKind::Linear];

    fn index(self) -> usize {
        match self {
            ModelKind::Nonlinear => 0,
            ModelKind::Linear => 1,
        }
    }
}

impl Choice for ShaperKind {
    const ENUM: &'static Enumeration = &SHAPER_ENUM;
    /// The shapers' one order (the catalogue's and the FMU values').
    const ALL: &'static [Self] = &ShaperKind::ALL;

    fn index(self) -> usize {
        match self {
            ShaperKind::Zv => 0,
            ShaperKind::Zvd => 1,
            ShaperKind::Zvdd => 2,
            ShaperKind::Ei => 3,
            ShaperKind::Ei2 => 4,
            ShaperKind::Mzv => 5,
        }
    }
}

/// What drives the FMU's jib when no command is designed at initialization.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum InputDrive {
    /// A command designed at initialization (`command` is a catalogue command).
    #[default]
    Designed,
    /// `command = external`: the jib follows the input `u_acc_ext`.
    External,
    /// `command = target`: re-plans to rest at the input `x_target` whenever it changes.
    Target,
    /// `command = joystick`: the input `v_demand` shaped live by `live_shaper`.
    Joystick,
}

impl InputDrive {
    /// The drive of the FMU value `v` of `CommandKind`; None for a value that is no command.
    pub fn of_value(v: i32) -> Option<InputDrive> {
        match v {
            _ if v == EXTERNAL.1 => Some(InputDrive::External),
            _ if v == TARGET.1 => Some(InputDrive::Target),
            _ if v == JOYSTICK.1 => Some(InputDrive::Joystick),
            _ if COMMANDS.iter().any(|e| e.value == v) => Some(InputDrive::Designed),
            _ => None,
        }
    }

    /// Its FMU value, None for a designed command.
    pub fn value(self) -> Option<i32> {
        match self {
            InputDrive::Designed => None,
            InputDrive::External => Some(EXTERNAL.1),
            InputDrive::Target => Some(TARGET.1),
            InputDrive::Joystick => Some(JOYSTICK.1),
        }
    }
}

/// The run settings beside the plant (`Params`) and the design (`DesignSpec`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSettings {
    pub model: ModelKind,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Initial swing angle \[rad\], swing rate [rad/s], displacement of slosh mode 1 \[m\].
    pub theta_0: f64,
    pub theta_dot_0: f64,
    pub q1_0: f64,
    /// Maneuver script (the FMU's `maneuver`; empty: one move over `d`).
    pub maneuver: String,
    /// The FMU's input-driven commands (`external`, `target`, `joystick`): nothing is designed
    /// at initialization.
    pub input: InputDrive,
    /// The positive shaper of `command = joystick`.
    pub live_shaper: ShaperKind,
    /// `command = target`: interval of the corrections of a moving plan \[s\] (0: none).
    pub replan_interval: f64,
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            model: ModelKind::default(),
            rtol: Tolerances::default().rtol,
            theta_0: 0.0,
            theta_dot_0: 0.0,
            q1_0: 0.0,
            maneuver: String::new(),
            input: InputDrive::Designed,
            live_shaper: ShaperKind::Zvd,
            replan_interval: crate::command::DEFAULT_CORRECTION,
        }
    }
}

/// Everything the settings set: the plant and move, the command design, the run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Config {
    pub params: Params,
    pub spec: DesignSpec,
    pub run: RunSettings,
}

/// Where a setting appears.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct On {
    /// A parameter of the FMU.
    pub fmu: bool,
    /// A key of rhai's maps (`crane(#{..})`, a command's options, `simulate`'s options).
    pub script: bool,
    /// An option of `crane design` / `crane simulate`.
    pub cli: bool,
}

const ALL: On = On { fmu: true, script: true, cli: true };
const FMU_ONLY: On = On { fmu: true, script: false, cli: false };
const NOT_CLI: On = On { fmu: true, script: true, cli: false };
const NOT_FMU: On = On { fmu: false, script: true, cli: true };
/// The unit and the command line (`crane simulate --command target/joystick`); rhai's live
/// commands take these as their own options.
const NOT_SCRIPT: On = On { fmu: true, script: false, cli: true };

/// The group a setting is listed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    Plant,
    Maneuver,
    Design,
    Run,
}

/// A setting's type, with its unit or range and how it is read and written in a [`Config`].
#[derive(Clone, Copy)]
pub enum Kind {
    /// A real number; its range is checked by the core (`Params::validate`, …).
    Real { unit: Unit, get: fn(&Config) -> f64, set: fn(&mut Config, f64) },
    /// A count from `min` to `max` (the FMU: to `fmu_max`); `zero` says what 0 means.
    Count {
        min: i32,
        max: i32,
        fmu_max: i32,
        zero: &'static str,
        get: fn(&Config) -> usize,
        set: fn(&mut Config, usize),
    },
    /// An item of an enumeration, by value.
    /// `set` answers None for a value that names no variant (never a default in its place).
    Choice { of: &'static Enumeration, get: fn(&Config) -> i32, set: fn(&mut Config, i32) -> Option<()> },
    /// true or false.
    Flag { get: fn(&Config) -> bool, set: fn(&mut Config, bool) },
    /// Text.
    Text { get: fn(&Config) -> &str, set: fn(&mut Config, &str) },
}

/// One setting.
#[derive(Clone, Copy)]
pub struct Setting {
    pub name: &'static str,
    pub group: Group,
    pub kind: Kind,
    pub description: &'static str,
    pub on: On,
}

/// A setting's value, typed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => write!(f, "{s:?}"),
        }
    }
}

/// A value a setting does not allow.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("setting {name} = {value} is not allowed: it must be {allowed}")]
pub struct SettingError {
    pub name: &'static str,
    pub value: String,
    pub allowed: String,
}

/// Which interface checks a count: the FMU narrows some ranges to its exposed slots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    Fmu,
    Core,
}

impl Setting {
    /// The value in `c`.
    pub fn read(&self, c: &Config) -> Value {
        match self.kind {
            Kind::Real { get, .. } => Value::Real(get(c)),
            Kind::Count { get, .. } => Value::Integer(i32::try_from(get(c)).unwrap_or(i32::MAX)),
            Kind::Choice { get, .. } => Value::Integer(get(c)),
            Kind::Flag { get, .. } => Value::Boolean(get(c)),
            Kind::Text { get, .. } => Value::String(get(c).to_string()),
        }
    }

    /// The default value (from the core's `Default` impls).
    pub fn default_value(&self) -> Value {
        self.read(&Config::default())
    }

    /// The unit of a real setting.
    pub fn unit(&self) -> Option<Unit> {
        match self.kind {
            Kind::Real { unit, .. } => Some(unit),
            _ => None,
        }
    }

    /// The range of a count as `at`'s interface allows it.
    pub fn count_range(&self, at: Interface) -> Option<(i32, i32)> {
        match self.kind {
            Kind::Count { min, max, fmu_max, .. } => {
                Some((min, if at == Interface::Fmu { fmu_max } else { max }))
            }
            _ => None,
        }
    }

    /// What is allowed, in words, for counts and enumerations (reals: the core's rules).
    pub fn allowed(&self, at: Interface) -> String {
        match self.kind {
            Kind::Real { .. } => "a finite number".to_string(),
            Kind::Count { min, zero, .. } => {
                let (_, max) = self.count_range(at).unwrap_or((min, min));
                let zero = if min == 0 && !zero.is_empty() { format!(" ({zero})") } else { String::new() };
                format!("an integer from {min}{zero} to {max}")
            }
            Kind::Choice { of, .. } => of.allowed(),
            Kind::Flag { .. } => "true or false".to_string(),
            Kind::Text { .. } => "text".to_string(),
        }
    }

    fn error(&self, value: &Value, at: Interface) -> SettingError {
        SettingError { name: self.name, value: value.to_string(), allowed: self.allowed(at) }
    }

    /// Writes `value` into `c`, checking counts and enumerations (the FMU's slots when
    /// `at` is the FMU) and the value's type.
    pub fn write(&self, c: &mut Config, value: &Value, at: Interface) -> Result<(), SettingError> {
        match (self.kind, value) {
            (Kind::Real { set, .. }, Value::Real(x)) => set(c, *x),
            (Kind::Count { set, .. }, Value::Integer(v)) => {
                let (lo, hi) = self.count_range(at).unwrap_or((0, 0));
                if !(lo..=hi).contains(v) {
                    return Err(self.error(value, at));
                }
                set(c, *v as usize)
            }
            (Kind::Choice { of, set, .. }, Value::Integer(v)) => {
                if of.by_value(*v).is_none() || set(c, *v).is_none() {
                    return Err(self.error(value, at));
                }
            }
            (Kind::Flag { set, .. }, Value::Boolean(b)) => set(c, *b),
            // a C string cannot carry a NUL, nor can a text every interface reads back
            (Kind::Text { .. }, Value::String(s)) if s.contains('\0') => {
                return Err(SettingError {
                    name: self.name,
                    value: format!("{s:?}"),
                    allowed: "text without a NUL character".into(),
                });
            }
            (Kind::Text { set, .. }, Value::String(s)) => set(c, s),
            _ => return Err(self.error(value, at)),
        }
        Ok(())
    }

    /// Reads a value from text: a number, an integer, an item's name (or value), true/false.
    pub fn parse(&self, text: &str) -> Result<Value, SettingError> {
        let bad = || SettingError {
            name: self.name,
            value: text.to_string(),
            allowed: self.allowed(Interface::Core),
        };
        let text = text.trim();
        Ok(match self.kind {
            Kind::Real { .. } => Value::Real(text.parse().map_err(|_| bad())?),
            Kind::Count { .. } => Value::Integer(text.parse().map_err(|_| bad())?),
            Kind::Choice { of, .. } => match of.by_name(text) {
                Some(item) => Value::Integer(item.value),
                None => Value::Integer(text.parse().map_err(|_| bad())?),
            },
            Kind::Flag { .. } => Value::Boolean(text.parse().map_err(|_| bad())?),
            Kind::Text { .. } => Value::String(text.to_string()),
        })
    }

    /// The default as text (items by name), for help and documentation.
    pub fn default_text(&self) -> String {
        match (self.kind, self.default_value()) {
            (Kind::Choice { of, .. }, Value::Integer(v)) => {
                of.by_value(v).map_or(v.to_string(), |i| i.name.to_string())
            }
            (_, Value::String(s)) => s,
            // the shortest text that reads back to the same number: 1e-9, not 0.000000001
            (_, Value::Real(x)) => {
                let t = format!("{x:?}");
                t.strip_suffix(".0").map(str::to_string).unwrap_or(t)
            }
            (_, v) => v.to_string(),
        }
    }
}

/// The setting called `name`.
pub fn setting(name: &str) -> Option<&'static Setting> {
    SETTINGS.iter().find(|s| s.name == name)
}

const fn real(
    name: &'static str,
    group: Group,
    unit: Unit,
    description: &'static str,
    on: On,
    get: fn(&Config) -> f64,
    set: fn(&mut Config, f64),
) -> Setting {
    Setting { name, group, kind: Kind::Real { unit, get, set }, description, on }
}

#[allow(clippy::too_many_arguments)]
const fn count(
    name: &'static str,
    group: Group,
    (min, max, fmu_max): (i32, usize, usize),
    zero: &'static str,
    description: &'static str,
    on: On,
    get: fn(&Config) -> usize,
    set: fn(&mut Config, usize),
) -> Setting {
    let kind = Kind::Count { min, max: max as i32, fmu_max: fmu_max as i32, zero, get, set };
    Setting { name, group, kind, description, on }
}

fn command_value(c: &Config) -> i32 {
    c.run.input.value().unwrap_or(c.spec.command.entry().value)
}

fn set_command(c: &mut Config, v: i32) -> Option<()> {
    c.run.input = InputDrive::of_value(v)?;
    // an input-driven command designs nothing at initialization; the spec keeps the default kind
    c.spec.command = match COMMANDS.iter().find(|e| e.value == v) {
        Some(e) => e.kind,
        None => DesignSpec::default().command,
    };
    Some(())
}

/// Every setting, in the order of the FMU's parameters.
pub static SETTINGS: [Setting; 40] = {
    use Group::*;
    use Unit::*;
    [
        // Plant (MODEL.md §1, Table 1)
        real(
            "W",
            Plant,
            M,
            "Container width in the direction of motion",
            ALL,
            |c| c.params.width,
            |c, v| c.params.width = v,
        ),
        real("H", Plant, M, "Container height", ALL, |c| c.params.height, |c, v| c.params.height = v),
        real(
            "h",
            Plant,
            M,
            "Liquid fill level (0 < h < H)",
            ALL,
            |c| c.params.level,
            |c, v| c.params.level = v,
        ),
        real(
            "a",
            Plant,
            M,
            "Cable length from the jib to the container top",
            ALL,
            |c| c.params.cable,
            |c, v| c.params.cable = v,
        ),
        real("m_c", Plant, Kg, "Container mass", ALL, |c| c.params.m_c, |c, v| c.params.m_c = v),
        real(
            "I_c",
            Plant,
            KgM2,
            "Container moment of inertia about its centre of mass",
            ALL,
            |c| c.params.i_c,
            |c, v| c.params.i_c = v,
        ),
        real(
            "rho",
            Plant,
            KgPerM3,
            "Liquid density (liquid mass m_f = rho W h per metre of depth)",
            ALL,
            |c| c.params.rho,
            |c, v| c.params.rho = v,
        ),
        real(
            "zeta",
            Plant,
            One,
            "Damping ratio of every sloshing mode (0 <= zeta < 1)",
            ALL,
            |c| c.params.zeta,
            |c, v| c.params.zeta = v,
        ),
        real("g", Plant, MPerS2, "Gravitational acceleration", ALL, |c| c.params.g, |c, v| c.params.g = v),
        // Maneuver
        real(
            "d",
            Maneuver,
            M,
            "Travel distance of the rest-to-rest move",
            ALL,
            |c| c.params.distance,
            |c, v| c.params.distance = v,
        ),
        real(
            "v_max",
            Maneuver,
            MPerS,
            "Maximum (cruise) jib velocity v_f",
            ALL,
            |c| c.params.v_max,
            |c, v| c.params.v_max = v,
        ),
        real(
            "a_max",
            Maneuver,
            MPerS2,
            "Maximum jib acceleration: bound on every |A_k|, TORB's acceleration",
            ALL,
            |c| c.params.a_max,
            |c, v| c.params.a_max = v,
        ),
        count(
            "n_modes",
            Plant,
            (1, MAX_MODES, FMU_MODES),
            "",
            "Number of sloshing modes n of the plant's equivalent model [-], 1..40 (the FMU: 1..30, its q[1]..q[30])",
            ALL,
            |c| c.params.n_modes,
            |c, v| c.params.n_modes = v,
        ),
        // Design
        count(
            "n_design",
            Design,
            (0, MAX_MODES, FMU_MODES),
            "the plant's n_modes",
            "Modes of the model the MSIC is designed on [-], 0..40 (the FMU: 0..30, its A[1]..A[63]; 0: n_modes)",
            ALL,
            |c| c.spec.n_design,
            |c, v| c.spec.n_design = v,
        ),
        real(
            "h_design",
            Design,
            M,
            "Liquid level the MSIC is designed for (0: h)",
            ALL,
            |c| c.spec.h_design,
            |c, v| c.spec.h_design = v,
        ),
        real(
            "a_design",
            Design,
            M,
            "Cable length the MSIC is designed for (0: a)",
            ALL,
            |c| c.spec.a_design,
            |c, v| c.spec.a_design = v,
        ),
        Setting {
            name: "command",
            group: Design,
            kind: Kind::Choice { of: &COMMAND_ENUM, get: command_value, set: set_command },
            description: "Jib command, an item of CommandKind (external in the FMU only, driven by the input u_acc_ext; the live target and joystick, driven by x_target and v_demand, in the FMU's Co-Simulation and in crane simulate with --x-target, --v-demand)",
            on: ALL,
        },
        count(
            "sine_terms",
            Design,
            (1, MAX_SINE_TERMS, MAX_SINE_TERMS),
            "",
            "Sine command: number M of fitted sines [-], 1..64",
            ALL,
            |c| c.spec.sine_terms,
            |c, v| c.spec.sine_terms = v,
        ),
        count(
            "sine_n",
            Design,
            (1, MAX_MODES, MAX_MODES),
            "",
            "Sine command: modes of the MSIC the sines are fitted to [-], 1..40",
            NOT_FMU,
            |c| c.spec.sine_n,
            |c, v| c.spec.sine_n = v,
        ),
        real(
            "sine_dtau",
            Design,
            S,
            "Sine command: step length of the MSIC the sines are fitted to",
            NOT_FMU,
            |c| c.spec.sine_dtau,
            |c, v| c.spec.sine_dtau = v,
        ),
        count(
            "shaper_modes",
            Design,
            (0, MAX_MODES + 1, FMU_MODES + 1),
            "all coupled modes",
            "zvmm, tozv and the shapers: how many coupled modes, lowest first, are cancelled [-], 0..31 (0: all n_design + 1)",
            ALL,
            |c| c.spec.shaper_modes,
            |c, v| c.spec.shaper_modes = v,
        ),
        real(
            "v_tol",
            Design,
            One,
            "ei and ei2: vibration tolerance, the residual ratio left at the design frequency (0 < v_tol < 1)",
            ALL,
            |c| c.spec.v_tol,
            |c, v| c.spec.v_tol = v,
        ),
        real(
            "robust_h",
            Design,
            One,
            "robust and auto: relative range of liquid depths the command is robust to, h(1 - robust_h)..h(1 + robust_h) (0 <= robust_h < 0.9)",
            ALL,
            |c| c.spec.robust_h,
            |c, v| c.spec.robust_h = v,
        ),
        real(
            "robust_a",
            Design,
            One,
            "robust and auto: relative range of cable lengths, a(1 - robust_a)..a(1 + robust_a) (0 <= robust_a < 0.9)",
            ALL,
            |c| c.spec.robust_a,
            |c, v| c.spec.robust_a = v,
        ),
        count(
            "robust_samples",
            Design,
            (1, MAX_ROBUST_SAMPLES, MAX_ROBUST_SAMPLES),
            "",
            "robust and auto: sampled plants per range [-], 1..25",
            ALL,
            |c| c.spec.robust_samples,
            |c, v| c.spec.robust_samples = v,
        ),
        real(
            "robust_tol",
            Design,
            One,
            "robust with t_a_target = 0, and auto: worst-case residual allowed over the sampled plants, fraction of TORB's (0 < robust_tol <= 1)",
            ALL,
            |c| c.spec.robust_tol,
            |c, v| c.spec.robust_tol = v,
        ),
        real(
            "spill_max",
            Design,
            M,
            "robust and target: limit on the nominal wall wave height |delta| during the move, at the grid instants for target (0: none)",
            ALL,
            |c| c.spec.spill_max,
            |c, v| c.spec.spill_max = v,
        ),
        real(
            "t_a_target",
            Design,
            S,
            "robust: acceleration stage length (0: the shortest whose worst case is within robust_tol)",
            ALL,
            |c| c.spec.t_a_target,
            |c, v| c.spec.t_a_target = v,
        ),
        real(
            "dtau",
            Design,
            S,
            "MSIC step length (0: the smallest feasible multiple of dtau_grid)",
            ALL,
            |c| c.spec.dtau,
            |c, v| c.spec.dtau = v,
        ),
        real(
            "dtau_grid",
            Design,
            S,
            "Grid of the smallest-feasible step-length scan (the actuator's sampling time)",
            ALL,
            |c| c.spec.dtau_grid,
            |c, v| c.spec.dtau_grid = v,
        ),
        Setting {
            name: "decel",
            group: Design,
            kind: Kind::Choice {
                of: &DECEL_ENUM,
                get: |c| c.spec.decel.item().value,
                set: |c, v| {
                    c.spec.decel = Decel::from_value(v)?;
                    Some(())
                },
            },
            description: "MSIC deceleration stage: negated (-A_1..-A_m) or mirrored (-A_m..-A_1)",
            on: ALL,
        },
        Setting {
            name: "model",
            group: Run,
            kind: Kind::Choice {
                of: &MODEL_ENUM,
                get: |c| c.run.model.item().value,
                set: |c, v| {
                    c.run.model = ModelKind::from_value(v)?;
                    Some(())
                },
            },
            description: "Plant equations: nonlinear (3a, 3b) or linear (5a, 5b)",
            on: ALL,
        },
        Setting {
            name: "replan",
            group: Design,
            kind: Kind::Flag { get: |c| c.spec.replan, set: |c, v| c.spec.replan = v },
            description: "Design the MSIC to cancel the initial state as well (false: design from rest, the initial disturbance stays)",
            on: NOT_CLI,
        },
        Setting {
            name: "maneuver",
            group: Run,
            kind: Kind::Text { get: |c| &c.run.maneuver, set: |c, v| c.run.maneuver = v.to_string() },
            description: "Maneuver script (rhai) whose legs drive the jib: a file in the unit's resources/ (e.g. pick_place.rhai) or an absolute path; empty: one move over d with command",
            on: FMU_ONLY,
        },
        // Initial state
        real(
            "theta_0",
            Run,
            Rad,
            "Initial swing angle",
            NOT_CLI,
            |c| c.run.theta_0,
            |c, v| c.run.theta_0 = v,
        ),
        real(
            "theta_dot_0",
            Run,
            RadPerS,
            "Initial swing rate",
            NOT_CLI,
            |c| c.run.theta_dot_0,
            |c, v| c.run.theta_dot_0 = v,
        ),
        real(
            "q1_0",
            Run,
            M,
            "Initial displacement of sloshing mode 1",
            NOT_CLI,
            |c| c.run.q1_0,
            |c, v| c.run.q1_0 = v,
        ),
        // Integrator
        real(
            "rtol",
            Run,
            One,
            "Relative tolerance of the integrators, DOP853 and Dormand-Prince 5(4) (absolute tolerance 1e-12)",
            ALL,
            |c| c.run.rtol,
            |c, v| c.run.rtol = v,
        ),
        // Live commands
        Setting {
            name: "live_shaper",
            group: Design,
            kind: Kind::Choice {
                of: &SHAPER_ENUM,
                get: |c| c.run.live_shaper.item().value,
                set: |c, v| {
                    c.run.live_shaper = ShaperKind::from_value(v)?;
                    Some(())
                },
            },
            description: "command = joystick: the positive shaper of the speed demand, on the coupled frequencies of the plant (ei, ei2: v_tol), sampled every dtau_grid",
            on: NOT_SCRIPT,
        },
        real(
            "replan_interval",
            Design,
            S,
            "command = target: while a plan moves the jib it is corrected every replan_interval: re-planned to the same target from the simulated state, which the nonlinear plant drifts from the design model's (0: no corrections, else from dtau_grid to 3600 s)",
            NOT_SCRIPT,
            |c| c.run.replan_interval,
            |c, v| c.run.replan_interval = v,
        ),
    ]
};

/// The settings as a Markdown table (the README's), one row per setting: name, unit,
/// default, where it appears, what it is (enumerations with their items and values).
pub fn markdown_table() -> String {
    let mut out = String::from(
        "| setting | unit | default | FMU | rhai | CLI | meaning |\n|---|---|---|---|---|---|---|\n",
    );
    let mark = |b: bool| if b { "✓" } else { "" };
    for s in &SETTINGS {
        let unit = s.unit().map_or("–", |u| u.name());
        let mut meaning = s.description.replace('|', "\\|");
        if let Kind::Choice { of, .. } = s.kind {
            let items: Vec<String> = of.items.iter().map(|i| format!("{} ({})", i.name, i.value)).collect();
            meaning.push_str(&format!(": {}", items.join(", ")));
        }
        let cli = if s.on.cli { format!("`--{}`", s.name.replace('_', "-")) } else { String::new() };
        let default = match s.default_text() {
            t if t.is_empty() => "\"\"".to_string(),
            t => t,
        };
        out.push_str(&format!(
            "| `{}` | {unit} | {default} | {} | {} | {cli} | {meaning} |\n",
            s.name,
            mark(s.on.fmu),
            mark(s.on.script),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn keys(v: serde_json::Value) -> BTreeSet<String> {
        v.as_object().expect("a struct").keys().cloned().collect()
    }

    #[test]
    fn every_field_of_the_core_types_is_a_setting_of_the_same_name() {
        let names: BTreeSet<String> = SETTINGS.iter().map(|s| s.name.to_string()).collect();
        let c = Config::default();
        for key in keys(serde_json::to_value(&c.params).unwrap())
            .into_iter()
            .chain(keys(serde_json::to_value(&c.spec).unwrap()))
        {
            assert!(names.contains(&key), "field {key} has no setting");
        }
    }

    #[test]
    fn reading_writes_back_and_every_name_is_unique() {
        let mut seen = BTreeSet::new();
        for s in &SETTINGS {
            assert!(seen.insert(s.name), "two settings called {}", s.name);
            assert!(!s.description.is_empty(), "{} has no description", s.name);
            let mut c = Config::default();
            let v = s.default_value();
            s.write(&mut c, &v, Interface::Core).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(c, Config::default(), "{} written with its default changes the config", s.name);
        }
    }

    #[test]
    fn enumerations_speak_the_serde_names() {
        for d in Decel::ALL {
            assert_eq!(serde_json::to_string(d).unwrap(), format!("\"{}\"", d.item().name));
        }
        for m in ModelKind::ALL {
            assert_eq!(serde_json::to_string(m).unwrap(), format!("\"{}\"", m.item().name));
        }
        for e in &COMMANDS {
            assert_eq!(COMMAND_ENUM.by_value(e.value).map(|i| i.name), Some(e.name));
        }
        assert_eq!(COMMAND_ENUM.by_value(3).map(|i| i.name), Some("external"));
        let values: Vec<i32> = COMMAND_ENUM.items.iter().map(|i| i.value).collect();
        assert_eq!(values, (1..=16).collect::<Vec<_>>());
        for k in <ShaperKind as Choice>::ALL {
            assert_eq!(serde_json::to_string(k).unwrap(), format!("\"{}\"", k.item().name));
            assert_eq!(k.item().name, k.name());
        }
    }

    /// Each variant's item is its own, every item has its variant, and no two share one.
    fn check_choice<C: Choice + std::fmt::Debug>() {
        assert_eq!(C::ALL.len(), C::ENUM.items.len(), "{}: a variant per item", C::ENUM.name);
        for (k, c) in C::ALL.iter().enumerate() {
            assert_eq!(c.index(), k, "{}: {c:?} stands at its item's place in ALL", C::ENUM.name);
            assert_eq!(C::from_value(c.item().value), Some(*c));
            assert_eq!(C::from_name(c.item().name), Some(*c));
        }
        let unused = C::ENUM.items.iter().map(|i| i.value).max().unwrap_or(0) + 1;
        assert_eq!(
            C::from_value(unused),
            None,
            "{}: a value that names no item has no variant",
            C::ENUM.name
        );
    }

    #[test]
    fn every_variant_has_its_own_item() {
        check_choice::<Decel>();
        check_choice::<ModelKind>();
        check_choice::<ShaperKind>();
    }

    #[test]
    fn the_shapers_have_one_order() {
        // the catalogue's shaped commands, the FMU's ShaperKind items and ShaperKind::ALL
        let catalogue: Vec<ShaperKind> = COMMANDS.iter().filter_map(|e| e.kind.shaper()).collect();
        assert_eq!(catalogue, ShaperKind::ALL.to_vec());
        assert_eq!(<ShaperKind as Choice>::ALL, &ShaperKind::ALL);
        let items: Vec<&str> = SHAPER_ENUM.items.iter().map(|i| i.name).collect();
        assert_eq!(items, ShaperKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>());
    }

    #[test]
    fn a_value_that_names_no_item_is_refused_not_replaced() {
        // the enumerations' own setters, past the registry's check: none picks a default
        for s in SETTINGS.iter() {
            if let Kind::Choice { of, set, .. } = s.kind {
                let unused = of.items.iter().map(|i| i.value).max().unwrap_or(0) + 1;
                for v in [unused, 0, -1, i32::MAX] {
                    let mut c = Config::default();
                    assert_eq!(set(&mut c, v), None, "{} = {v} was taken", s.name);
                    let e = s.write(&mut c, &Value::Integer(v), Interface::Core).unwrap_err();
                    assert!(e.to_string().contains(&format!("{} = {v}", s.name)), "{e}");
                }
            }
        }
        let unused = COMMAND_ENUM.items.iter().map(|i| i.value).max().unwrap() + 1;
        assert_eq!(InputDrive::of_value(unused), None);
        assert_eq!(InputDrive::of_value(COMMANDS[0].value), Some(InputDrive::Designed));
        assert_eq!(InputDrive::of_value(EXTERNAL.1), Some(InputDrive::External));
    }

    #[test]
    fn a_text_with_a_nul_is_refused() {
        let s = setting("maneuver").unwrap();
        let mut c = Config::default();
        let e = s.write(&mut c, &Value::String("legs.rhai\0x".into()), Interface::Fmu).unwrap_err();
        assert!(e.to_string().contains("maneuver") && e.to_string().contains("NUL"), "{e}");
        assert_eq!(c, Config::default(), "nothing of it was written");
    }

    #[test]
    fn counts_are_checked_against_the_interface_range() {
        let n = setting("n_modes").unwrap();
        let mut c = Config::default();
        assert!(n.write(&mut c, &Value::Integer(40), Interface::Core).is_ok());
        let e = n.write(&mut c, &Value::Integer(31), Interface::Fmu).unwrap_err().to_string();
        assert!(e.contains("n_modes = 31") && e.contains("1 to 30"), "{e}");
        let e =
            setting("shaper_modes").unwrap().write(&mut c, &Value::Integer(-1), Interface::Fmu).unwrap_err();
        assert!(e.to_string().contains("0 (all coupled modes) to 31"), "{e}");
        let e = setting("command").unwrap().write(&mut c, &Value::Integer(17), Interface::Fmu).unwrap_err();
        assert!(e.to_string().contains("3 (external)") && e.to_string().contains("16 (auto)"), "{e}");
        assert_eq!(setting("decel").unwrap().parse("mirrored"), Ok(Value::Integer(2)));
    }
}
