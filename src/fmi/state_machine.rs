//! The FMI 2.0 state machines of Co-Simulation (FMI 2.0.4 §4.2.4) and Model Exchange
//! (§3.2.3) as one table: for every call, the states it is allowed in. A Co-Simulation
//! instance goes from initialization to step mode, a Model Exchange instance to event mode
//! and continuous-time mode; each interface's own calls are allowed only in its states. The boundary checks the table
//! before any call body runs; a call outside its states returns fmi2Error and
//! logs which states would have been right.
//!
//! This FMU never returns fmi2Pending or fmi2Discard from fmi2DoStep, so the
//! standard's `stepInProgress`, `stepFailed` and `stepCanceled` states are
//! never entered and do not appear here. Every call that returns fmi2Error
//! puts the instance into [`Mode::Error`], from which fmi2Reset,
//! fmi2SetFMUstate or fmi2FreeInstance lead out.

use std::fmt;

/// The state of an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Mode {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// After initialization and after every successful fmi2DoStep (`stepComplete`).
    StepComplete,
    /// Model Exchange: after initialization and after fmi2EnterEventMode.
    EventMode,
    /// Model Exchange: after fmi2EnterContinuousTimeMode.
    ContinuousTimeMode,
    /// After fmi2Terminate.
    Terminated,
    /// After a call returned fmi2Error.
    Error,
}

impl Mode {
    const ALL: [Mode; 7] = [
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::StepComplete,
        Mode::EventMode,
        Mode::ContinuousTimeMode,
        Mode::Terminated,
        Mode::Error,
    ];

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Mode::Instantiated => "the instantiated state",
            Mode::InitializationMode => "initialization mode",
            Mode::StepComplete => "step mode",
            Mode::EventMode => "event mode",
            Mode::ContinuousTimeMode => "continuous-time mode",
            Mode::Terminated => "the terminated state",
            Mode::Error => "the error state",
        })
    }
}

/// A set of modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Modes(u8);

const INST: u8 = 1 << Mode::Instantiated as u8;
const INIT: u8 = 1 << Mode::InitializationMode as u8;
const STEP: u8 = 1 << Mode::StepComplete as u8;
const EVENT: u8 = 1 << Mode::EventMode as u8;
const CONT: u8 = 1 << Mode::ContinuousTimeMode as u8;
const TERM: u8 = 1 << Mode::Terminated as u8;
const ERR: u8 = 1 << Mode::Error as u8;
const ANY: u8 = INST | INIT | STEP | EVENT | CONT | TERM | ERR;

impl Modes {
    /// Whether `mode` is in the set.
    pub fn contains(self, mode: Mode) -> bool {
        self.0 & mode.bit() != 0
    }

    /// The set in words, for messages.
    pub fn describe(self) -> String {
        let names: Vec<String> =
            Mode::ALL.iter().filter(|m| self.contains(**m)).map(|m| m.to_string()).collect();
        match names.len() {
            0 => "no state of this FMU".to_string(),
            1 => names[0].clone(),
            n => format!("{} or {}", names[..n - 1].join(", "), names[n - 1]),
        }
    }
}

macro_rules! calls {
    ($($name:ident => $modes:expr),* $(,)?) => {
        /// Every FMI 2.0 function that takes an instance.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call {
            $($name,)*
        }

        impl Call {
            /// The modes the call is allowed in.
            pub fn allowed(self) -> Modes {
                match self {
                    $(Call::$name => Modes($modes),)*
                }
            }

            /// The C function's name (`fmi2DoStep`, …).
            pub fn name(self) -> &'static str {
                match self {
                    $(Call::$name => concat!("fmi2", stringify!($name)),)*
                }
            }
        }
    };
}

// The table (after the Modelica Association's Reference-FMUs). Functions that this FMU does
// not support (input and output derivatives, directional derivatives) are allowed everywhere:
// they fail with the reason they are unsupported, not with a state error.
calls! {
    SetDebugLogging => ANY,
    FreeInstance => ANY,
    SetupExperiment => INST,
    EnterInitializationMode => INST,
    ExitInitializationMode => INIT,
    Terminate => STEP | EVENT | CONT,
    Reset => ANY,
    GetReal => INIT | STEP | EVENT | CONT | TERM | ERR,
    GetInteger => INIT | STEP | EVENT | CONT | TERM | ERR,
    GetBoolean => INIT | STEP | EVENT | CONT | TERM | ERR,
    GetString => INIT | STEP | EVENT | CONT | TERM | ERR,
    SetReal => INST | INIT | STEP | EVENT | CONT,
    SetInteger => INST | INIT | STEP | EVENT,
    SetBoolean => INST | INIT | STEP | EVENT,
    SetString => INST | INIT | STEP | EVENT,
    GetFMUstate => ANY,
    SetFMUstate => ANY,
    FreeFMUstate => ANY,
    SerializedFMUstateSize => ANY,
    SerializeFMUstate => ANY,
    DeSerializeFMUstate => ANY,
    GetDirectionalDerivative => ANY,
    EnterEventMode => EVENT | CONT,
    NewDiscreteStates => EVENT,
    EnterContinuousTimeMode => EVENT,
    CompletedIntegratorStep => CONT,
    SetTime => EVENT | CONT,
    SetContinuousStates => CONT,
    GetDerivatives => EVENT | CONT | TERM | ERR,
    GetEventIndicators => INIT | EVENT | CONT | TERM | ERR,
    GetContinuousStates => INIT | EVENT | CONT | TERM | ERR,
    GetNominalsOfContinuousStates => INST | EVENT | CONT | TERM | ERR,
    SetRealInputDerivatives => ANY,
    GetRealOutputDerivatives => ANY,
    DoStep => STEP,
    // stepInProgress is never entered: there is never a step to cancel.
    CancelStep => 0,
    GetStatus => STEP | TERM,
    GetRealStatus => STEP | TERM,
    GetIntegerStatus => STEP | TERM,
    GetBooleanStatus => STEP | TERM,
    GetStringStatus => STEP | TERM,
}

impl fmt::Display for Call {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_in_step_mode() {
        let a = Call::DoStep.allowed();
        assert!(a.contains(Mode::StepComplete));
        for m in [
            Mode::Instantiated,
            Mode::InitializationMode,
            Mode::EventMode,
            Mode::ContinuousTimeMode,
            Mode::Terminated,
            Mode::Error,
        ] {
            assert!(!a.contains(m), "{m}");
        }
    }

    #[test]
    fn model_exchange_calls_only_in_its_modes() {
        assert!(!Call::SetContinuousStates.allowed().contains(Mode::EventMode));
        assert!(Call::SetContinuousStates.allowed().contains(Mode::ContinuousTimeMode));
        assert_eq!(Call::NewDiscreteStates.allowed().describe(), "event mode");
        for call in [Call::SetTime, Call::GetDerivatives, Call::CompletedIntegratorStep, Call::EnterEventMode]
        {
            assert!(!call.allowed().contains(Mode::StepComplete), "{call}");
        }
    }

    #[test]
    fn describe_lists_the_states() {
        assert_eq!(
            Call::SetReal.allowed().describe(),
            "the instantiated state, initialization mode, step mode, event mode or continuous-time mode"
        );
        assert_eq!(Call::CancelStep.allowed().describe(), "no state of this FMU");
    }

    #[test]
    fn names_are_the_c_names() {
        assert_eq!(Call::DeSerializeFMUstate.name(), "fmi2DeSerializeFMUstate");
        assert_eq!(Call::GetReal.to_string(), "fmi2GetReal");
    }
}
