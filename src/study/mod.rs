//! The paper's comparisons and parameter studies (Sec. 4.3–4.6, Figs. 6–14),
//! each a function over the core: commands compared side by side
//! ([`comparison`]), robustness to the depth and cable length
//! ([`sensitivity`]), initial disturbances with and without re-planning
//! ([`disturbance`]), Ψ against T over the step length ([`tradeoff`]),
//! commands designed on fewer modes than the plant has ([`modes`]), and the
//! force of the liquid on the wall ([`wall_force`]).
//!
//! Every study is a list of independent cases — design a command, run it on a
//! plant to the end of the command, read Ψ and the residual amplitude — swept
//! on all cores by [`sweep`], with a progress bar when asked.

pub mod comparison;
pub mod disturbance;
pub mod modes;
pub mod sensitivity;
pub mod sweep;
pub mod tradeoff;
pub mod wall_force;

pub use comparison::{CommandReport, compare, paper_case, paper_comparison};
pub use disturbance::{DisturbanceRow, disturbance};
pub use modes::{ModesRow, unmodelled_modes};
pub use sensitivity::{Band, Curve, Point, Varied, band, sensitivity};
pub use sweep::{Progress, sweep};
pub use tradeoff::{TradeoffCurve, TradeoffPoint, tradeoff};
pub use wall_force::{WallForce, wall_force};

use crate::command::{Command, DesignError};
use crate::model::{Equivalent, Modal, ModalError, ModelKind, ParamError, Params, Plant};
use crate::sim::{Drive, SimError, Simulation, Tolerances, residual_amplitude};
use thiserror::Error;

/// Why a study could not be run; each names the case it failed on.
#[derive(Debug, Error)]
pub enum StudyError {
    #[error("designing {what}: {source}")]
    Design { what: String, source: Box<DesignError> },
    #[error("simulating {what}: {source}")]
    Sim { what: String, source: SimError },
    #[error("plant of {what}: {source}")]
    Param { what: String, source: ParamError },
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error("study setting {name} = {value} is not allowed: it must be {allowed}")]
    Setting { name: &'static str, value: String, allowed: String },
}

impl StudyError {
    pub(crate) fn design(what: impl Into<String>) -> impl FnOnce(DesignError) -> StudyError {
        let what = what.into();
        move |source| StudyError::Design { what, source: Box::new(source) }
    }

    pub(crate) fn sim(what: impl Into<String>) -> impl FnOnce(SimError) -> StudyError {
        let what = what.into();
        move |source| StudyError::Sim { what, source }
    }

    pub(crate) fn setting(name: &'static str, value: impl ToString, allowed: impl Into<String>) -> Self {
        StudyError::Setting { name, value: value.to_string(), allowed: allowed.into() }
    }
}

/// What one run leaves at the end of its command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Ψ [mm]: RMS of the wall wave height over the acceleration stage.
    pub psi_mm: f64,
    /// Residual amplitude (eq. 15) at the end of the command [-].
    pub residual: f64,
}

/// A plant ready to be run: its equations and the coupled natural frequencies that
/// weigh the residual amplitude (eq. 15).
#[derive(Clone, Debug)]
pub struct Testbed {
    pub params: Params,
    pub plant: Plant,
    pub omega: Vec<f64>,
}

impl Testbed {
    /// The plant `p` (checked) with `kind` equations; `what` names it in errors.
    pub fn new(p: &Params, kind: ModelKind, what: &str) -> Result<Self, StudyError> {
        p.validate().map_err(|source| StudyError::Param { what: what.to_string(), source })?;
        let equivalent = Equivalent::new(p);
        let omega = Modal::new(&Plant::new(equivalent.clone(), ModelKind::Linear))?.natural_frequencies();
        Ok(Testbed { params: p.clone(), plant: Plant::new(equivalent, kind), omega })
    }

    /// Runs `command` from the state `x0` (empty: rest) to the end of the command.
    pub fn run(&self, command: &Command, x0: &[f64]) -> Result<Outcome, SimError> {
        let rest = vec![0.0; self.plant.state_len()];
        let x0 = if x0.is_empty() { &rest } else { x0 };
        let mut sim =
            Simulation::new(self.plant.clone(), Drive::Command(command.clone()), x0, Tolerances::default())?;
        sim.advance_to(command.duration())?;
        Ok(Outcome {
            psi_mm: sim.psi(),
            residual: residual_amplitude(sim.state(), &self.omega, self.plant.model.level),
        })
    }
}
