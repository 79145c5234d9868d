//! What differs between the two standards for an instance, as data: the
//! name each gives to what a message mentions (a function, a state, a
//! status, a capability flag), its state table, and how a discarded step
//! ends. Each standard's module defines its one `Standard` value; an
//! instance keeps the one its instantiation gave it. A message is written
//! once, with the names of its instance's standard; nothing rewrites it
//! afterwards.

use super::state::{Function, InstanceState, StateTable};
use super::status::Status;

/// One standard, as an instance sees it.
pub struct Standard {
    /// The C name of the function that runs `function`'s work.
    pub function_name: fn(Function) -> &'static str,
    /// The name of a state in the standard's text.
    pub state_name: fn(InstanceState) -> &'static str,
    /// The C name of a status.
    pub status_name: fn(Status) -> &'static str,
    /// Which function may be called in which state.
    pub states: StateTable,
    /// The modelDescription.xml attribute that says whether FMU states can
    /// be got and set.
    pub fmu_state_flag: &'static str,
    /// The attribute that says whether directional derivatives are provided.
    pub directional_derivatives_flag: &'static str,
    /// Where the host chose the interface (co-simulation or Model Exchange).
    pub interface_chosen_by: &'static str,
    /// Whether a step discarded with the model unchanged leaves the
    /// instance where it can step again (rather than in step failed).
    pub discarded_step_stays_in_step_mode: bool,
    /// Whether the standard declares the independent variable `time` as a
    /// variable, with the value reference after the declared ones.
    pub time_after_declared_variables: bool,
}

impl Standard {
    /// The C name of `function`'s work in this standard.
    pub fn function(&self, function: Function) -> &'static str {
        (self.function_name)(function)
    }

    /// The name of `state` in this standard.
    pub fn state(&self, state: InstanceState) -> &'static str {
        (self.state_name)(state)
    }

    /// The C name of a status.
    pub fn status(&self, status: Status) -> &'static str {
        (self.status_name)(status)
    }

    pub fn fmu_state_flag(&self) -> &'static str {
        self.fmu_state_flag
    }

    pub fn directional_derivatives_flag(&self) -> &'static str {
        self.directional_derivatives_flag
    }

    pub fn interface_chosen_by(&self) -> &'static str {
        self.interface_chosen_by
    }
}
