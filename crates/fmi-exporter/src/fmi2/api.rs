//! The exported FMI 2.0 C API: the common and co-simulation functions here,
//! those of Model Exchange in `model_exchange`.
//!
//! Each function turns its raw arguments into safe values (refusing NULL
//! pointers and foreign instance pointers), asks the state machine whether
//! the call is allowed, and runs the body under `catch_unwind`, so that no
//! panic ever crosses into the host: a panic is logged and answered with
//! `fmi2Fatal`. Which model an instance runs is chosen by the GUID that the
//! host passes to `fmi2Instantiate`, from `crate::engine::registry::models()` (the models `export_models!` names).
//!
//! Safety, for every exported function: the host passes arguments as the
//! FMI 2.0 standard states (an instance pointer that `fmi2Instantiate`
//! returned, or NULL; arrays of the stated length, or NULL). NULL and
//! foreign instance pointers are detected and refused; a dangling pointer
//! or a too-short array cannot be detected.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::standard::FMI2;
use super::types::*;
use super::xml;
use crate::boundary;
use crate::engine::boundary::{
    Component, Instantiation, TokenCache, call_with, instantiate, null_argument, registered_token,
};
pub(crate) use crate::engine::calls::*;
use crate::engine::instance::{Instance, LogCallback, Logger};
use crate::engine::state::Function;
use std::ffi::{CStr, c_char};
use std::ptr;

mod fmu_state;
mod model_exchange;
mod values;
pub use fmu_state::*;
pub use model_exchange::*;
pub use values::*;

fn registered_guid(index: usize) -> &'static str {
    static GUIDS: TokenCache = std::sync::OnceLock::new();
    registered_token(&GUIDS, index, xml::guid)
}

// ---------------------------------------------------------------------------
// Inquiry, creation and destruction

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = (fmuResourceLocation, visible); // no resources, no GUI
    // Without callbacks or a logger there is no way to report anything, so
    // the instance is refused.
    // SAFETY: the standard makes `functions` NULL or a valid callback struct.
    let Some(functions) = (unsafe { functions.as_ref() }) else { return ptr::null_mut() };
    let Some(callback) = functions.logger else { return ptr::null_mut() };
    let text = |p: fmi2String| {
        // SAFETY: the standard's strings are NUL-terminated (here: non-NULL).
        (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    };
    let name = text(instanceName).unwrap_or_default();
    let token = text(fmuGUID);
    let interface = if fmuType == fmi2CoSimulation {
        Ok(crate::Interface::CoSimulation)
    } else if fmuType == fmi2ModelExchange {
        Ok(crate::Interface::ModelExchange)
    } else {
        Err(format!("fmuType {fmuType} is unknown: fmi2ModelExchange = 0 or fmi2CoSimulation = 1"))
    };
    let arguments = format!(
        "instanceName = \"{name}\", fmuType = {fmuType}, fmuGUID = \"{}\", loggingOn = {loggingOn}",
        token.as_deref().unwrap_or("")
    );
    instantiate(Instantiation {
        standard: &FMI2,
        function: "fmi2Instantiate",
        name,
        interface,
        token_kind: "GUID",
        token,
        token_of: registered_guid,
        logger: Logger { callback: LogCallback::Formatted(callback), environment: functions.componentEnvironment },
        logging_on: loggingOn != fmi2False,
        arguments,
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: the host's contract, passed on.
    unsafe { free_instance(c) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { set_debug_logging(c, loggingOn, nCategories, categories) }
}

// ---------------------------------------------------------------------------
// Initialization, termination, reset

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { setup_experiment(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { enter_initialization_mode(c) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { exit_initialization_mode(c) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { terminate(c) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { reset(c) }
}

// ---------------------------------------------------------------------------
// Stepping and status

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { do_step(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint) }
}

/// Steps are synchronous, so no step is ever in progress to cancel; the
/// state machine refuses the call in every state this FMU can be in.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::CancelStep, |instance| instance
        .error(Function::CancelStep, "no asynchronous step to cancel"))
}

/// Shared body of the status queries: checks the output pointer and answers
/// with `answer`, or `fmi2Discard` when the status kind is not available.
///
/// # Safety
/// `value` must be NULL or writable for one `T` (FMI 2.0).
unsafe fn status_query<T>(
    c: Component,
    function: Function,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    call_with(
        c,
        function,
        |_| format!("s = {kind}"),
        |instance| {
            if value.is_null() {
                return null_argument(instance, function, "value");
            }
            match answer(instance, kind) {
                Some(result) => {
                    // SAFETY: non-NULL, and the caller's contract on `value`.
                    unsafe { value.write(result) };
                    fmi2OK
                }
                None => {
                    instance.log(
                        fmi2Discard,
                        crate::logging::LogCategory::Discard,
                        &format!(
                            "{}: status kind {kind} is not available (steps are synchronous)",
                            instance.function_name(function)
                        ),
                    );
                    fmi2Discard
                }
            }
        },
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe { status_query(c, Function::GetStatus, s, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe {
        status_query(c, Function::GetRealStatus, s, value, |instance, kind| {
            (kind == fmi2LastSuccessfulTime).then(|| instance.last_successful_time())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe { status_query(c, Function::GetIntegerStatus, s, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // The model never asks to end the simulation.
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe {
        status_query(c, Function::GetBooleanStatus, s, value, |_, kind| (kind == fmi2Terminated).then_some(fmi2False))
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `value` NULL or writable.
    unsafe { status_query(c, Function::GetStringStatus, s, value, |_, _| None) }
}
