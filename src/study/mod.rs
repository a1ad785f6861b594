//! The paper's comparisons and parameter studies (Sec. 4.3–4.6, Figs. 6–14),
//! each a function over the core: commands compared side by side
//! ([`comparison`]), robustness to the depth and cable length
//! ([`sensitivity`](mod@sensitivity)), initial disturbances with and without re-planning
//! ([`disturbance`](mod@disturbance)), Ψ against T over the step length ([`tradeoff`](mod@tradeoff)),
//! commands designed on fewer modes than the plant has ([`modes`]), and the
//! force of the liquid on the wall ([`wall_force`](mod@wall_force)).
//!
//! Every study is a list of independent cases — design a command, run it on a
//! plant to the end of the command, read Ψ and the residual amplitude — swept
//! on all cores by [`sweep`](mod@sweep), with a progress bar when asked.

pub mod comparison;
pub mod disturbance;
pub mod modes;
pub mod sensitivity;
pub mod sweep;
pub mod tradeoff;
pub mod tune;
pub mod wall_force;

pub use comparison::{CommandReport, compare, paper_case, paper_comparison};
pub use disturbance::{DisturbanceRow, disturbance};
pub use modes::{ModesRow, unmodelled_modes};
pub use sensitivity::{Band, Curve, Point, Varied, band, sensitivity};
pub use sweep::{Progress, SPINNER_DELAY, Spinner, bars, sweep};
pub use tradeoff::{TradeoffCurve, TradeoffPoint, tradeoff};
pub use tune::{Candidate, TunePoint, TuneSpec, Tuning, tune};
pub use wall_force::{WallForce, wall_force};

use crate::command::{Command, DesignError};
use crate::model::{ModalError, ModelKind, ParamError, Params};
use crate::sim::{Rig, RunError, Tolerances, residual_amplitude};
use thiserror::Error;

/// Why a study could not be run; each names the case it failed on.
#[derive(Debug, Error)]
pub enum StudyError {
    #[error("designing {what}: {source}")]
    Design { what: String, source: Box<DesignError> },
    #[error("simulating {what}: {source}")]
    Sim { what: String, source: Box<RunError> },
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

    pub(crate) fn sim<E: Into<RunError>>(what: impl Into<String>) -> impl FnOnce(E) -> StudyError {
        let what = what.into();
        move |source| StudyError::Sim { what, source: Box::new(source.into()) }
    }

    pub(crate) fn setting(name: &'static str, value: impl ToString, allowed: impl Into<String>) -> Self {
        StudyError::Setting { name, value: value.to_string(), allowed: allowed.into() }
    }
}

/// What one run leaves at the end of its command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Ψ \[mm\]: RMS of the wall wave height over the acceleration stage.
    pub psi_mm: f64,
    /// Residual amplitude (eq. 15) at the end of the command [-].
    pub residual: f64,
}

/// A plant ready to be run (the core runner's [`Rig`], at the default tolerances) and the
/// coupled natural frequencies that weigh the residual amplitude (eq. 15).
#[derive(Clone, Debug)]
pub struct Testbed {
    pub rig: Rig,
    pub omega: Vec<f64>,
}

impl Testbed {
    /// The plant `p` (checked) with `kind` equations; `what` names it in errors.
    pub fn new(p: &Params, kind: ModelKind, what: &str) -> Result<Self, StudyError> {
        let rig = Rig::new(p, kind, Tolerances::default()).map_err(|e| match e {
            RunError::Param(source) => StudyError::Param { what: what.to_string(), source },
            other => StudyError::Sim { what: what.to_string(), source: Box::new(other) },
        })?;
        let omega = rig.natural_frequencies().map_err(|e| match e {
            RunError::Modal(e) => StudyError::Modal(e),
            other => StudyError::Sim { what: what.to_string(), source: Box::new(other) },
        })?;
        Ok(Testbed { rig, omega })
    }

    /// The plant's parameters.
    pub fn params(&self) -> &Params {
        &self.rig.params
    }

    /// Runs `command` from the state `x0` (empty: rest) to the end of the command.
    pub fn run(&self, command: &Command, x0: &[f64]) -> Result<Outcome, RunError> {
        let mut sim = self.rig.command(command, x0)?;
        sim.advance_to(command.duration())?;
        Ok(Outcome {
            psi_mm: sim.psi(),
            residual: residual_amplitude(sim.state(), &self.omega, self.rig.plant.model.level),
        })
    }
}
