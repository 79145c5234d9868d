//! The instance's state machine as plain data: which function may be
//! called in which state. The states and the table here are those of FMI
//! 2.0's co-simulation (FMI 2.0.4, section 4.2.4) and Model Exchange
//! (section 3.2.3), which both standards share but for three functions
//! ([`StateTable::with`]; each standard keeps its table in its
//! `Standard`). The two share the states from instantiation to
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

/// Every instance function of the co-simulation and Model Exchange APIs,
/// by the work it does (each standard names it: `Standard::function_name`).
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

    /// Whether the standards' state tables may differ on this function's
    /// row (FMI 3.0 enters event mode from continuous-time mode only, and
    /// reads derivatives and nominals in initialization mode but not
    /// nominals when instantiated); every other row is the shared table's,
    /// so a call of such a function (each call site names a constant one)
    /// tests the state against a constant mask, with no load of its
    /// instance's table.
    pub const fn row_varies(self) -> bool {
        matches!(self, Self::EnterEventMode | Self::GetDerivatives | Self::GetNominalsOfContinuousStates)
    }

    /// The states in which the table both standards share admits the function.
    const fn shared_allowed_states(self) -> u16 {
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
}

/// The shared table, whose rows are constants at every call site.
const SHARED: StateTable = StateTable::shared();

/// Which function may be called in which state: a mask of states for each
/// function (one load and one bit test on every call).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateTable([u16; Function::ALL.len()]);

impl StateTable {
    /// The table both standards share (FMI 2.0's).
    pub const fn shared() -> Self {
        let mut masks = [0; Function::ALL.len()];
        let mut i = 0;
        while i < masks.len() {
            masks[Function::ALL[i] as usize] = Function::ALL[i].shared_allowed_states();
            i += 1;
        }
        StateTable(masks)
    }

    /// This table with `function` admitted in `states` only: only a row
    /// that [varies](Function::row_varies) (checked when the table is made,
    /// at compile time).
    pub const fn with(mut self, function: Function, states: &[InstanceState]) -> Self {
        assert!(function.row_varies(), "a standard's table differs from the shared one only on the rows that vary");
        self.0[function as usize] = mask(states);
        self
    }

    /// Whether `function` may be called in `state`.
    #[inline]
    pub fn allows(&self, function: Function, state: InstanceState) -> bool {
        let row = if function.row_varies() { self.0[function as usize] } else { SHARED.0[function as usize] };
        row & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_functions_are_listed_in_their_order() {
        for (i, function) in Function::ALL.iter().enumerate() {
            assert_eq!(*function as usize, i);
        }
        for (i, state) in InstanceState::ALL.iter().enumerate() {
            assert_eq!(*state as usize, i);
        }
    }

    #[test]
    fn a_function_of_one_interface_is_refused_in_every_state_of_the_other() {
        let table = StateTable::shared();
        for function in Function::ALL {
            for state in InstanceState::ALL {
                if let (Some(f), Some(s)) = (function.interface(), state.interface())
                    && f != s
                {
                    assert!(!table.allows(function, state), "{function:?} in {}", state.name());
                }
            }
        }
    }
}
