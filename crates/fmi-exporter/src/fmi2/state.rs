//! The FMI 2.0 state machines of co-simulation (FMI 2.0.4, section 4.2.4)
//! and Model Exchange (section 3.2.3) as plain data: which function may be
//! called in which state. The two share the states from instantiation to
//! initialization mode and from terminated on; after initialization a
//! co-simulation instance is in `StepComplete` & co., a Model Exchange one
//! in `EventMode` or `ContinuousTimeMode`. A function of one interface is
//! therefore refused in every state an instance of the other can reach.
//!
//! This project's instances never enter `StepInProgress` or `StepCanceled`
//! (`fmi2DoStep` is synchronous), but the table keeps them so that it stays
//! the standard's.

use crate::model::Interface;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InstanceState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    // Model Exchange (after the co-simulation states, whose numbers the
    // FMU state format keeps).
    EventMode,
    ContinuousTimeMode,
}

impl InstanceState {
    pub const ALL: [InstanceState; 11] = [
        Self::Instantiated,
        Self::InitializationMode,
        Self::StepComplete,
        Self::StepInProgress,
        Self::StepFailed,
        Self::StepCanceled,
        Self::Terminated,
        Self::Error,
        Self::Fatal,
        Self::EventMode,
        Self::ContinuousTimeMode,
    ];

    const fn bit(self) -> u16 {
        1 << self as u16
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "instantiated",
            Self::InitializationMode => "initialization mode",
            Self::StepComplete => "step complete",
            Self::StepInProgress => "step in progress",
            Self::StepFailed => "step failed",
            Self::StepCanceled => "step canceled",
            Self::Terminated => "terminated",
            Self::Error => "error",
            Self::Fatal => "fatal",
            Self::EventMode => "event mode",
            Self::ContinuousTimeMode => "continuous-time mode",
        }
    }

    /// The interface whose instances alone reach this state, if only one does.
    pub fn interface(self) -> Option<Interface> {
        match self {
            Self::StepComplete | Self::StepInProgress | Self::StepFailed | Self::StepCanceled => {
                Some(Interface::CoSimulation)
            }
            Self::EventMode | Self::ContinuousTimeMode => Some(Interface::ModelExchange),
            _ => None,
        }
    }
}

use InstanceState as S;

const fn mask(states: &[InstanceState]) -> u16 {
    let mut bits = 0;
    let mut i = 0;
    while i < states.len() {
        bits |= states[i].bit();
        i += 1;
    }
    bits
}

/// Model Exchange's two states after initialization, where the common
/// functions are allowed as in `StepComplete`.
const ME_RUNNING: u16 = mask(&[S::EventMode, S::ContinuousTimeMode]);
const ALL_BUT_FATAL: u16 = mask(&[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepInProgress,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]) | ME_RUNNING;
/// Every state from which the instance can be freed, reset or its FMU state
/// handled: all but step-in-progress and fatal.
const SETTLED: u16 = mask(&[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]) | ME_RUNNING;
const READABLE: u16 =
    mask(&[S::InitializationMode, S::StepComplete, S::StepFailed, S::StepCanceled, S::Terminated, S::Error])
        | ME_RUNNING;
const WRITABLE: u16 = mask(&[S::Instantiated, S::InitializationMode, S::StepComplete]) | ME_RUNNING;
/// Where the Model Exchange getters of states, derivatives and event
/// indicators may be called (FMI 2.0 leaves derivatives out of
/// initialization mode and adds instantiated for the nominals).
const ME_READABLE: u16 = mask(&[S::InitializationMode, S::Terminated, S::Error]) | ME_RUNNING;
const STATUS_QUERY: u16 = mask(&[S::StepComplete, S::StepInProgress, S::StepFailed, S::Terminated]);

/// Every instance function of the FMI 2.0 co-simulation and Model Exchange APIs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetEventIndicators,
    GetContinuousStates,
    GetDerivatives,
    GetNominalsOfContinuousStates,
}

impl Function {
    pub const ALL: [Function; 41] = [
        Self::SetDebugLogging,
        Self::FreeInstance,
        Self::SetupExperiment,
        Self::EnterInitializationMode,
        Self::ExitInitializationMode,
        Self::Terminate,
        Self::Reset,
        Self::GetReal,
        Self::GetInteger,
        Self::GetBoolean,
        Self::GetString,
        Self::SetReal,
        Self::SetInteger,
        Self::SetBoolean,
        Self::SetString,
        Self::GetFMUstate,
        Self::SetFMUstate,
        Self::FreeFMUstate,
        Self::SerializedFMUstateSize,
        Self::SerializeFMUstate,
        Self::DeSerializeFMUstate,
        Self::GetDirectionalDerivative,
        Self::SetRealInputDerivatives,
        Self::GetRealOutputDerivatives,
        Self::DoStep,
        Self::CancelStep,
        Self::GetStatus,
        Self::GetRealStatus,
        Self::GetIntegerStatus,
        Self::GetBooleanStatus,
        Self::GetStringStatus,
        Self::EnterEventMode,
        Self::NewDiscreteStates,
        Self::EnterContinuousTimeMode,
        Self::CompletedIntegratorStep,
        Self::SetTime,
        Self::SetContinuousStates,
        Self::GetEventIndicators,
        Self::GetContinuousStates,
        Self::GetDerivatives,
        Self::GetNominalsOfContinuousStates,
    ];

    /// The FMI 2.0 C name of the function (FMI 3.0's: [`Function::fmi3_name`]).
    pub fn name(self) -> &'static str {
        match self {
            Self::SetDebugLogging => "fmi2SetDebugLogging",
            Self::FreeInstance => "fmi2FreeInstance",
            Self::SetupExperiment => "fmi2SetupExperiment",
            Self::EnterInitializationMode => "fmi2EnterInitializationMode",
            Self::ExitInitializationMode => "fmi2ExitInitializationMode",
            Self::Terminate => "fmi2Terminate",
            Self::Reset => "fmi2Reset",
            Self::GetReal => "fmi2GetReal",
            Self::GetInteger => "fmi2GetInteger",
            Self::GetBoolean => "fmi2GetBoolean",
            Self::GetString => "fmi2GetString",
            Self::SetReal => "fmi2SetReal",
            Self::SetInteger => "fmi2SetInteger",
            Self::SetBoolean => "fmi2SetBoolean",
            Self::SetString => "fmi2SetString",
            Self::GetFMUstate => "fmi2GetFMUstate",
            Self::SetFMUstate => "fmi2SetFMUstate",
            Self::FreeFMUstate => "fmi2FreeFMUstate",
            Self::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Self::SerializeFMUstate => "fmi2SerializeFMUstate",
            Self::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Self::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Self::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Self::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Self::DoStep => "fmi2DoStep",
            Self::CancelStep => "fmi2CancelStep",
            Self::GetStatus => "fmi2GetStatus",
            Self::GetRealStatus => "fmi2GetRealStatus",
            Self::GetIntegerStatus => "fmi2GetIntegerStatus",
            Self::GetBooleanStatus => "fmi2GetBooleanStatus",
            Self::GetStringStatus => "fmi2GetStringStatus",
            Self::EnterEventMode => "fmi2EnterEventMode",
            Self::NewDiscreteStates => "fmi2NewDiscreteStates",
            Self::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Self::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Self::SetTime => "fmi2SetTime",
            Self::SetContinuousStates => "fmi2SetContinuousStates",
            Self::GetEventIndicators => "fmi2GetEventIndicators",
            Self::GetContinuousStates => "fmi2GetContinuousStates",
            Self::GetDerivatives => "fmi2GetDerivatives",
            Self::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The function of the same meaning in FMI 3.0, for its messages: the
    /// FMI 3.0 function an FMI 3.0 call runs this work for (FMI 2.0's
    /// `fmi2SetupExperiment` is part of `fmi3EnterInitializationMode`).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            Self::SetDebugLogging => "fmi3SetDebugLogging",
            Self::FreeInstance => "fmi3FreeInstance",
            Self::SetupExperiment => "fmi3EnterInitializationMode",
            Self::EnterInitializationMode => "fmi3EnterInitializationMode",
            Self::ExitInitializationMode => "fmi3ExitInitializationMode",
            Self::Terminate => "fmi3Terminate",
            Self::Reset => "fmi3Reset",
            Self::GetReal => "fmi3GetFloat64",
            Self::GetInteger => "fmi3GetInt32",
            Self::GetBoolean => "fmi3GetBoolean",
            Self::GetString => "fmi3GetString",
            Self::SetReal => "fmi3SetFloat64",
            Self::SetInteger => "fmi3SetInt32",
            Self::SetBoolean => "fmi3SetBoolean",
            Self::SetString => "fmi3SetString",
            Self::GetFMUstate => "fmi3GetFMUState",
            Self::SetFMUstate => "fmi3SetFMUState",
            Self::FreeFMUstate => "fmi3FreeFMUState",
            Self::SerializedFMUstateSize => "fmi3SerializedFMUStateSize",
            Self::SerializeFMUstate => "fmi3SerializeFMUState",
            Self::DeSerializeFMUstate => "fmi3DeserializeFMUState",
            Self::GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            Self::SetRealInputDerivatives => "fmi3SetRealInputDerivatives",
            Self::GetRealOutputDerivatives => "fmi3GetOutputDerivatives",
            Self::DoStep => "fmi3DoStep",
            Self::CancelStep => "fmi3CancelStep",
            Self::GetStatus => "fmi3GetStatus",
            Self::GetRealStatus => "fmi3GetRealStatus",
            Self::GetIntegerStatus => "fmi3GetIntegerStatus",
            Self::GetBooleanStatus => "fmi3GetBooleanStatus",
            Self::GetStringStatus => "fmi3GetStringStatus",
            Self::EnterEventMode => "fmi3EnterEventMode",
            Self::NewDiscreteStates => "fmi3UpdateDiscreteStates",
            Self::EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
            Self::CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
            Self::SetTime => "fmi3SetTime",
            Self::SetContinuousStates => "fmi3SetContinuousStates",
            Self::GetEventIndicators => "fmi3GetEventIndicators",
            Self::GetContinuousStates => "fmi3GetContinuousStates",
            Self::GetDerivatives => "fmi3GetContinuousStateDerivatives",
            Self::GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
        }
    }

    /// The interface the function belongs to; `None` for the common ones.
    pub fn interface(self) -> Option<Interface> {
        match self {
            Self::SetRealInputDerivatives
            | Self::GetRealOutputDerivatives
            | Self::DoStep
            | Self::CancelStep
            | Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus => Some(Interface::CoSimulation),
            Self::EnterEventMode
            | Self::NewDiscreteStates
            | Self::EnterContinuousTimeMode
            | Self::CompletedIntegratorStep
            | Self::SetTime
            | Self::SetContinuousStates
            | Self::GetEventIndicators
            | Self::GetContinuousStates
            | Self::GetDerivatives
            | Self::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    fn allowed_states(self) -> u16 {
        match self {
            Self::SetDebugLogging => ALL_BUT_FATAL,
            // Freeing is allowed even after a fatal error: the standard asks
            // hosts to call nothing then, but if one frees the instance,
            // releasing its memory is the only useful answer.
            Self::FreeInstance => SETTLED | S::Fatal.bit(),
            Self::SetupExperiment | Self::EnterInitializationMode => S::Instantiated.bit(),
            Self::ExitInitializationMode => S::InitializationMode.bit(),
            Self::Terminate => mask(&[S::StepComplete, S::StepFailed]) | ME_RUNNING,
            Self::Reset => SETTLED,
            Self::GetReal | Self::GetInteger | Self::GetBoolean | Self::GetString => READABLE,
            Self::SetReal | Self::SetInteger | Self::SetBoolean | Self::SetString => WRITABLE,
            Self::GetFMUstate
            | Self::SetFMUstate
            | Self::FreeFMUstate
            | Self::SerializedFMUstateSize
            | Self::SerializeFMUstate
            | Self::DeSerializeFMUstate => SETTLED,
            Self::GetDirectionalDerivative => READABLE,
            Self::SetRealInputDerivatives => WRITABLE & !ME_RUNNING,
            Self::GetRealOutputDerivatives => {
                mask(&[S::StepComplete, S::StepFailed, S::StepCanceled, S::Terminated, S::Error])
            }
            Self::DoStep => S::StepComplete.bit(),
            Self::CancelStep => S::StepInProgress.bit(),
            Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus => STATUS_QUERY,
            Self::EnterEventMode | Self::SetTime => ME_RUNNING,
            Self::NewDiscreteStates | Self::EnterContinuousTimeMode => S::EventMode.bit(),
            Self::CompletedIntegratorStep | Self::SetContinuousStates => S::ContinuousTimeMode.bit(),
            Self::GetEventIndicators | Self::GetContinuousStates => ME_READABLE,
            Self::GetDerivatives => ME_READABLE & !S::InitializationMode.bit(),
            Self::GetNominalsOfContinuousStates => (ME_READABLE & !S::InitializationMode.bit()) | S::Instantiated.bit(),
        }
    }

    pub fn allowed_in(self, state: InstanceState) -> bool {
        self.allowed_states() & state.bit() != 0
    }

    /// The states of an FMI 3.0 instance (whose `fmi3*` functions call these)
    /// in which the function is admitted. FMI 3.0's state machine (sections
    /// 2.3 and 3.2) differs from FMI 2.0's for three Model Exchange functions:
    /// Event Mode does not list `fmi3EnterEventMode` (it is entered from
    /// Continuous-Time Mode, and in co-simulation from Step Mode, which this
    /// exporter's co-simulation without event mode never allows);
    /// Initialization Mode lists `fmi3GetContinuousStateDerivatives` and
    /// `fmi3GetNominalsOfContinuousStates`, Instantiated lists no nominals.
    fn fmi3_allowed_states(self) -> u16 {
        match self {
            Self::EnterEventMode => S::ContinuousTimeMode.bit(),
            Self::GetDerivatives | Self::GetNominalsOfContinuousStates => ME_READABLE,
            _ => self.allowed_states(),
        }
    }

    pub fn allowed_in_fmi3(self, state: InstanceState) -> bool {
        self.fmi3_allowed_states() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Function as F;

    /// The standard's two tables, written out row by row independently of
    /// the masks above: I = instantiated, N = initialization mode, C = step
    /// complete, P = step in progress, F = step failed, X = step canceled,
    /// T = terminated, E = error, Z = fatal (co-simulation, 4.2.4), and
    /// V = event mode, K = continuous-time mode (Model Exchange, 3.2.3).
    const TABLE: &[(Function, &str)] = &[
        (F::SetDebugLogging, "INCPFXTEVK"),
        (F::FreeInstance, "INCFXTEZVK"),
        (F::SetupExperiment, "I"),
        (F::EnterInitializationMode, "I"),
        (F::ExitInitializationMode, "N"),
        (F::Terminate, "CFVK"),
        (F::Reset, "INCFXTEVK"),
        (F::GetReal, "NCFXTEVK"),
        (F::GetInteger, "NCFXTEVK"),
        (F::GetBoolean, "NCFXTEVK"),
        (F::GetString, "NCFXTEVK"),
        (F::SetReal, "INCVK"),
        (F::SetInteger, "INCVK"),
        (F::SetBoolean, "INCVK"),
        (F::SetString, "INCVK"),
        (F::GetFMUstate, "INCFXTEVK"),
        (F::SetFMUstate, "INCFXTEVK"),
        (F::FreeFMUstate, "INCFXTEVK"),
        (F::SerializedFMUstateSize, "INCFXTEVK"),
        (F::SerializeFMUstate, "INCFXTEVK"),
        (F::DeSerializeFMUstate, "INCFXTEVK"),
        (F::GetDirectionalDerivative, "NCFXTEVK"),
        (F::SetRealInputDerivatives, "INC"),
        (F::GetRealOutputDerivatives, "CFXTE"),
        (F::DoStep, "C"),
        (F::CancelStep, "P"),
        (F::GetStatus, "CPFT"),
        (F::GetRealStatus, "CPFT"),
        (F::GetIntegerStatus, "CPFT"),
        (F::GetBooleanStatus, "CPFT"),
        (F::GetStringStatus, "CPFT"),
        (F::EnterEventMode, "VK"),
        (F::NewDiscreteStates, "V"),
        (F::EnterContinuousTimeMode, "V"),
        (F::CompletedIntegratorStep, "K"),
        (F::SetTime, "VK"),
        (F::SetContinuousStates, "K"),
        (F::GetEventIndicators, "NVKTE"),
        (F::GetContinuousStates, "NVKTE"),
        (F::GetDerivatives, "VKTE"),
        (F::GetNominalsOfContinuousStates, "IVKTE"),
    ];

    fn letter(state: InstanceState) -> char {
        b"INCPFXTEZVK"[state as usize] as char
    }

    #[test]
    fn every_function_and_state_matches_the_standard_table() {
        assert_eq!(TABLE.len(), Function::ALL.len());
        let mut checked = 0;
        for (function, allowed) in TABLE {
            for state in InstanceState::ALL {
                let expected = allowed.contains(letter(state));
                assert_eq!(function.allowed_in(state), expected, "{} in state {}", function.name(), state.name());
                checked += 1;
            }
        }
        assert_eq!(checked, 41 * 11);
    }

    /// FMI 3.0's differences, row by row in the letters above: only these
    /// three functions are admitted elsewhere than in FMI 2.0.
    const FMI3_DIFFERENCES: &[(Function, &str)] =
        &[(F::EnterEventMode, "K"), (F::GetDerivatives, "NVKTE"), (F::GetNominalsOfContinuousStates, "NVKTE")];

    #[test]
    fn fmi3_instances_differ_from_fmi2_in_three_functions_only() {
        for function in Function::ALL {
            let fmi3 = FMI3_DIFFERENCES.iter().find(|(f, _)| *f == function);
            for state in InstanceState::ALL {
                let expected = match fmi3 {
                    Some((_, allowed)) => allowed.contains(letter(state)),
                    None => function.allowed_in(state),
                };
                assert_eq!(function.allowed_in_fmi3(state), expected, "{} in state {}", function.name(), state.name());
            }
        }
    }

    #[test]
    fn a_function_of_one_interface_is_refused_in_every_state_of_the_other() {
        for function in Function::ALL {
            for state in InstanceState::ALL {
                if let (Some(f), Some(s)) = (function.interface(), state.interface())
                    && f != s
                {
                    assert!(!function.allowed_in(state), "{} in {}", function.name(), state.name());
                    assert!(!function.allowed_in_fmi3(state), "{} in {} (FMI 3.0)", function.name(), state.name());
                }
            }
        }
    }
}
