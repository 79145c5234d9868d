//! The work of the lifecycle functions and the step: instantiation is
//! `super::super::boundary::instantiate`; freeing, logging, setting up,
//! initializing, terminating, resetting and stepping here.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::prelude::*;

/// The work of `fmi2FreeInstance`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2FreeInstance` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn free_instance(c: *mut c_void) {
    let raw = c;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    let mut allowed = false;
    call(c, Function::FreeInstance, |_| {
        allowed = true;
        Status::OK
    });
    if allowed {
        // SAFETY: `call` found a live instance at `raw`, made by Box::into_raw
        // in fmi2Instantiate and freed only here.
        let mut instance = unsafe { Box::from_raw(raw as *mut Instance) };
        instance.magic = 0;
        let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
    }
}

/// The work of `fmi2SetDebugLogging`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetDebugLogging` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_debug_logging(
    c: *mut c_void,
    loggingOn: c_int,
    nCategories: usize,
    categories: *const *const c_char,
) -> Status {
    let arguments = |_| {
        let show = |p: *const c_char| {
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
        instance.set_debug_logging(loggingOn != 0, &names)
    })
}

/// The work of `fmi2SetupExperiment`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetupExperiment` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn setup_experiment(
    c: *mut c_void,
    toleranceDefined: c_int,
    tolerance: f64,
    startTime: f64,
    stopTimeDefined: c_int,
    stopTime: f64,
) -> Status {
    // The tolerance goes to the model (Model::setup_experiment); a defined
    // stop time is enforced by fmi2DoStep.
    let defined_tolerance = (toleranceDefined != 0).then_some(tolerance);
    let stop_time = (stopTimeDefined != 0).then_some(stopTime);
    let arguments = |_| {
        format!(
            "toleranceDefined = {toleranceDefined}, tolerance = {}, startTime = {}, stopTimeDefined = {stopTimeDefined}, stopTime = {}",
            number_text::compact(tolerance),
            number_text::compact(startTime),
            number_text::compact(stopTime)
        )
    };
    boundary!(c, Function::SetupExperiment, arguments, |instance| {
        instance.setup_experiment(defined_tolerance, startTime, stop_time)
    })
}

/// The work of `fmi2EnterInitializationMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2EnterInitializationMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn enter_initialization_mode(c: *mut c_void) -> Status {
    boundary!(c, Function::EnterInitializationMode, Instance::enter_initialization_mode)
}

/// The work of `fmi2ExitInitializationMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2ExitInitializationMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn exit_initialization_mode(c: *mut c_void) -> Status {
    boundary!(c, Function::ExitInitializationMode, Instance::exit_initialization_mode)
}

/// The work of `fmi2Terminate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2Terminate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn terminate(c: *mut c_void) -> Status {
    boundary!(c, Function::Terminate, Instance::terminate)
}

/// The work of `fmi2Reset`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2Reset` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn reset(c: *mut c_void) -> Status {
    boundary!(c, Function::Reset, Instance::reset)
}

/// The work of `fmi2DoStep`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2DoStep` (FMI 2.0).
#[inline(always)]
#[cfg_attr(feature = "unchecked-floor", allow(unreachable_code, unused_variables))]
pub(crate) unsafe fn do_step(
    c: *mut c_void,
    currentCommunicationPoint: f64,
    communicationStepSize: f64,
    noSetFMUStatePriorToCurrentPoint: c_int,
) -> Status {
    #[cfg(feature = "unchecked-floor")]
    // SAFETY: the benchmark's host only (see the module).
    return unsafe {
        crate::engine::instance::unchecked_floor::do_step(c, currentCommunicationPoint, communicationStepSize)
    };
    let _ = noSetFMUStatePriorToCurrentPoint;
    let arguments = move |_| {
        format!(
            "currentCommunicationPoint = {}, communicationStepSize = {}, noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}",
            number_text::compact(currentCommunicationPoint),
            number_text::compact(communicationStepSize)
        )
    };
    boundary!(c, Function::DoStep, arguments, |instance| {
        instance.do_step(currentCommunicationPoint, communicationStepSize)
    })
}
