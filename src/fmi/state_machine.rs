//! The FMI 2.0 state machines of Co-Simulation (FMI 2.0.4 §4.2.4) and Model Exchange
//! (§3.2.3), and FMI 3.0.2's (§2.3, §3.2, §4.2), as one table: for every call, the states it
//! is allowed in; and [`Version`], which names each call as the instance's version does. A Co-Simulation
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
        $($name:ident $(/ $three:ident)? => $modes:expr),* $(,)?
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

            /// The FMI 3.0 function that does what this FMI 2.0 one does (None for the FMI 2.0
            /// functions FMI 3.0 has no counterpart of, and for the FMI 3.0 functions).
            fn fmi3_counterpart(self) -> Option<Call> {
                match self {
                    $(Call::$name => counterpart!($($three)?),)*
                    $(Call::$name3 => None,)*
                }
            }
        }
    };
}

macro_rules! counterpart {
    () => {
        None
    };
    ($three:ident) => {
        Some(Call::$three)
    };
}

// The table. FMI 2.0 (after the Modelica Association's Reference-FMUs): functions that this FMU
// does not support (input and output derivatives, directional derivatives) are allowed
// everywhere: they fail with the reason they are unsupported, not with a state error. Each
// FMI 2.0 function names its FMI 3.0 counterpart (`/ Fmi3…`), the spelling an FMI 3.0
// instance's messages use ([`Version::call`]).
calls! {
    SetDebugLogging / Fmi3SetDebugLogging => ANY,
    FreeInstance / Fmi3FreeInstance => ANY,
    SetupExperiment / Fmi3EnterInitializationMode => INST,
    EnterInitializationMode / Fmi3EnterInitializationMode => INST,
    ExitInitializationMode / Fmi3ExitInitializationMode => INIT,
    Terminate / Fmi3Terminate => STEP | EVENT | CONT,
    Reset / Fmi3Reset => ANY,
    GetReal / Fmi3GetFloat64 => INIT | STEP | EVENT | CONT | TERM | ERR,
    GetInteger / Fmi3GetInt32 => INIT | STEP | EVENT | CONT | TERM | ERR,
    GetBoolean / Fmi3GetBoolean => INIT | STEP | EVENT | CONT | TERM | ERR,
    GetString / Fmi3GetString => INIT | STEP | EVENT | CONT | TERM | ERR,
    SetReal / Fmi3SetFloat64 => INST | INIT | STEP | EVENT | CONT,
    SetInteger / Fmi3SetInt32 => INST | INIT | STEP | EVENT,
    SetBoolean / Fmi3SetBoolean => INST | INIT | STEP | EVENT,
    SetString / Fmi3SetString => INST | INIT | STEP | EVENT,
    GetFMUstate / Fmi3GetFMUState => ANY,
    SetFMUstate / Fmi3SetFMUState => ANY,
    FreeFMUstate / Fmi3FreeFMUState => ANY,
    SerializedFMUstateSize / Fmi3SerializedFMUStateSize => ANY,
    SerializeFMUstate / Fmi3SerializeFMUState => ANY,
    DeSerializeFMUstate / Fmi3DeserializeFMUState => ANY,
    GetDirectionalDerivative / Fmi3GetDirectionalDerivative => ANY,
    EnterEventMode / Fmi3EnterEventMode => EVENT | CONT,
    NewDiscreteStates / Fmi3UpdateDiscreteStates => EVENT,
    EnterContinuousTimeMode / Fmi3EnterContinuousTimeMode => EVENT,
    CompletedIntegratorStep / Fmi3CompletedIntegratorStep => CONT,
    SetTime / Fmi3SetTime => EVENT | CONT,
    SetContinuousStates / Fmi3SetContinuousStates => CONT,
    GetDerivatives / Fmi3GetContinuousStateDerivatives => EVENT | CONT | TERM | ERR,
    GetEventIndicators / Fmi3GetEventIndicators => INIT | EVENT | CONT | TERM | ERR,
    GetContinuousStates / Fmi3GetContinuousStates => INIT | EVENT | CONT | TERM | ERR,
    GetNominalsOfContinuousStates / Fmi3GetNominalsOfContinuousStates => INST | EVENT | CONT | TERM | ERR,
    SetRealInputDerivatives => ANY,
    GetRealOutputDerivatives / Fmi3GetOutputDerivatives => ANY,
    DoStep / Fmi3DoStep => STEP,
    // stepInProgress is never entered: there is never a step to cancel.
    CancelStep => 0,
    GetStatus => STEP | TERM,
    GetRealStatus => STEP | TERM,
    GetIntegerStatus => STEP | TERM,
    GetBooleanStatus => STEP | TERM,
    GetStringStatus => STEP | TERM,
    // FMI 3.0.2, the states' "Allowed Function Calls" (§2.3.1 FMU State Settable, §2.3.2
    // Instantiated, §2.3.3 Initialization Mode, §2.3.4 Initialized, §2.3.5 Event Mode, §2.3.8
    // Terminated; §3.2.1 Continuous-Time Mode; §4.2.1 Step Mode), every function with the
    // states the standard allows it in, whether this FMU provides it or not (one it does not
    // provide fails there with the reason). FMI 3.0 has no error state: a call that fails
    // leads to Terminated, which [`Mode::Error`] stands for here (ERR goes with TERM).
    // Co-Simulation without event mode goes from initialization mode to step mode (the same
    // StepComplete as FMI 2's); Model Exchange to event mode and continuous-time mode.
    // fmi3EnterInitializationMode carries the experiment that fmi2SetupExperiment sets.
    ; fmi3:
    Fmi3SetDebugLogging "fmi3SetDebugLogging" => ANY,
    Fmi3FreeInstance "fmi3FreeInstance" => ANY,
    Fmi3EnterInitializationMode "fmi3EnterInitializationMode" => INST,
    Fmi3ExitInitializationMode "fmi3ExitInitializationMode" => INIT,
    // the super state Initialized: event, continuous-time and step mode
    Fmi3Terminate "fmi3Terminate" => STEP | EVENT | CONT,
    Fmi3Reset "fmi3Reset" => ANY,
    // Instantiated lists fmi3Get{VariableType} for the start values
    Fmi3GetFloat64 "fmi3GetFloat64" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetInt32 "fmi3GetInt32" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetInt64 "fmi3GetInt64" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetBoolean "fmi3GetBoolean" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetString "fmi3GetString" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    // continuous-time mode: continuous inputs and continuous-time states, both Float64 here
    Fmi3SetFloat64 "fmi3SetFloat64" => INST | INIT | STEP | EVENT | CONT,
    Fmi3SetInt32 "fmi3SetInt32" => INST | INIT | STEP | EVENT,
    Fmi3SetInt64 "fmi3SetInt64" => INST | INIT | STEP | EVENT,
    Fmi3SetBoolean "fmi3SetBoolean" => INST | INIT | STEP | EVENT,
    Fmi3SetString "fmi3SetString" => INST | INIT | STEP | EVENT,
    // the types no variable of this FMU has (they fail naming the variable's type), with the
    // states of their kind
    Fmi3GetFloat32 "fmi3GetFloat32" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetInt8 "fmi3GetInt8" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetUInt8 "fmi3GetUInt8" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetInt16 "fmi3GetInt16" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetUInt16 "fmi3GetUInt16" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetUInt32 "fmi3GetUInt32" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetUInt64 "fmi3GetUInt64" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetBinary "fmi3GetBinary" => INST | INIT | STEP | EVENT | CONT | TERM | ERR,
    // clocks are active in event mode only (§2.3.5)
    Fmi3GetClock "fmi3GetClock" => EVENT,
    Fmi3SetFloat32 "fmi3SetFloat32" => INST | INIT | STEP | EVENT | CONT,
    Fmi3SetInt8 "fmi3SetInt8" => INST | INIT | STEP | EVENT,
    Fmi3SetUInt8 "fmi3SetUInt8" => INST | INIT | STEP | EVENT,
    Fmi3SetInt16 "fmi3SetInt16" => INST | INIT | STEP | EVENT,
    Fmi3SetUInt16 "fmi3SetUInt16" => INST | INIT | STEP | EVENT,
    Fmi3SetUInt32 "fmi3SetUInt32" => INST | INIT | STEP | EVENT,
    Fmi3SetUInt64 "fmi3SetUInt64" => INST | INIT | STEP | EVENT,
    Fmi3SetBinary "fmi3SetBinary" => INST | INIT | STEP | EVENT,
    Fmi3SetClock "fmi3SetClock" => EVENT,
    // §2.2.9 (Dependencies of Variables) names no state: a query of the model structure,
    // allowed in every one
    Fmi3GetNumberOfVariableDependencies "fmi3GetNumberOfVariableDependencies" => ANY,
    Fmi3GetVariableDependencies "fmi3GetVariableDependencies" => ANY,
    Fmi3GetFMUState "fmi3GetFMUState" => ANY,
    Fmi3SetFMUState "fmi3SetFMUState" => ANY,
    Fmi3FreeFMUState "fmi3FreeFMUState" => ANY,
    Fmi3SerializedFMUStateSize "fmi3SerializedFMUStateSize" => ANY,
    Fmi3SerializeFMUState "fmi3SerializeFMUState" => ANY,
    Fmi3DeserializeFMUState "fmi3DeserializeFMUState" => ANY,
    Fmi3GetDirectionalDerivative "fmi3GetDirectionalDerivative" => INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3GetAdjointDerivative "fmi3GetAdjointDerivative" => INIT | STEP | EVENT | CONT | TERM | ERR,
    Fmi3EnterConfigurationMode "fmi3EnterConfigurationMode" => INST | STEP | EVENT,
    // only from configuration or reconfiguration mode, which this FMU never enters
    Fmi3ExitConfigurationMode "fmi3ExitConfigurationMode" => 0,
    Fmi3GetIntervalDecimal "fmi3GetIntervalDecimal" => INIT | EVENT,
    Fmi3GetIntervalFraction "fmi3GetIntervalFraction" => INIT | EVENT,
    Fmi3GetShiftDecimal "fmi3GetShiftDecimal" => INIT,
    Fmi3GetShiftFraction "fmi3GetShiftFraction" => INIT,
    Fmi3SetIntervalDecimal "fmi3SetIntervalDecimal" => INIT,
    Fmi3SetIntervalFraction "fmi3SetIntervalFraction" => INIT,
    Fmi3SetShiftDecimal "fmi3SetShiftDecimal" => INIT,
    Fmi3SetShiftFraction "fmi3SetShiftFraction" => INIT,
    Fmi3EvaluateDiscreteStates "fmi3EvaluateDiscreteStates" => EVENT,
    Fmi3UpdateDiscreteStates "fmi3UpdateDiscreteStates" => EVENT,
    // from continuous-time mode (Model Exchange) or from step mode of a Co-Simulation with
    // event mode, which this FMU does not offer (hasEventMode = false)
    Fmi3EnterEventMode "fmi3EnterEventMode" => CONT,
    Fmi3EnterContinuousTimeMode "fmi3EnterContinuousTimeMode" => EVENT,
    Fmi3CompletedIntegratorStep "fmi3CompletedIntegratorStep" => CONT,
    Fmi3SetTime "fmi3SetTime" => CONT,
    Fmi3SetContinuousStates "fmi3SetContinuousStates" => CONT,
    Fmi3GetContinuousStateDerivatives "fmi3GetContinuousStateDerivatives" => INIT | EVENT | CONT | TERM | ERR,
    Fmi3GetEventIndicators "fmi3GetEventIndicators" => INIT | EVENT | CONT | TERM | ERR,
    Fmi3GetContinuousStates "fmi3GetContinuousStates" => INIT | EVENT | CONT | TERM | ERR,
    // initialization mode, the super state Initialized and Terminated (not Instantiated,
    // unlike FMI 2.0)
    Fmi3GetNominalsOfContinuousStates "fmi3GetNominalsOfContinuousStates" => INIT | EVENT | CONT | TERM | ERR,
    Fmi3GetNumberOfEventIndicators "fmi3GetNumberOfEventIndicators" => INST | EVENT,
    Fmi3GetNumberOfContinuousStates "fmi3GetNumberOfContinuousStates" => INST | EVENT,
    // from event mode of a Co-Simulation with event mode
    Fmi3EnterStepMode "fmi3EnterStepMode" => EVENT,
    Fmi3GetOutputDerivatives "fmi3GetOutputDerivatives" => STEP | TERM | ERR,
    Fmi3DoStep "fmi3DoStep" => STEP,
    // clock activation mode of Scheduled Execution, which this FMU does not offer
    Fmi3ActivateModelPartition "fmi3ActivateModelPartition" => 0,
}

/// The FMI version an instance was created through: its messages name that version's
/// functions. This is the one place that knows both spellings (with [`Call::name`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// fmi2Instantiate.
    Fmi2,
    /// fmi3InstantiateModelExchange or fmi3InstantiateCoSimulation.
    Fmi3,
}

impl Version {
    /// `call`, an FMI 2.0 function, as this version names it: itself in FMI 2.0, its FMI 3.0
    /// counterpart in FMI 3.0 (fmi2SetupExperiment's experiment is fmi3EnterInitializationMode's,
    /// fmi2NewDiscreteStates is fmi3UpdateDiscreteStates, fmi2SetReal fmi3SetFloat64). The few
    /// FMI 2.0 functions without one (fmi2CancelStep, fmi2Get…Status) are named by no message of
    /// an FMI 3.0 instance.
    pub fn call(self, call: Call) -> Call {
        match self {
            Version::Fmi2 => call,
            Version::Fmi3 => call.fmi3_counterpart().unwrap_or(call),
        }
    }

    /// How an instance of the interface (Model Exchange or Co-Simulation) is created in this
    /// version.
    pub fn instantiation(self, model_exchange: bool) -> &'static str {
        match (self, model_exchange) {
            (Version::Fmi2, true) => "fmi2Instantiate with fmuType = fmi2ModelExchange",
            (Version::Fmi2, false) => "fmi2Instantiate with fmuType = fmi2CoSimulation",
            (Version::Fmi3, true) => "fmi3InstantiateModelExchange",
            (Version::Fmi3, false) => "fmi3InstantiateCoSimulation",
        }
    }

    /// The modes in which fmi2SetReal / fmi3SetFloat64 sets a continuous state of a Model
    /// Exchange instance. FMI 2.0.4 §3.2.3, condition 5 of the table (a clarification of
    /// 2.0.1): continuous-time mode only. FMI 3.0.2 §2.3.5 and §3.2.1 (fmi-standard #1955,
    /// #1956): event mode (the states have `reinit = false`) and continuous-time mode.
    /// Before initialization ends the states are `initial = calculated`, which neither
    /// standard lets an importer set.
    pub fn sets_states_in(self) -> Modes {
        match self {
            Version::Fmi2 => Modes(CONT),
            Version::Fmi3 => Modes(EVENT | CONT),
        }
    }

    /// Where [`Version::sets_states_in`] comes from, for messages.
    pub fn state_setting_rule(self) -> &'static str {
        match self {
            Version::Fmi2 => "FMI 2.0.4 section 3.2.3, condition 5 of its table",
            Version::Fmi3 => "FMI 3.0.2 sections 2.3.5 and 3.2.1",
        }
    }

    /// The standard's name, for messages ("FMI 2.0", "FMI 3.0").
    pub fn standard(self) -> &'static str {
        match self {
            Version::Fmi2 => "FMI 2.0",
            Version::Fmi3 => "FMI 3.0",
        }
    }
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
    fn each_version_names_its_own_functions() {
        for (two, three) in [
            (Call::SetupExperiment, "fmi3EnterInitializationMode"),
            (Call::Reset, "fmi3Reset"),
            (Call::SetReal, "fmi3SetFloat64"),
            (Call::NewDiscreteStates, "fmi3UpdateDiscreteStates"),
            (Call::GetDerivatives, "fmi3GetContinuousStateDerivatives"),
            (Call::DeSerializeFMUstate, "fmi3DeserializeFMUState"),
        ] {
            assert_eq!(Version::Fmi2.call(two), two);
            assert_eq!(Version::Fmi3.call(two).name(), three);
        }
        assert!(!Version::Fmi3.instantiation(false).contains("fmi2"));
        assert!(Version::Fmi3.sets_states_in().contains(Mode::EventMode));
        assert!(!Version::Fmi2.sets_states_in().contains(Mode::EventMode));
    }

    #[test]
    fn fmi3_co_simulation_follows_the_fmi2_states() {
        // the same instance serves both: a call and its FMI 3 counterpart share their states
        for (two, three) in [
            (Call::DoStep, Call::Fmi3DoStep),
            (Call::EnterInitializationMode, Call::Fmi3EnterInitializationMode),
            (Call::ExitInitializationMode, Call::Fmi3ExitInitializationMode),
            (Call::Terminate, Call::Fmi3Terminate),
            (Call::SetInteger, Call::Fmi3SetInt64),
            (Call::GetFMUstate, Call::Fmi3GetFMUState),
        ] {
            assert_eq!(two.allowed(), three.allowed(), "{two} and {three}");
        }
    }
}
