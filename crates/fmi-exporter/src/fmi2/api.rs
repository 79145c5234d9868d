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
pub(crate) use crate::engine::boundary::{
    Component, Instantiation, TokenCache, array, array_mut, call, call_with, instantiate, listed, null_argument,
    registered_token,
};
use crate::engine::instance::{BooleanValue, HostValue, Instance, IntegerValue, LogCallback, Logger, RealValue};
use crate::engine::state::Function;
use crate::variables::format_number;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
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

/// The work of `fmi2FreeInstance`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2FreeInstance` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn free_instance(c: fmi2Component) {
    let raw = c;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    let mut allowed = false;
    call(c, Function::FreeInstance, |_| {
        allowed = true;
        fmi2OK
    });
    if allowed {
        // SAFETY: `call` found a live instance at `raw`, made by Box::into_raw
        // in fmi2Instantiate and freed only here.
        let mut instance = unsafe { Box::from_raw(raw as *mut Instance) };
        instance.magic = 0;
        let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
    }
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

/// The work of `fmi2SetDebugLogging`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetDebugLogging` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_debug_logging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let arguments = |_| {
        let show = |p: fmi2String| {
            // SAFETY: a non-NULL category is a NUL-terminated string (FMI 2.0).
            if p.is_null() { "NULL".into() } else { format!("\"{}\"", unsafe { CStr::from_ptr(p) }.to_string_lossy()) }
        };
        // SAFETY: the standard makes `categories` NULL or nCategories strings.
        let names = unsafe { listed(categories, nCategories, show) };
        format!("loggingOn = {loggingOn}, nCategories = {nCategories}, categories = {names}")
    };
    boundary!(c, Function::SetDebugLogging, arguments, |instance| {
        // SAFETY: the standard makes `categories` NULL or nCategories strings.
        let Some(categories) = (unsafe { array(categories, nCategories) }) else {
            return null_argument(instance, Function::SetDebugLogging, "categories");
        };
        let mut names = Vec::with_capacity(categories.len());
        for &category in categories {
            if category.is_null() {
                return null_argument(instance, Function::SetDebugLogging, "categories[i]");
            }
            // SAFETY: a non-NULL category is a NUL-terminated string (FMI 2.0).
            names.push(unsafe { CStr::from_ptr(category) }.to_string_lossy().into_owned());
        }
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        instance.set_debug_logging(loggingOn != fmi2False, &names)
    })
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

/// The work of `fmi2SetupExperiment`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetupExperiment` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn setup_experiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // The tolerance goes to the model (Model::setup_experiment); a defined
    // stop time is enforced by fmi2DoStep.
    let defined_tolerance = (toleranceDefined != fmi2False).then_some(tolerance);
    let stop_time = (stopTimeDefined != fmi2False).then_some(stopTime);
    let arguments = |_| {
        format!(
            "toleranceDefined = {toleranceDefined}, tolerance = {}, startTime = {}, stopTimeDefined = {stopTimeDefined}, stopTime = {}",
            format_number(tolerance),
            format_number(startTime),
            format_number(stopTime)
        )
    };
    boundary!(c, Function::SetupExperiment, arguments, |instance| {
        instance.setup_experiment(defined_tolerance, startTime, stop_time)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { enter_initialization_mode(c) }
}

/// The work of `fmi2EnterInitializationMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2EnterInitializationMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn enter_initialization_mode(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::EnterInitializationMode, Instance::enter_initialization_mode)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { exit_initialization_mode(c) }
}

/// The work of `fmi2ExitInitializationMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2ExitInitializationMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn exit_initialization_mode(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::ExitInitializationMode, Instance::exit_initialization_mode)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { terminate(c) }
}

/// The work of `fmi2Terminate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2Terminate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn terminate(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::Terminate, Instance::terminate)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { reset(c) }
}

/// The work of `fmi2Reset`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2Reset` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn reset(c: fmi2Component) -> fmi2Status {
    boundary!(c, Function::Reset, Instance::reset)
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

/// The work of `fmi2DoStep`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2DoStep` (FMI 2.0).
#[inline(always)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub(crate) unsafe fn do_step(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    #[cfg(feature = "unchecked-floor")]
    // SAFETY: the benchmark's host only (see the module).
    return unsafe {
        crate::engine::instance::unchecked_floor::do_step(c, currentCommunicationPoint, communicationStepSize)
    };
    let _ = noSetFMUStatePriorToCurrentPoint;
    let arguments = move |_| {
        format!(
            "currentCommunicationPoint = {}, communicationStepSize = {}, noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}",
            format_number(currentCommunicationPoint),
            format_number(communicationStepSize)
        )
    };
    boundary!(c, Function::DoStep, arguments, |instance| {
        instance.do_step(currentCommunicationPoint, communicationStepSize)
    })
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
