//! Plant and maneuver parameters (MODEL.md §1, Table 1), SI units.
//!
//! One `Default` impl holds Table 1; the FMU's start values, the CLI and the
//! scripts all read it. Field names on the serde side are the paper's symbols
//! (`W`, `H`, `a`, `h`, …) so that a configuration file reads like the paper.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Most sloshing modes a model may carry (the FMU exposes 30 of them).
pub const MAX_MODES: usize = 40;

/// Everything that defines the crane, its liquid and the rest-to-rest move.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Container width `W` in the direction of motion \[m\].
    #[serde(rename = "W")]
    pub width: f64,
    /// Container height `H` \[m\].
    #[serde(rename = "H")]
    pub height: f64,
    /// Cable length `a` from the jib to the container top \[m\].
    #[serde(rename = "a")]
    pub cable: f64,
    /// Container mass `m_c` \[kg\].
    pub m_c: f64,
    /// Container moment of inertia `I_c` about its centre of mass [kg m²].
    #[serde(rename = "I_c")]
    pub i_c: f64,
    /// Liquid fill level `h` \[m\].
    #[serde(rename = "h")]
    pub level: f64,
    /// Liquid density `ρ` [kg/m³].
    pub rho: f64,
    /// Damping ratio `ζ` of every sloshing mode [-].
    pub zeta: f64,
    /// Gravitational acceleration `g` [m/s²].
    pub g: f64,
    /// Travel distance `d` of the rest-to-rest move \[m\].
    #[serde(rename = "d")]
    pub distance: f64,
    /// Maximum (cruise) jib velocity `v_f` [m/s].
    pub v_max: f64,
    /// Maximum jib acceleration `a_max` [m/s²].
    pub a_max: f64,
    /// Number `n` of sloshing modes in the equivalent mechanical model.
    #[serde(rename = "n_modes")]
    pub n_modes: usize,
}

impl Default for Params {
    /// Table 1 of the paper, at the shallowest level studied (h/W = 0.1), one mode.
    fn default() -> Self {
        Params {
            width: 0.25,
            height: 0.50,
            cable: 0.30,
            m_c: 10.0,
            i_c: 0.01,
            level: 0.025,
            rho: 1000.0,
            zeta: 0.01,
            g: 9.81,
            distance: 0.6,
            v_max: 0.3,
            a_max: 0.9,
            n_modes: 1,
        }
    }
}

/// A parameter outside its allowed range.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("parameter {name} = {value} is not allowed: it must be {allowed}")]
pub struct ParamError {
    /// The parameter's name as the paper (and the FMU) spells it.
    pub name: &'static str,
    /// The value that was given.
    pub value: f64,
    /// What is allowed, in words.
    pub allowed: String,
}

impl ParamError {
    pub(crate) fn new(name: &'static str, value: f64, allowed: impl Into<String>) -> Self {
        ParamError { name, value, allowed: allowed.into() }
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(name, value, "a finite number > 0"))
    }
}

impl Params {
    /// Liquid mass per metre of container depth, `m_f = ρ W h` \[kg\].
    pub fn liquid_mass(&self) -> f64 {
        self.rho * self.width * self.level
    }

    /// Checks every rule; the first broken one is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("W", self.width)?;
        positive("H", self.height)?;
        positive("a", self.cable)?;
        positive("m_c", self.m_c)?;
        positive("rho", self.rho)?;
        positive("g", self.g)?;
        positive("d", self.distance)?;
        positive("v_max", self.v_max)?;
        positive("a_max", self.a_max)?;
        if !(self.level.is_finite() && self.level > 0.0 && self.level < self.height) {
            return Err(ParamError::new(
                "h",
                self.level,
                format!("a finite number with 0 < h < H = {}", self.height),
            ));
        }
        if !(self.i_c.is_finite() && self.i_c >= 0.0) {
            return Err(ParamError::new("I_c", self.i_c, "a finite number >= 0"));
        }
        if !(self.zeta.is_finite() && (0.0..1.0).contains(&self.zeta)) {
            return Err(ParamError::new("zeta", self.zeta, "a finite number with 0 <= zeta < 1"));
        }
        if !(1..=MAX_MODES).contains(&self.n_modes) {
            return Err(ParamError::new(
                "n_modes",
                self.n_modes as f64,
                format!("an integer from 1 to {MAX_MODES}"),
            ));
        }
        // Each input in range does not make the model computable: check what is derived.
        super::equivalent::Equivalent::new(self).check(self)
    }
}
