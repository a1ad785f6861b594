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
    (
        $($name:ident => $modes:expr),* $(,)?
        ; fmi3: $($name3:ident $cname3:literal => $modes3:expr),* $(,)?
    ) => {
        /// Every FMI 2.0 and FMI 3.0 function that takes an instance (the FMI 3 ones are
        /// the variants `Fmi3…`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call {
            $($name,)*
            $($name3,)*
        }

        impl Call {
            /// The modes the call is allowed in.
            pub fn allowed(self) -> Modes {
                match self {
                    $(Call::$name => Modes($modes),)*
                    $(Call::$name3 => Modes($modes3),)*
                }
            }

            /// Whether the call only reads Real values (fmi2GetReal, fmi3GetFloat64): every
            /// other call may change what an output reads.
            pub fn reads_reals(self) -> bool {
                matches!(self, Call::GetReal | Call::Fmi3GetFloat64)
            }

            /// The C function's name (`fmi2DoStep`, `fmi3DoStep`, …).
            pub fn name(self) -> &'static str {
                match self {
                    $(Call::$name => concat!("fmi2", stringify!($name)),)*
                    $(Call::$name3 => $cname3,)*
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
    // FMI 3.0 (§3.2, §4.2): Co-Simulation with eventModeUsed = false goes from initialization
    // mode to step mode (the same StepComplete as FMI 2's) and never enters event mode; Model
    // Exchange goes to event mode and continuous-time mode, as in FMI 2.
    // fmi3EnterInitializationMode carries the experiment that fmi2SetupExperiment sets.
    // Functions this FMU does not provide are allowed everywhere, as above.
    ; fmi3:
    Fmi3SetDebugLogging "fmi3SetDebugLogging" => ANY,
    Fmi3FreeInstance "fmi3FreeInstance" => ANY,
    Fmi3EnterInitializationMode "fmi3EnterInitializationMode" => INST,
    Fmi3ExitInitializationMode "fmi3ExitInitializationMode" => INIT,
    Fmi3Terminate "fmi3Terminate" => STEP | EVENT | CONT,
    Fmi3Reset "fmi3Reset" => ANY,
    Fmi3GetFloat64 "fmi3GetFloat64" => INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetInt32 "fmi3GetInt32" => INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetInt64 "fmi3GetInt64" => INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetBoolean "fmi3GetBoolean" => INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetString "fmi3GetString" => INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3SetFloat64 "fmi3SetFloat64" => INST | INIT | STEP | EVENT | CONT,
    Fmi3SetInt32 "fmi3SetInt32" => INST | INIT | STEP | EVENT,
    Fmi3SetInt64 "fmi3SetInt64" => INST | INIT | STEP | EVENT,
    Fmi3SetBoolean "fmi3SetBoolean" => INST | INIT | STEP | EVENT,
    Fmi3SetString "fmi3SetString" => INST | INIT | STEP | EVENT,
    // the types no variable of this FMU has: they fail naming the variable's type
    Fmi3GetFloat32 "fmi3GetFloat32" => ANY,
    Fmi3GetInt8 "fmi3GetInt8" => ANY,
    Fmi3GetUInt8 "fmi3GetUInt8" => ANY,
    Fmi3GetInt16 "fmi3GetInt16" => ANY,
    Fmi3GetUInt16 "fmi3GetUInt16" => ANY,
    Fmi3GetUInt32 "fmi3GetUInt32" => ANY,
    Fmi3GetUInt64 "fmi3GetUInt64" => ANY,
    Fmi3GetBinary "fmi3GetBinary" => ANY,
    Fmi3GetClock "fmi3GetClock" => ANY,
    Fmi3SetFloat32 "fmi3SetFloat32" => ANY,
    Fmi3SetInt8 "fmi3SetInt8" => ANY,
    Fmi3SetUInt8 "fmi3SetUInt8" => ANY,
    Fmi3SetInt16 "fmi3SetInt16" => ANY,
    Fmi3SetUInt16 "fmi3SetUInt16" => ANY,
    Fmi3SetUInt32 "fmi3SetUInt32" => ANY,
    Fmi3SetUInt64 "fmi3SetUInt64" => ANY,
    Fmi3SetBinary "fmi3SetBinary" => ANY,
    Fmi3SetClock "fmi3SetClock" => ANY,
    Fmi3GetNumberOfVariableDependencies "fmi3GetNumberOfVariableDependencies" => ANY,
    Fmi3GetVariableDependencies "fmi3GetVariableDependencies" => ANY,
    Fmi3GetFMUState "fmi3GetFMUState" => ANY,
    Fmi3SetFMUState "fmi3SetFMUState" => ANY,
    Fmi3FreeFMUState "fmi3FreeFMUState" => ANY,
    Fmi3SerializedFMUStateSize "fmi3SerializedFMUStateSize" => ANY,
    Fmi3SerializeFMUState "fmi3SerializeFMUState" => ANY,
    Fmi3DeserializeFMUState "fmi3DeserializeFMUState" => ANY,
    Fmi3GetDirectionalDerivative "fmi3GetDirectionalDerivative" => ANY,
    Fmi3GetAdjointDerivative "fmi3GetAdjointDerivative" => ANY,
    Fmi3EnterConfigurationMode "fmi3EnterConfigurationMode" => ANY,
    Fmi3ExitConfigurationMode "fmi3ExitConfigurationMode" => ANY,
    Fmi3GetIntervalDecimal "fmi3GetIntervalDecimal" => ANY,
    Fmi3GetIntervalFraction "fmi3GetIntervalFraction" => ANY,
    Fmi3GetShiftDecimal "fmi3GetShiftDecimal" => ANY,
    Fmi3GetShiftFraction "fmi3GetShiftFraction" => ANY,
    Fmi3SetIntervalDecimal "fmi3SetIntervalDecimal" => ANY,
    Fmi3SetIntervalFraction "fmi3SetIntervalFraction" => ANY,
    Fmi3SetShiftDecimal "fmi3SetShiftDecimal" => ANY,
    Fmi3SetShiftFraction "fmi3SetShiftFraction" => ANY,
    Fmi3EvaluateDiscreteStates "fmi3EvaluateDiscreteStates" => ANY,
    Fmi3UpdateDiscreteStates "fmi3UpdateDiscreteStates" => EVENT,
    Fmi3EnterEventMode "fmi3EnterEventMode" => EVENT | CONT,
    Fmi3EnterContinuousTimeMode "fmi3EnterContinuousTimeMode" => EVENT,
    Fmi3CompletedIntegratorStep "fmi3CompletedIntegratorStep" => CONT,
    Fmi3SetTime "fmi3SetTime" => EVENT | CONT,
    Fmi3SetContinuousStates "fmi3SetContinuousStates" => CONT,
    Fmi3GetContinuousStateDerivatives "fmi3GetContinuousStateDerivatives" => INIT | EVENT | CONT | TERM | ERR,
    Fmi3GetEventIndicators "fmi3GetEventIndicators" => INIT | EVENT | CONT | TERM | ERR,
    Fmi3GetContinuousStates "fmi3GetContinuousStates" => INIT | EVENT | CONT | TERM | ERR,
    Fmi3GetNominalsOfContinuousStates "fmi3GetNominalsOfContinuousStates" => INST | INIT | EVENT | CONT | TERM | ERR,
    Fmi3GetNumberOfEventIndicators "fmi3GetNumberOfEventIndicators" => ANY,
    Fmi3GetNumberOfContinuousStates "fmi3GetNumberOfContinuousStates" => ANY,
    Fmi3EnterStepMode "fmi3EnterStepMode" => ANY,
    Fmi3GetOutputDerivatives "fmi3GetOutputDerivatives" => ANY,
    Fmi3DoStep "fmi3DoStep" => STEP,
    Fmi3ActivateModelPartition "fmi3ActivateModelPartition" => ANY,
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
        assert_eq!(Call::Fmi3DeserializeFMUState.name(), "fmi3DeserializeFMUState");
        assert_eq!(Call::Fmi3DoStep.to_string(), "fmi3DoStep");
    }

    #[test]
    fn fmi3_co_simulation_follows_the_fmi2_states() {
        // the same instance serves both: a call and its FMI 3 counterpart share their states
        for (two, three) in [
            (Call::DoStep, Call::Fmi3DoStep),
            (Call::EnterInitializationMode, Call::Fmi3EnterInitializationMode),
            (Call::ExitInitializationMode, Call::Fmi3ExitInitializationMode),
            (Call::Terminate, Call::Fmi3Terminate),
            (Call::GetReal, Call::Fmi3GetFloat64),
            (Call::SetInteger, Call::Fmi3SetInt64),
            (Call::GetFMUstate, Call::Fmi3GetFMUState),
        ] {
            assert_eq!(two.allowed(), three.allowed(), "{two} and {three}");
        }
    }
}
