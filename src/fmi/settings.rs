//! The values of the FMU's parameters and input as the importer set them,
//! and their translation into the core's types at initialization.
//!
//! Every parameter is a setting of the registry ([`crate::registry`]): the
//! FMU keeps one [`Value`] per setting, as set (an out-of-range Integer is
//! kept as given), and [`Settings::resolve`] writes them into the core's
//! `Params`, `DesignSpec` and run settings through the registry, which checks
//! counts against the FMU's slots and enumerations against their items, so
//! that fmi2ExitInitializationMode reports a bad value with its name, value and
//! range. Defaults are the registry's, i.e. the core's `Default` impls.

use super::error::FmuError;
use crate::command::{DesignSpec, ShaperKind};
use crate::model::{ModelKind, Params};
use crate::registry::{Config, InputDrive, Interface, SETTINGS, Setting, SettingError, Value};
use crate::sim::Tolerances;
use serde::{Deserialize, Serialize};

/// Most sloshing modes the FMU exposes (`q[1]..q[30]`).
pub const FMU_MAX_MODES: usize = crate::registry::FMU_MODES;

/// Longest String parameter value fmi2SetString accepts \[bytes\]: `maneuver` names a file, and
/// Linux's PATH_MAX is 4096 bytes (with its NUL), so nothing longer can name one. It also
/// bounds the size of a saved FMU state.
pub const MAX_STRING_BYTES: usize = 4095;

/// The position in [`SETTINGS`] of the setting called `name` (a missing name stops the build).
pub const fn position(name: &str) -> usize {
    let mut i = 0;
    while i < SETTINGS.len() {
        if same(SETTINGS[i].name.as_bytes(), name.as_bytes()) {
            return i;
        }
        i += 1;
    }
    panic!("no setting of that name in the registry")
}

const fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const RTOL: usize = position("rtol");
const MANEUVER: usize = position("maneuver");

/// Every parameter of the FMU as set: one value per setting of [`SETTINGS`], same order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    values: Vec<Value>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { values: SETTINGS.iter().map(Setting::default_value).collect() }
    }
}

impl From<SettingError> for FmuError {
    fn from(e: SettingError) -> Self {
        FmuError::Setting { name: e.name, value: e.value, allowed: e.allowed }
    }
}

/// The inputs of the FMU.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Jib acceleration when `command = external` \[m/s²\].
    pub u_acc_ext: f64,
    /// Target position when `command = target` \[m\] (start: the jib's start position, 0).
    pub x_target: f64,
    /// Speed demand when `command = joystick` \[m/s\].
    pub v_demand: f64,
}

/// The settings in the core's types, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    pub params: Params,
    pub spec: DesignSpec,
    /// `command = external`, `target`, `joystick`: an input drives the jib, nothing is designed
    /// at initialization.
    pub input: InputDrive,
    /// The shaper of `command = joystick`.
    pub live_shaper: ShaperKind,
    /// `command = target`: interval of the corrections of a moving plan \[s\] (0: none).
    pub replan_interval: f64,
    pub model: ModelKind,
    /// Initial plant state `[θ, q.., θ̇, q̇..]`.
    pub x0: Vec<f64>,
    pub tolerances: Tolerances,
}

impl Settings {
    /// The value of setting `at` (a position in [`SETTINGS`]).
    pub fn get(&self, at: usize) -> Option<&Value> {
        self.values.get(at)
    }

    /// Sets setting `at` to `value` if it is of the setting's type; returns the old value.
    pub fn set(&mut self, at: usize, value: Value) -> Option<Value> {
        let slot = self.values.get_mut(at)?;
        if std::mem::discriminant(slot) != std::mem::discriminant(&value) {
            return None;
        }
        Some(std::mem::replace(slot, value))
    }

    /// [`Self::set`] by the setting's name.
    pub fn set_named(&mut self, name: &str, value: Value) -> Option<Value> {
        let at = SETTINGS.iter().position(|s| s.name == name)?;
        self.set(at, value)
    }

    /// The integrator's relative tolerance as set.
    pub fn rtol(&self) -> Result<f64, FmuError> {
        match self.values.get(RTOL) {
            Some(Value::Real(x)) => Ok(*x),
            other => Err(Self::mistyped(RTOL, other)),
        }
    }

    /// The maneuver script as set (empty: one move over d).
    pub fn maneuver(&self) -> Result<&str, FmuError> {
        match self.values.get(MANEUVER) {
            Some(Value::String(s)) => Ok(s),
            other => Err(Self::mistyped(MANEUVER, other)),
        }
    }

    /// A value of another type than its setting's: [`Self::set`] and [`Self::check`] let none
    /// in, so this names a broken invariant instead of reading a default in its place.
    fn mistyped(at: usize, value: Option<&Value>) -> FmuError {
        let s = &SETTINGS[at];
        FmuError::setting(
            s.name,
            value.map_or("nothing".to_string(), Value::to_string),
            format!("a value of its type ({})", s.allowed(Interface::Fmu)),
        )
    }

    /// Whether these values are ones fmi2Set* could have produced: one per setting, each of
    /// its setting's type, strings within [`MAX_STRING_BYTES`] (a saved state is read back
    /// through this).
    pub fn check(&self) -> Result<(), String> {
        if self.values.len() != SETTINGS.len() {
            return Err(format!(
                "it has {} parameter values, the FMU has {}",
                self.values.len(),
                SETTINGS.len()
            ));
        }
        for (s, v) in SETTINGS.iter().zip(&self.values) {
            if std::mem::discriminant(v) != std::mem::discriminant(&s.default_value()) {
                return Err(format!("its value of {} is {v}, not of the parameter's type", s.name));
            }
            if let Value::String(t) = v {
                if t.contains('\0') {
                    return Err(format!("its {} holds a NUL character, which no C string can", s.name));
                }
                if t.len() > MAX_STRING_BYTES {
                    return Err(format!(
                        "its {} has {} bytes, a String parameter has at most {MAX_STRING_BYTES}",
                        s.name,
                        t.len()
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks what the FMU itself limits (counts, enumerations, finite initial state) and
    /// translates into the core's types. The core's own rules are checked by the core.
    pub fn resolve(&self) -> Result<Resolved, FmuError> {
        let mut c = Config::default();
        for (s, v) in SETTINGS.iter().zip(&self.values) {
            if s.on.fmu {
                s.write(&mut c, v, Interface::Fmu)?;
            }
        }
        let run = &c.run;
        for (name, v) in [("theta_0", run.theta_0), ("theta_dot_0", run.theta_dot_0), ("q1_0", run.q1_0)] {
            if !v.is_finite() {
                return Err(FmuError::setting(name, v, "a finite number"));
            }
        }
        let x0 = crate::model::initial_state(c.params.n_modes, run.theta_0, run.theta_dot_0, run.q1_0);
        Ok(Resolved {
            input: run.input,
            live_shaper: run.live_shaper,
            replan_interval: run.replan_interval,
            model: run.model,
            x0,
            tolerances: Tolerances { rtol: run.rtol, ..Tolerances::default() },
            params: c.params,
            spec: c.spec,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::CommandKind;
    use crate::registry::{COMMAND_ENUM, EXTERNAL, JOYSTICK, TARGET};

    fn with(name: &str, v: Value) -> Settings {
        let mut s = Settings::default();
        s.set(position(name), v).expect("a value of the setting's type");
        s
    }

    #[test]
    fn defaults_resolve_to_the_core_defaults() {
        let r = Settings::default().resolve().expect("defaults are valid");
        assert_eq!(r.params, Params::default());
        assert_eq!(r.spec, DesignSpec::default());
        assert_eq!(r.model, ModelKind::default());
        assert_eq!(r.tolerances, Tolerances::default());
        assert_eq!(r.input, InputDrive::Designed);
        assert_eq!(r.live_shaper, ShaperKind::Zvd);
        assert_eq!(r.spec.command, CommandKind::Msic);
    }

    #[test]
    fn n_modes_beyond_the_exposed_slots_is_named() {
        let msg = with("n_modes", Value::Integer(31)).resolve().unwrap_err().to_string();
        assert!(msg.contains("n_modes = 31"), "{msg}");
        assert!(msg.contains("1 to 30"), "{msg}");
    }

    #[test]
    fn unknown_enumeration_value_lists_the_items() {
        let msg = with("command", Value::Integer(17)).resolve().unwrap_err().to_string();
        assert!(msg.contains("command = 17") && msg.contains("3 (external)"), "{msg}");
        assert!(msg.contains("13 (robust)") && msg.contains("16 (auto)"), "{msg}");
    }

    #[test]
    fn every_command_kind_round_trips_through_its_fmu_value() {
        for kind in CommandKind::ALL {
            let r = with("command", Value::Integer(kind.entry().value)).resolve().expect("valid");
            assert_eq!(r.spec.command, kind, "{kind:?}");
            assert_eq!(r.input, InputDrive::Designed);
        }
        for (value, drive) in [
            (EXTERNAL.1, InputDrive::External),
            (TARGET.1, InputDrive::Target),
            (JOYSTICK.1, InputDrive::Joystick),
        ] {
            assert_eq!(with("command", Value::Integer(value)).resolve().expect("valid").input, drive);
        }
        assert_eq!(COMMAND_ENUM.items.len(), CommandKind::ALL.len() + 3);
    }

    #[test]
    fn shaper_modes_and_sine_terms_reach_the_spec_and_are_range_checked() {
        let mut s = with("shaper_modes", Value::Integer(2));
        s.set(position("sine_terms"), Value::Integer(4));
        let r = s.resolve().expect("valid");
        assert_eq!((r.spec.shaper_modes, r.spec.sine_terms), (2, 4));
        let msg = with("shaper_modes", Value::Integer(-1)).resolve().unwrap_err().to_string();
        assert!(msg.contains("shaper_modes = -1") && msg.contains("0 (all coupled modes) to 31"), "{msg}");
        let msg = with("sine_terms", Value::Integer(0)).resolve().unwrap_err().to_string();
        assert!(msg.contains("sine_terms = 0") && msg.contains("1 to 64"), "{msg}");
    }

    #[test]
    fn a_value_of_another_type_is_refused() {
        let mut s = Settings::default();
        assert!(s.set(position("h"), Value::Integer(1)).is_none());
        assert_eq!(s, Settings::default());
        let mut bad = Settings::default();
        bad.values[position("h")] = Value::Boolean(true);
        assert!(bad.check().unwrap_err().contains("h"));
    }
}
