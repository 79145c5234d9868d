//! The standard an instance was made by, and the name each standard gives
//! to what a message mentions: a function, a state, a status, a capability
//! flag. A message is written once, with the names of its instance's
//! standard; nothing rewrites it afterwards.

use crate::fmi2::state::{Function, InstanceState};
use crate::fmi2::types::fmi2Status;

/// FMI 2.0 or FMI 3.0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    /// The C name of `function`'s work in this standard.
    pub fn function(self, function: Function) -> &'static str {
        match self {
            Standard::Fmi2 => function.name(),
            Standard::Fmi3 => function.fmi3_name(),
        }
    }

    /// The name of `state` in this standard: FMI 3.0's Step Mode is FMI
    /// 2.0's step complete (and its step failed a Step Mode after a failed
    /// step); the other states have one name.
    pub fn state(self, state: InstanceState) -> &'static str {
        match (self, state) {
            (Standard::Fmi3, InstanceState::StepComplete) => "step mode",
            (Standard::Fmi3, InstanceState::StepFailed) => "step mode after a failed step",
            _ => state.name(),
        }
    }

    /// The C name of a status.
    pub fn status(self, status: fmi2Status) -> &'static str {
        use fmi2Status::*;
        match (self, status) {
            (Standard::Fmi2, _) => crate::fmi2::types::status_name(status),
            (Standard::Fmi3, fmi2OK) => "fmi3OK",
            (Standard::Fmi3, fmi2Warning) => "fmi3Warning",
            (Standard::Fmi3, fmi2Discard) => "fmi3Discard",
            (Standard::Fmi3, fmi2Error) => "fmi3Error",
            (Standard::Fmi3, fmi2Fatal) => "fmi3Fatal",
            (Standard::Fmi3, fmi2Pending) => "fmi3Pending",
        }
    }

    /// The modelDescription.xml attribute that says whether FMU states can
    /// be got and set.
    pub fn fmu_state_flag(self) -> &'static str {
        match self {
            Standard::Fmi2 => "canGetAndSetFMUstate",
            Standard::Fmi3 => "canGetAndSetFMUState",
        }
    }

    /// The attribute that says whether directional derivatives are provided.
    pub fn directional_derivatives_flag(self) -> &'static str {
        match self {
            Standard::Fmi2 => "providesDirectionalDerivative",
            Standard::Fmi3 => "providesDirectionalDerivatives",
        }
    }

    /// Where the host chose the interface (co-simulation or Model Exchange).
    pub fn interface_chosen_by(self) -> &'static str {
        match self {
            Standard::Fmi2 => "the fmuType given to fmi2Instantiate",
            Standard::Fmi3 => "the function called: fmi3InstantiateCoSimulation or fmi3InstantiateModelExchange",
        }
    }
}
