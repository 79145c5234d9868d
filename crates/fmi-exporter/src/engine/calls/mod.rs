//! The work of each exported function, which both standards' C exports
//! run: each turns the host's raw arguments into safe values (refusing NULL
//! pointers and foreign instance pointers), then runs the instance's method
//! through the boundary (`super::boundary::call_with`). The arguments are
//! C's (pointers, lengths, C ints); an export only renames its standard's
//! types and checks what its standard adds.
//!
//! Safety, for every function here: the host passes arguments as its
//! standard states (an instance pointer its instantiation returned, or NULL;
//! arrays of the stated length, or NULL). NULL and foreign instance
//! pointers are detected and refused; a dangling pointer or a too-short
//! array cannot be detected.

mod fmu_state;
mod lifecycle;
mod model_exchange;
mod values;
pub(crate) use fmu_state::*;
pub(crate) use lifecycle::*;
pub(crate) use model_exchange::*;
pub(crate) use values::*;

use std::ffi::c_int;

/// What every file here uses.
mod prelude {
    pub(super) use super::EventInfo;
    pub(super) use crate::ValueReference;
    pub(super) use crate::boundary;
    pub(super) use crate::engine::boundary::{Component, array, array_mut, call, call_with, listed, null_argument};
    pub(super) use crate::engine::instance::{
        BooleanValue, DiscreteStatesUpdate, HostValue, Instance, IntegerValue, RealValue,
    };
    pub(super) use crate::engine::state::Function;
    pub(super) use crate::engine::status::Status;
    pub(super) use std::ffi::{CStr, c_char, c_int, c_void};
    pub(super) use std::panic::{AssertUnwindSafe, catch_unwind};
    pub(super) use std::ptr;
}

/// What a Model Exchange event update reports, laid out as C's
/// `fmi2EventInfo` (FMI 2.0 passes it as it is; FMI 3.0 copies its fields
/// into its own output arguments). Booleans are C ints.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
#[allow(non_snake_case)]
pub struct EventInfo {
    pub newDiscreteStatesNeeded: c_int,
    pub terminateSimulation: c_int,
    pub nominalsOfContinuousStatesChanged: c_int,
    pub valuesOfContinuousStatesChanged: c_int,
    pub nextEventTimeDefined: c_int,
    pub nextEventTime: f64,
}
