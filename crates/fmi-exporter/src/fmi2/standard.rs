//! FMI 2.0's names and state table, for the engine's messages and checks
//! ([`Standard`]).

use super::types::status_name;
use crate::engine::standard::Standard;
use crate::engine::state::{Function, InstanceState, StateTable};

/// FMI 2.0, as its instances see it.
pub static FMI2: Standard = Standard {
    function_name,
    state_name: InstanceState::name,
    status_name,
    states: StateTable::shared(),
    fmu_state_flag: "canGetAndSetFMUstate",
    directional_derivatives_flag: "providesDirectionalDerivative",
    interface_chosen_by: "the fmuType given to fmi2Instantiate",
    // fmi2Discard: the instance enters step failed.
    time_after_declared_variables: false,
    discarded_step_stays_in_step_mode: false,
};

/// The FMI 2.0 C name of the function.
pub fn function_name(function: Function) -> &'static str {
    match function {
        Function::SetDebugLogging => "fmi2SetDebugLogging",
        Function::FreeInstance => "fmi2FreeInstance",
        Function::SetupExperiment => "fmi2SetupExperiment",
        Function::EnterInitializationMode => "fmi2EnterInitializationMode",
        Function::ExitInitializationMode => "fmi2ExitInitializationMode",
        Function::Terminate => "fmi2Terminate",
        Function::Reset => "fmi2Reset",
        Function::GetReal => "fmi2GetReal",
        Function::GetInteger => "fmi2GetInteger",
        Function::GetBoolean => "fmi2GetBoolean",
        Function::GetString => "fmi2GetString",
        Function::SetReal => "fmi2SetReal",
        Function::SetInteger => "fmi2SetInteger",
        Function::SetBoolean => "fmi2SetBoolean",
        Function::SetString => "fmi2SetString",
        Function::GetFMUstate => "fmi2GetFMUstate",
        Function::SetFMUstate => "fmi2SetFMUstate",
        Function::FreeFMUstate => "fmi2FreeFMUstate",
        Function::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
        Function::SerializeFMUstate => "fmi2SerializeFMUstate",
        Function::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
        Function::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
        Function::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
        Function::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
        Function::DoStep => "fmi2DoStep",
        Function::CancelStep => "fmi2CancelStep",
        Function::GetStatus => "fmi2GetStatus",
        Function::GetRealStatus => "fmi2GetRealStatus",
        Function::GetIntegerStatus => "fmi2GetIntegerStatus",
        Function::GetBooleanStatus => "fmi2GetBooleanStatus",
        Function::GetStringStatus => "fmi2GetStringStatus",
        Function::EnterEventMode => "fmi2EnterEventMode",
        Function::NewDiscreteStates => "fmi2NewDiscreteStates",
        Function::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
        Function::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
        Function::SetTime => "fmi2SetTime",
        Function::SetContinuousStates => "fmi2SetContinuousStates",
        Function::GetEventIndicators => "fmi2GetEventIndicators",
        Function::GetContinuousStates => "fmi2GetContinuousStates",
        Function::GetDerivatives => "fmi2GetDerivatives",
        Function::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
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
                assert_eq!(
                    FMI2.states.allows(*function, state),
                    expected,
                    "{} in state {}",
                    function_name(*function),
                    state.name()
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 41 * 11);
    }
}
