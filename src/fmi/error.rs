//! Why an FMI call failed. Every message names what was wrong and what is
//! allowed; the boundary logs it through the importer's logger (category
//! `logStatusError`, or `logStatusDiscard` for [`FmuError::Discard`]) and
//! maps it to the returned `fmi2Status`.

use super::state_machine::{Call, Mode};
use crate::command::DesignError;
use crate::model::{ModalError, ParamError};
use crate::sim::{RunError, SimError};
use thiserror::Error;

/// An error of an FMI call.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum FmuError {
    /// The call is not allowed in the instance's current state.
    #[error("{call} is not allowed in {mode}: it is allowed in {allowed}")]
    NotAllowed { call: Call, mode: Mode, allowed: String },
    /// A plant parameter breaks a rule of the core (`Params::validate`).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The command cannot be designed (infeasible, bad design setting).
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The integration failed, or a tolerance is out of range.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The plant has no modal decomposition (for `omega_n`, `vib_amp`).
    #[error(transparent)]
    Modal(#[from] ModalError),
    /// An FMU parameter out of the range this unit supports.
    #[error("parameter {name} = {value} is not allowed: it must be {allowed}")]
    Setting { name: &'static str, value: String, allowed: String },
    /// No variable has this value reference.
    #[error("value reference {vr} does not exist: the value references of this FMU are 0 to {last}")]
    UnknownReference { vr: u32, last: usize },
    /// The value reference belongs to a variable of another type.
    #[error("value reference {vr} is {name}, a{article} {actual}, not a {requested}", article = if actual.starts_with(['E', 'I']) { "n" } else { "" })]
    WrongType { vr: u32, name: String, actual: &'static str, requested: &'static str },
    /// The variable cannot be set now (output, fixed parameter after initialization, …).
    #[error("{name} cannot be set {when}: {why}")]
    NotSettable { name: String, when: String, why: String },
    /// An FMI 3 array of values whose length is not the number of value references.
    #[error(
        "nValues = {values} is not allowed with nValueReferences = {references}: every variable of \
         this FMU is a scalar, so nValues must equal nValueReferences"
    )]
    ValueCount { references: usize, values: usize },
    /// The maneuver script failed (its message carries the script's line and position).
    #[error("maneuver: {0}")]
    Script(String),
    /// A pointer argument the call needs is NULL.
    #[error("argument {0} is NULL")]
    Null(&'static str),
    /// The communication point is not where the instance stands.
    #[error(
        "the communication point {given} s is not the instance's time {expected} s \
         (the previous step ended there; difference {diff:e} s)",
        diff = given - expected
    )]
    CommunicationPoint { given: f64, expected: f64 },
    /// A communication point that is not a finite number.
    #[error("currentCommunicationPoint = {0} s is not allowed: it must be a finite time")]
    CommunicationPointNotFinite(f64),
    /// A step longer than this unit takes in one call.
    #[error(
        "communicationStepSize = {h:e} s is not allowed: a step is at most {max} s \
         (its work grows with its length; take several steps)"
    )]
    StepTooLong { h: f64, max: f64 },
    /// A step whose end rounds to its start (or behind the instance's time).
    #[error(
        "the step from t = {t} s by h = {h:e} s does not advance the time: at t the resolution \
         of a time is {resolution:e} s, so t + h rounds to t; take a step longer than that \
         (or start the experiment nearer 0)"
    )]
    NoProgress { t: f64, h: f64, resolution: f64 },
    /// A step past the longest run this unit simulates.
    #[error(
        "the step to {end} s ends {elapsed:e} s after the start time {start} s: a run of this FMU \
         lasts at most {max:e} s",
        elapsed = end - start
    )]
    Horizon { end: f64, start: f64, max: f64 },
    /// A string longer than this unit accepts.
    #[error("{name} has {len} bytes: it may have at most {max} (the longest file path Linux accepts)")]
    TooLong { name: String, len: usize, max: usize },
    /// A saved state whose simulation would need a maneuver script to run again.
    #[error(
        "the FMU state's simulation is driven by the maneuver script {0:?}, and restoring a state \
         never runs a script: restore it into an instance initialized with the same parameters \
         and maneuver (such as the one that saved it)"
    )]
    RestoreScript(String),
    /// A Model Exchange function called on a Co-Simulation instance; `instantiate` is how the
    /// instance's FMI version creates a Model Exchange instance.
    #[error(
        "{what} belongs to Model Exchange, and this instance was created for Co-Simulation \
         ({instantiate} creates a Model Exchange instance)"
    )]
    NotModelExchange { what: &'static str, instantiate: &'static str },
    /// A continuous-state array of the wrong length (Model Exchange).
    #[error(
        "{what} has {given} values: this FMU has {expected} continuous states (theta, q[1..30], \
         theta_dot, q_dot[1..30], x, v, psi_integral, whatever n_modes is)"
    )]
    StateCount { given: usize, what: &'static str, expected: usize },
    /// An output (or a state the outputs read) that would not be finite: the run stops
    /// rather than report it with fmi2OK.
    #[error(
        "{name} would be {value} at t = {t} s ({when}): every output must be a finite number, and \
         the settings or the state have left what the model can compute in double precision \
         (an extreme setting, e.g. a tiny g or a huge cable length or initial rate)"
    )]
    OutputNotFinite { name: String, value: f64, t: f64, when: &'static str },
    /// A continuous state that is not a finite number (Model Exchange).
    #[error(
        "continuous state {index} ({name}) = {value} is not allowed: every state must be a finite number"
    )]
    StateNotFinite { index: usize, name: String, value: f64 },
    /// A time given to fmi2SetTime (`call`, or fmi3SetTime) outside the run.
    #[error(
        "{call}({t} s) is not allowed: the time must be finite, at or after the start time \
         {start} s and at most {max:e} s after it"
    )]
    Time { call: Call, t: f64, start: f64, max: f64 },
    /// An event-indicator array of another length than the XML's numberOfEventIndicators.
    #[error("{given} event indicators were asked for: this FMU has none (numberOfEventIndicators = 0)")]
    EventIndicators { given: usize },
    /// A step size that is not a finite number > 0.
    #[error("communicationStepSize = {0} s is not allowed: it must be a finite number > 0")]
    StepSize(f64),
    /// A step past the stop time given in `experiment` (fmi2SetupExperiment or
    /// fmi3EnterInitializationMode).
    #[error("the step to {end} s goes past the stop time {stop} s given in {experiment}")]
    PastStop { end: f64, stop: f64, experiment: Call },
    /// An input (`u_acc_ext`, `x_target`, `v_demand`) set to what it cannot hold: an input,
    /// not a parameter.
    #[error("input {name} = {value} is not allowed: it must be a finite number")]
    Input { name: &'static str, value: f64 },
    /// An experiment setting out of range.
    #[error("{name} = {value} is not allowed: it must be {allowed}")]
    Experiment { name: &'static str, value: f64, allowed: &'static str },
    /// A log category that the modelDescription does not declare.
    #[error("log category {0:?} is not declared by this FMU: the categories are {1}")]
    Category(String, String),
    /// Values that need the designed command and the simulation, after an initialization that
    /// failed; `reset` is the instance's fmi2Reset or fmi3Reset.
    #[error("{what} has no value yet: initialization did not succeed (call {reset} and initialize again)")]
    NotInitialized { what: &'static str, reset: Call },
    /// An output read before initialization: it has no start value (`initial = calculated`).
    #[error(
        "{what} has no value before initialization: the FMU computes it when initialization ends \
         ({exit}), or at its first read in initialization mode"
    )]
    BeforeInitialization { what: &'static str, exit: Call },
    /// A function this FMU does not provide (Model Exchange, directional derivatives, …).
    #[error("{call} is not supported: {why}")]
    Unsupported { call: Call, why: &'static str },
    /// An `fmi2FMUstate` this instance did not hand out (or already freed).
    #[error("the FMU state {0:p} was not created by this instance or was already freed")]
    UnknownState(*const ()),
    /// A serialized FMU state that cannot be read.
    #[error("the serialized FMU state cannot be read: {0}")]
    Serialization(String),
    /// Status information that cannot be given (returned as fmi2Discard, not an error).
    #[error("{0}")]
    Discard(String),
    /// fmi2Instantiate refused to create an instance.
    #[error("{0}")]
    Instantiate(String),
    /// A panic inside the FMU, caught at the boundary.
    #[error("internal error (please report it): {0}")]
    Panic(String),
}

impl From<RunError> for FmuError {
    /// The core runner's failures keep their own kind (a parameter, a design, the integrator).
    fn from(e: RunError) -> Self {
        match e {
            RunError::Param(e) => FmuError::Param(e),
            RunError::Design(e) => FmuError::Design(e),
            RunError::Sim(e) => FmuError::Sim(e),
            RunError::Modal(e) => FmuError::Modal(e),
            RunError::StateLength { len, expected } => FmuError::setting(
                "initial state",
                len,
                format!("{expected} values (2 n + 2), as the settings give"),
            ),
        }
    }
}

impl FmuError {
    /// A [`FmuError::Setting`] for an FMU-level parameter rule.
    pub fn setting(name: &'static str, value: impl ToString, allowed: impl Into<String>) -> Self {
        FmuError::Setting { name, value: value.to_string(), allowed: allowed.into() }
    }
}
