//! The FMI 2.0 co-simulation state machine (FMI 2.0.4, section 4.2.4) as
//! plain data: which function may be called in which state.
//!
//! This project's instances never enter `StepInProgress` or `StepCanceled`
//! (`fmi2DoStep` is synchronous), but the table keeps them so that it stays
//! the standard's.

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
}

impl InstanceState {
    pub const ALL: [InstanceState; 9] = [
        Self::Instantiated,
        Self::InitializationMode,
        Self::StepComplete,
        Self::StepInProgress,
        Self::StepFailed,
        Self::StepCanceled,
        Self::Terminated,
        Self::Error,
        Self::Fatal,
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

const ALL_BUT_FATAL: u16 = mask(&[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepInProgress,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);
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
]);
const READABLE: u16 =
    mask(&[S::InitializationMode, S::StepComplete, S::StepFailed, S::StepCanceled, S::Terminated, S::Error]);
const WRITABLE: u16 = mask(&[S::Instantiated, S::InitializationMode, S::StepComplete]);
const STATUS_QUERY: u16 = mask(&[S::StepComplete, S::StepInProgress, S::StepFailed, S::Terminated]);

/// Every instance function of the FMI 2.0 co-simulation API.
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
}

impl Function {
    pub const ALL: [Function; 31] = [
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
    ];

    /// The C name of the function, for log messages.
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
            Self::Terminate => mask(&[S::StepComplete, S::StepFailed]),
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
            Self::SetRealInputDerivatives => WRITABLE,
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
        }
    }

    pub fn allowed_in(self, state: InstanceState) -> bool {
        self.allowed_states() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Function as F;

    /// The standard's table, written out row by row independently of the
    /// masks above: I = instantiated, N = initialization mode, C = step
    /// complete, P = step in progress, F = step failed, X = step canceled,
    /// T = terminated, E = error, Z = fatal.
    const TABLE: &[(Function, &str)] = &[
        (F::SetDebugLogging, "INCPFXTE"),
        (F::FreeInstance, "INCFXTEZ"),
        (F::SetupExperiment, "I"),
        (F::EnterInitializationMode, "I"),
        (F::ExitInitializationMode, "N"),
        (F::Terminate, "CF"),
        (F::Reset, "INCFXTE"),
        (F::GetReal, "NCFXTE"),
        (F::GetInteger, "NCFXTE"),
        (F::GetBoolean, "NCFXTE"),
        (F::GetString, "NCFXTE"),
        (F::SetReal, "INC"),
        (F::SetInteger, "INC"),
        (F::SetBoolean, "INC"),
        (F::SetString, "INC"),
        (F::GetFMUstate, "INCFXTE"),
        (F::SetFMUstate, "INCFXTE"),
        (F::FreeFMUstate, "INCFXTE"),
        (F::SerializedFMUstateSize, "INCFXTE"),
        (F::SerializeFMUstate, "INCFXTE"),
        (F::DeSerializeFMUstate, "INCFXTE"),
        (F::GetDirectionalDerivative, "NCFXTE"),
        (F::SetRealInputDerivatives, "INC"),
        (F::GetRealOutputDerivatives, "CFXTE"),
        (F::DoStep, "C"),
        (F::CancelStep, "P"),
        (F::GetStatus, "CPFT"),
        (F::GetRealStatus, "CPFT"),
        (F::GetIntegerStatus, "CPFT"),
        (F::GetBooleanStatus, "CPFT"),
        (F::GetStringStatus, "CPFT"),
    ];

    fn letter(state: InstanceState) -> char {
        b"INCPFXTEZ"[state as usize] as char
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
        assert_eq!(checked, 31 * 9);
    }
}
