//! Why a command cannot be designed.

use super::auto::AutoError;
use super::bang_bang::ToZvError;
use super::robust::RobustError;
use super::sine::SineFitError;
use super::zvmm::ZvmmError;
use crate::model::{ModalError, ParamError};
use thiserror::Error;

/// A design request that cannot be met, with the limit it breaks and by how much.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum DesignError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error(
        "dtau = {dtau} s needs |A_{index}| = {value:.4} m/s², above a_max = {a_max} m/s² (by {excess:.4} m/s²){hint}",
        excess = value - a_max,
        hint = smallest.map(|s| format!("; the smallest feasible dtau is {s} s")).unwrap_or_default()
    )]
    Amplitude { dtau: f64, index: usize, value: f64, a_max: f64, smallest: Option<f64> },
    #[error(
        "the acceleration and deceleration stages cover {stages:.4} m, more than d = {d} m \
         (cruise would last {cruise:.4} s){what}"
    )]
    Distance { stages: f64, d: f64, cruise: f64, what: String },
    #[error("no feasible dtau on the grid {grid} s up to {max_dtau} s: {last}")]
    NoFeasible { grid: f64, max_dtau: f64, last: Box<DesignError> },
    /// The smallest-Δτ scan reached [`super::msic::MAX_SCAN_POINTS`] without a feasible step.
    #[error(
        "dtau_grid = {grid} s is too fine: the smallest-dtau scan tried its limit of {limit} grid \
         points (dtau up to {reached} s) without a feasible step length, and the scan runs to \
         {max_dtau} s; choose dtau_grid >= {finest:.3e} s or give dtau"
    )]
    ScanPoints { grid: f64, limit: usize, reached: f64, max_dtau: f64, finest: f64 },
    #[error("the MSIC equations are singular at dtau = {dtau} s")]
    Singular { dtau: f64 },
    #[error("leg {index} ({leg}): {source}")]
    Leg { index: usize, leg: String, source: Box<DesignError> },
    #[error("setting {name} = {value} is not allowed: it must be {allowed}")]
    Setting { name: &'static str, value: f64, allowed: String },
    /// The sine fit of eq. (12) failed.
    #[error(transparent)]
    SineFit(#[from] SineFitError),
    /// No ZVMM impulse sequence (eq. 13) was found.
    #[error(transparent)]
    Zvmm(#[from] ZvmmError),
    /// No TO ZV bang–bang stage (eq. 14) was found.
    #[error(transparent)]
    ToZv(#[from] ToZvError),
    /// No robust command (cone program) meets the request.
    #[error(transparent)]
    Robust(#[from] RobustError),
    /// A convolved shaper with more impulses than [`super::impulses::MAX_IMPULSES`].
    #[error(
        "the {shaper} shaper convolved over {modes} modes has {count} impulses, above the limit of \
         {limit}: it can cancel at most {max_modes} modes (set shaper_modes to at most {max_modes})"
    )]
    Impulses { shaper: &'static str, modes: usize, count: u128, limit: usize, max_modes: usize },
    /// A command whose jib velocity would leave `[0, v_f]`: above the cruise velocity, or
    /// backwards (with the negated deceleration the one means the other).
    #[error(
        "{what} would drive the jib at {low:.4} .. {high:.4} m/s: the velocity must stay within \
         [0, v_f = {v_f:.4} m/s] (never backwards, never above the cruise velocity, which is at most v_max)"
    )]
    Velocity { what: String, low: f64, high: f64, v_f: f64 },
    /// A command that cannot make a move this short within its limits.
    #[error(
        "the {command} command cannot make a move of d = {d} m: {reason}; the shortest move found \
         for it here is d = {d_min:.4} m (torb, msic, robust and the shapers make any d > 0)"
    )]
    ShortMove { command: &'static str, d: f64, d_min: f64, reason: String },
    /// A design whose work or memory, estimated from its settings before it starts, is above
    /// its bound ([`super::bounds`]).
    #[error("{}: {} {}: {}, above the {} bound; {}", .0.command, .0.cause, .0.size, .0.amount, .0.bound, .0.fix)]
    Work(Box<WorkRefusal>),
    /// A design whose result has a value that is not finite.
    #[error("the {command} design is not finite: {what}; the settings are beyond what the model can compute")]
    NonFinite { command: &'static str, what: String },
    /// `command = auto` found no command within the tolerance.
    #[error(transparent)]
    Auto(Box<AutoError>),
    /// A smooth command whose acceleration exceeds the limit.
    #[error("the {command} command peaks at |ü| = {peak:.4} m/s², above a_max = {a_max} m/s²")]
    Peak { command: &'static str, peak: f64, a_max: f64 },
}

/// What a work bound refused ([`DesignError::Work`]): the design, the settings that make it
/// large, how large, the bound and what would fit.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkRefusal {
    pub command: &'static str,
    pub cause: String,
    pub size: String,
    pub amount: String,
    pub bound: String,
    pub fix: String,
}

impl DesignError {
    pub(crate) fn setting(name: &'static str, value: f64, allowed: impl Into<String>) -> Self {
        DesignError::Setting { name, value, allowed: allowed.into() }
    }
}
