//! FMI 3.0's names and state table, for the engine's messages and checks
//! ([`Standard`]).

use crate::engine::standard::Standard;
use crate::engine::state::{Function, InstanceState, StateTable};
use crate::engine::status::Status;

use InstanceState as S;

/// FMI 3.0, as its instances see it. Its state machine (sections 2.3 and
/// 3.2) differs from FMI 2.0's for three Model Exchange functions: Event
/// Mode does not list `fmi3EnterEventMode` (it is entered from
/// Continuous-Time Mode, and in co-simulation from Step Mode, which this
/// exporter's co-simulation without event mode never allows);
/// Initialization Mode lists `fmi3GetContinuousStateDerivatives` and
/// `fmi3GetNominalsOfContinuousStates`, Instantiated lists no nominals.
pub static FMI3: Standard = Standard {
    function_name,
    state_name,
    status_name,
    states: StateTable::shared()
        .with(Function::EnterEventMode, &[S::ContinuousTimeMode])
        .with(Function::GetDerivatives, ME_READABLE)
        .with(Function::GetNominalsOfContinuousStates, ME_READABLE),
    fmu_state_flag: "canGetAndSetFMUState",
    directional_derivatives_flag: "providesDirectionalDerivatives",
    interface_chosen_by: "the function called: fmi3InstantiateCoSimulation or fmi3InstantiateModelExchange",
    // fmi3Discard promises the FMU is as it was: the instance stays in
    // Step Mode (unless the model had completed the step).
    time_after_declared_variables: true,
    discarded_step_stays_in_step_mode: true,
};

/// Where the Model Exchange getters of states and derivatives may be called.
const ME_READABLE: &[InstanceState] =
    &[S::InitializationMode, S::Terminated, S::Error, S::EventMode, S::ContinuousTimeMode];

/// The FMI 3.0 function an FMI 3.0 call runs this work for (FMI 2.0's
/// `fmi2SetupExperiment` is part of `fmi3EnterInitializationMode`).
pub fn function_name(function: Function) -> &'static str {
    match function {
        Function::SetDebugLogging => "fmi3SetDebugLogging",
        Function::FreeInstance => "fmi3FreeInstance",
        Function::SetupExperiment => "fmi3EnterInitializationMode",
        Function::EnterInitializationMode => "fmi3EnterInitializationMode",
        Function::ExitInitializationMode => "fmi3ExitInitializationMode",
        Function::Terminate => "fmi3Terminate",
        Function::Reset => "fmi3Reset",
        Function::GetReal => "fmi3GetFloat64",
        Function::GetInteger => "fmi3GetInt32",
        Function::GetBoolean => "fmi3GetBoolean",
        Function::GetString => "fmi3GetString",
        Function::SetReal => "fmi3SetFloat64",
        Function::SetInteger => "fmi3SetInt32",
        Function::SetBoolean => "fmi3SetBoolean",
        Function::SetString => "fmi3SetString",
        Function::GetFMUstate => "fmi3GetFMUState",
        Function::SetFMUstate => "fmi3SetFMUState",
        Function::FreeFMUstate => "fmi3FreeFMUState",
        Function::SerializedFMUstateSize => "fmi3SerializedFMUStateSize",
        Function::SerializeFMUstate => "fmi3SerializeFMUState",
        Function::DeSerializeFMUstate => "fmi3DeserializeFMUState",
        Function::GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
        Function::SetRealInputDerivatives => "fmi3SetRealInputDerivatives",
        Function::GetRealOutputDerivatives => "fmi3GetOutputDerivatives",
        Function::DoStep => "fmi3DoStep",
        Function::CancelStep => "fmi3CancelStep",
        Function::GetStatus => "fmi3GetStatus",
        Function::GetRealStatus => "fmi3GetRealStatus",
        Function::GetIntegerStatus => "fmi3GetIntegerStatus",
        Function::GetBooleanStatus => "fmi3GetBooleanStatus",
        Function::GetStringStatus => "fmi3GetStringStatus",
        Function::EnterEventMode => "fmi3EnterEventMode",
        Function::NewDiscreteStates => "fmi3UpdateDiscreteStates",
        Function::EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
        Function::CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
        Function::SetTime => "fmi3SetTime",
        Function::SetContinuousStates => "fmi3SetContinuousStates",
        Function::GetEventIndicators => "fmi3GetEventIndicators",
        Function::GetContinuousStates => "fmi3GetContinuousStates",
        Function::GetDerivatives => "fmi3GetContinuousStateDerivatives",
        Function::GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
    }
}

/// FMI 3.0's Step Mode is FMI 2.0's step complete (and its step failed a
/// Step Mode after a failed step); the other states have one name.
fn state_name(state: InstanceState) -> &'static str {
    match state {
        S::StepComplete => "step mode",
        S::StepFailed => "step mode after a failed step",
        _ => state.name(),
    }
}

fn status_name(status: Status) -> &'static str {
    match status {
        Status::OK => "fmi3OK",
        Status::Warning => "fmi3Warning",
        Status::Discard => "fmi3Discard",
        Status::Error => "fmi3Error",
        Status::Fatal => "fmi3Fatal",
        Status::Pending => "fmi3Pending",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::standard::FMI2;
    use Function as F;

    fn letter(state: InstanceState) -> char {
        b"INCPFXTEZVK"[state as usize] as char
    }

    /// FMI 3.0's differences, row by row in the letters of FMI 2.0's table
    /// (`crate::fmi2::standard`): only these three functions are admitted
    /// elsewhere than in FMI 2.0.
    const FMI3_DIFFERENCES: &[(Function, &str)] =
        &[(F::EnterEventMode, "K"), (F::GetDerivatives, "NVKTE"), (F::GetNominalsOfContinuousStates, "NVKTE")];

    #[test]
    fn fmi3_instances_differ_from_fmi2_in_three_functions_only() {
        for function in Function::ALL {
            let fmi3 = FMI3_DIFFERENCES.iter().find(|(f, _)| *f == function);
            for state in InstanceState::ALL {
                let expected = match fmi3 {
                    Some((_, allowed)) => allowed.contains(letter(state)),
                    None => FMI2.states.allows(function, state),
                };
                assert_eq!(
                    FMI3.states.allows(function, state),
                    expected,
                    "{} in state {}",
                    function_name(function),
                    state.name()
                );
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
                    assert!(!FMI3.states.allows(function, state), "{} in {}", function_name(function), state.name());
                }
            }
        }
    }
}
