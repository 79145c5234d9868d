//! The C types of the FMI 2.0 API, named exactly as in the standard's
//! headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`) so that the header
//! cbindgen writes refers to them by the standard's names.
//!
//! Enumerations passed *into* the FMU (`fmi2Type`, `fmi2StatusKind`) are
//! plain integers here: a host may pass any value, and an out-of-range value
//! must be refused, not be undefined behaviour.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

pub use crate::engine::Status;
use std::ffi::{c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// Status returned by every FMI 2.0 function, ordered by severity: the
/// engine's [`Status`], whose values are `fmi2Status`'s (`fmi2OK` 0 ...
/// `fmi2Pending` 5), under the standard's name (the C header names it so).
pub type fmi2Status = Status;
pub const fmi2OK: fmi2Status = Status::OK;
pub const fmi2Warning: fmi2Status = Status::Warning;
pub const fmi2Discard: fmi2Status = Status::Discard;
pub const fmi2Error: fmi2Status = Status::Error;
pub const fmi2Fatal: fmi2Status = Status::Fatal;
pub const fmi2Pending: fmi2Status = Status::Pending;

/// The status's C name, for log messages.
pub fn status_name(status: fmi2Status) -> &'static str {
    match status {
        fmi2OK => "fmi2OK",
        fmi2Warning => "fmi2Warning",
        fmi2Discard => "fmi2Discard",
        fmi2Error => "fmi2Error",
        fmi2Fatal => "fmi2Fatal",
        fmi2Pending => "fmi2Pending",
    }
}

/// The host's logger. It is variadic: the FMU always passes `"%s"` as the
/// format and the message as its only argument, so that a `%` inside a
/// message cannot be read as a conversion.
pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// What `fmi2NewDiscreteStates` reports (Model Exchange): the engine's
/// [`EventInfo`](crate::engine::calls::EventInfo), laid out as the standard's struct.
pub type fmi2EventInfo = crate::engine::calls::EventInfo;
