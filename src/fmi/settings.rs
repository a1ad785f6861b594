//! The values of the FMU's parameters and input as the importer set them,
//! and their translation into the core's types at initialization.
//!
//! Reals go straight into the core's [`Params`] and [`DesignSpec`]; Integers
//! and Enumerations are kept as the importer gave them (`i32`) until
//! [`Settings::resolve`], so that an out-of-range value is reported by
//! fmi2ExitInitializationMode with its name, value and range rather than
//! silently wrapped. Every default comes from the core's `Default` impls.

use super::error::FmuError;
use crate::command::{CommandKind, Decel, DesignSpec};
use crate::model::{ModelKind, Params};
use crate::sim::Tolerances;
use serde::{Deserialize, Serialize};

/// Most sloshing modes the FMU exposes (`q[1]..q[30]`).
pub const FMU_MAX_MODES: usize = 30;

/// The command the FMU drives the jib with (`command`, Enumeration `CommandKind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmuCommand {
    /// Time-optimal rigid-body bang–coast–bang.
    Torb = 1,
    /// Multistep input command designed on the linear model.
    Msic = 2,
    /// The input `u_acc_ext`, held constant over each communication step.
    External = 3,
    /// Smooth sine command (eq. 12) fitted to a many-mode MSIC.
    Sine = 4,
    /// Multimode zero-vibration shaper (eq. 13) convolved with TORB.
    Zvmm = 5,
    /// Time-optimal bang–bang zero-vibration command (eq. 14).
    ToZv = 6,
    /// ZV shaper per coupled mode applied to TORB.
    Zv = 7,
    /// ZVD shaper per coupled mode applied to TORB.
    Zvd = 8,
    /// ZVDD shaper per coupled mode applied to TORB.
    Zvdd = 9,
    /// Extra-insensitive shaper (`v_tol`) per coupled mode applied to TORB.
    Ei = 10,
    /// Two-hump EI shaper (`v_tol`) per coupled mode applied to TORB.
    Ei2 = 11,
    /// Modified ZV shaper per coupled mode applied to TORB.
    Mzv = 12,
    /// Robust, spill-limited stage on the sampling grid (cone program over sampled plants).
    Robust = 13,
}

impl FmuCommand {
    /// Every item, in the order of the enumeration's values.
    pub const ALL: [FmuCommand; 13] = [
        FmuCommand::Torb,
        FmuCommand::Msic,
        FmuCommand::External,
        FmuCommand::Sine,
        FmuCommand::Zvmm,
        FmuCommand::ToZv,
        FmuCommand::Zv,
        FmuCommand::Zvd,
        FmuCommand::Zvdd,
        FmuCommand::Ei,
        FmuCommand::Ei2,
        FmuCommand::Mzv,
        FmuCommand::Robust,
    ];

    /// The item with value `v`.
    pub fn from_value(v: i32) -> Option<FmuCommand> {
        FmuCommand::ALL.into_iter().find(|c| *c as i32 == v)
    }

    /// The item's name in the `CommandKind` enumeration.
    pub fn name(self) -> &'static str {
        self.kind().map_or("external", |k| k.name())
    }

    /// The core's command kind this item designs (None for `external`).
    pub fn kind(self) -> Option<CommandKind> {
        Some(match self {
            FmuCommand::Torb => CommandKind::Torb,
            FmuCommand::Msic => CommandKind::Msic,
            FmuCommand::External => return None,
            FmuCommand::Sine => CommandKind::Sine,
            FmuCommand::Zvmm => CommandKind::Zvmm,
            FmuCommand::ToZv => CommandKind::ToZv,
            FmuCommand::Zv => CommandKind::Zv,
            FmuCommand::Zvd => CommandKind::Zvd,
            FmuCommand::Zvdd => CommandKind::Zvdd,
            FmuCommand::Ei => CommandKind::Ei,
            FmuCommand::Ei2 => CommandKind::Ei2,
            FmuCommand::Mzv => CommandKind::Mzv,
            FmuCommand::Robust => CommandKind::Robust,
        })
    }
}

/// `decel`, Enumeration `DecelKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmuDecel {
    Negated = 1,
    Mirrored = 2,
}

/// `model`, Enumeration `ModelKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmuModel {
    Nonlinear = 1,
    Linear = 2,
}

impl From<CommandKind> for FmuCommand {
    fn from(k: CommandKind) -> Self {
        FmuCommand::ALL
            .into_iter()
            .find(|c| c.kind() == Some(k))
            .expect("every command kind has an FMU value")
    }
}

impl From<Decel> for FmuDecel {
    fn from(d: Decel) -> Self {
        match d {
            Decel::Negated => FmuDecel::Negated,
            Decel::Mirrored => FmuDecel::Mirrored,
        }
    }
}

impl From<ModelKind> for FmuModel {
    fn from(k: ModelKind) -> Self {
        match k {
            ModelKind::Nonlinear => FmuModel::Nonlinear,
            ModelKind::Linear => FmuModel::Linear,
        }
    }
}

/// Every parameter of the FMU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Plant and maneuver (its `n_modes` is written by [`Settings::resolve`]).
    pub params: Params,
    /// Command design (its `n_design`, `command` and `decel` are written by [`Settings::resolve`]).
    pub spec: DesignSpec,
    /// `n_modes` as set.
    pub n_modes: i32,
    /// `n_design` as set.
    pub n_design: i32,
    /// `command` as set ([`FmuCommand`] values).
    pub command: i32,
    /// `sine_terms` as set (sine command: number of terms M).
    #[serde(default = "default_sine_terms")]
    pub sine_terms: i32,
    /// `shaper_modes` as set (ZVMM, TO ZV, shapers: coupled modes cancelled, 0: all).
    #[serde(default)]
    pub shaper_modes: i32,
    /// `robust_samples` as set (robust command: sampled plants per range).
    #[serde(default = "default_robust_samples")]
    pub robust_samples: i32,
    /// `decel` as set ([`FmuDecel`] values).
    pub decel: i32,
    /// `model` as set ([`FmuModel`] values).
    pub model: i32,
    /// Initial swing angle \[rad\].
    pub theta_0: f64,
    /// Initial swing rate \[rad/s\].
    pub theta_dot_0: f64,
    /// Initial displacement of slosh mode 1 \[m\].
    pub q1_0: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Maneuver script (a file in the unit's resources/ or an absolute path; empty: one move over d).
    #[serde(default)]
    pub maneuver: String,
}

impl Default for Settings {
    fn default() -> Self {
        let params = Params::default();
        let spec = DesignSpec::default();
        Settings {
            n_modes: params.n_modes as i32,
            n_design: spec.n_design as i32,
            command: FmuCommand::from(spec.command) as i32,
            sine_terms: spec.sine_terms as i32,
            shaper_modes: spec.shaper_modes as i32,
            robust_samples: spec.robust_samples as i32,
            decel: FmuDecel::from(spec.decel) as i32,
            model: FmuModel::from(ModelKind::default()) as i32,
            theta_0: 0.0,
            theta_dot_0: 0.0,
            q1_0: 0.0,
            rtol: Tolerances::default().rtol,
            maneuver: String::new(),
            params,
            spec,
        }
    }
}

fn default_robust_samples() -> i32 {
    DesignSpec::default().robust_samples as i32
}

/// Largest `robust_samples` (the core's limit).
pub const FMU_MAX_ROBUST_SAMPLES: i32 = 25;

fn default_sine_terms() -> i32 {
    DesignSpec::default().sine_terms as i32
}

/// Largest `sine_terms` the FMU accepts (the core's limit).
pub const FMU_MAX_SINE_TERMS: i32 = 64;
/// Largest `shaper_modes`: every coupled mode of a 30-mode design model.
pub const FMU_MAX_SHAPER_MODES: i32 = FMU_MAX_MODES as i32 + 1;

/// Longest String parameter value fmi2SetString accepts \[bytes\]: `maneuver` names a file, and
/// Linux's PATH_MAX is 4096 bytes (with its NUL), so nothing longer can name one. It also
/// bounds the size of a saved FMU state.
pub const MAX_STRING_BYTES: usize = 4095;

/// The input of the FMU.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Jib acceleration when `command = external` \[m/s²\].
    pub u_acc_ext: f64,
}

/// The settings in the core's types, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    pub params: Params,
    pub spec: DesignSpec,
    pub command: FmuCommand,
    pub model: ModelKind,
    /// Initial plant state `[θ, q.., θ̇, q̇..]`.
    pub x0: Vec<f64>,
    pub tolerances: Tolerances,
}

fn count(name: &'static str, value: i32, lo: usize, what: &str) -> Result<usize, FmuError> {
    match usize::try_from(value) {
        Ok(v) if (lo..=FMU_MAX_MODES).contains(&v) => Ok(v),
        _ => Err(FmuError::setting(name, value, format!("an integer from {lo} to {FMU_MAX_MODES}{what}"))),
    }
}

/// An integer setting in `lo..=hi`, or the error naming it.
fn within(name: &'static str, value: i32, lo: i32, hi: i32, what: &str) -> Result<usize, FmuError> {
    if (lo..=hi).contains(&value) {
        Ok(value as usize)
    } else {
        Err(FmuError::setting(name, value, format!("an integer from {lo}{what} to {hi}")))
    }
}

impl Settings {
    /// Checks what the FMU itself limits (counts, enumerations, finite initial state) and
    /// translates into the core's types. The core's own rules are checked by the core.
    pub fn resolve(&self) -> Result<Resolved, FmuError> {
        let n = count("n_modes", self.n_modes, 1, " (the FMU exposes q[1]..q[30])")?;
        let n_design =
            count("n_design", self.n_design, 0, " (0: the plant's n_modes; the FMU exposes A[1]..A[63])")?;
        let command = FmuCommand::from_value(self.command).ok_or_else(|| {
            let items: Vec<String> =
                FmuCommand::ALL.iter().map(|c| format!("{} ({})", *c as i32, c.name())).collect();
            FmuError::setting("command", self.command, format!("one of {}", items.join(", ")))
        })?;
        let robust_samples = within("robust_samples", self.robust_samples, 1, FMU_MAX_ROBUST_SAMPLES, "")?;
        let sine_terms = within("sine_terms", self.sine_terms, 1, FMU_MAX_SINE_TERMS, "")?;
        let shaper_modes =
            within("shaper_modes", self.shaper_modes, 0, FMU_MAX_SHAPER_MODES, " (all coupled modes)")?;
        let decel = match self.decel {
            1 => Decel::Negated,
            2 => Decel::Mirrored,
            v => return Err(FmuError::setting("decel", v, "1 (negated) or 2 (mirrored)")),
        };
        let model = match self.model {
            1 => ModelKind::Nonlinear,
            2 => ModelKind::Linear,
            v => return Err(FmuError::setting("model", v, "1 (nonlinear) or 2 (linear)")),
        };
        for (name, v) in [("theta_0", self.theta_0), ("theta_dot_0", self.theta_dot_0), ("q1_0", self.q1_0)] {
            if !v.is_finite() {
                return Err(FmuError::setting(name, v, "a finite number"));
            }
        }
        let params = Params { n_modes: n, ..self.params.clone() };
        let spec = DesignSpec {
            n_design,
            // external designs nothing; the spec keeps the default kind
            command: command.kind().unwrap_or(DesignSpec::default().command),
            decel,
            sine_terms,
            shaper_modes,
            robust_samples,
            ..self.spec.clone()
        };
        let x0 = crate::model::initial_state(n, self.theta_0, self.theta_dot_0, self.q1_0);
        Ok(Resolved {
            params,
            spec,
            command,
            model,
            x0,
            tolerances: Tolerances { rtol: self.rtol, ..Tolerances::default() },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_resolve_to_the_core_defaults() {
        let r = Settings::default().resolve().expect("defaults are valid");
        assert_eq!(r.params, Params::default());
        assert_eq!(r.spec, DesignSpec::default());
        assert_eq!(r.model, ModelKind::default());
        assert_eq!(r.tolerances, Tolerances::default());
        assert_eq!(r.command, FmuCommand::Msic);
    }

    #[test]
    fn n_modes_beyond_the_exposed_slots_is_named() {
        let s = Settings { n_modes: 31, ..Settings::default() };
        let msg = s.resolve().unwrap_err().to_string();
        assert!(msg.contains("n_modes = 31"), "{msg}");
        assert!(msg.contains("1 to 30"), "{msg}");
    }

    #[test]
    fn unknown_enumeration_value_lists_the_items() {
        let s = Settings { command: 14, ..Settings::default() };
        let msg = s.resolve().unwrap_err().to_string();
        assert!(msg.contains("command = 14") && msg.contains("3 (external)"), "{msg}");
        assert!(msg.contains("13 (robust)"), "{msg}");
    }

    #[test]
    fn every_command_kind_round_trips_through_its_fmu_value() {
        for kind in CommandKind::ALL {
            let c = FmuCommand::from(kind);
            assert_eq!(c.kind(), Some(kind), "{kind:?}");
            let s = Settings { command: c as i32, ..Settings::default() };
            assert_eq!(s.resolve().expect("valid").spec.command, kind, "{kind:?}");
        }
        assert_eq!(FmuCommand::External.kind(), None);
        let values: Vec<i32> = FmuCommand::ALL.iter().map(|c| *c as i32).collect();
        assert_eq!(values, (1..=13).collect::<Vec<_>>());
        // the modelDescription's enumeration names each value as the errors do
        for item in super::super::variables::COMMAND_KIND.items {
            assert_eq!(FmuCommand::from_value(item.value).map(FmuCommand::name), Some(item.name));
        }
    }

    #[test]
    fn shaper_modes_and_sine_terms_reach_the_spec_and_are_range_checked() {
        let s = Settings { shaper_modes: 2, sine_terms: 4, ..Settings::default() };
        let r = s.resolve().expect("valid");
        assert_eq!((r.spec.shaper_modes, r.spec.sine_terms), (2, 4));
        let msg = Settings { shaper_modes: -1, ..Settings::default() }.resolve().unwrap_err().to_string();
        assert!(msg.contains("shaper_modes = -1") && msg.contains("0 (all coupled modes) to 31"), "{msg}");
        let msg = Settings { sine_terms: 0, ..Settings::default() }.resolve().unwrap_err().to_string();
        assert!(msg.contains("sine_terms = 0") && msg.contains("1 to 64"), "{msg}");
    }
}
