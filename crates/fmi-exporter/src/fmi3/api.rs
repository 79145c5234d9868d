//! The exported FMI 3.0 C API (co-simulation and Model Exchange).
//!
//! Each function makes its FMI 3.0 arguments into FMI 2.0 ones and calls the
//! FMI 2.0 function of the same meaning, so an FMI 3.0 instance is an FMI 2.0
//! [`Instance`] with an FMI 3.0 logger:
//! the same argument and range checks, state machine, FMU states
//! (snapshot format and checks), directional derivatives, `catch_unwind`
//! and call trace, with the messages in FMI 3.0's terms
//! ([`crate::fmi3::standard`]). What FMI 3.0 adds is checked here: array sizes
//! (`nValues`, `nSeed`: these FMUs have scalars only), the output pointers
//! of `fmi3DoStep` and `fmi3UpdateDiscreteStates`, the independent
//! variable `time`.
//!
//! The two standards' state machines agree on what these FMUs do: FMI 3.0's
//! Step Mode is FMI 2.0's step complete, Event Mode and Continuous-Time
//! Mode are the same, `fmi3EnterInitializationMode` is
//! `fmi2SetupExperiment` then `fmi2EnterInitializationMode`. After a
//! discarded step (`fmi3Discard`: refused before it ran, or by the model)
//! the instance is as it was and stays in Step Mode, where the host may
//! step again, as FMI 3.0 has it; a step the model completed with results
//! that are not finite is `fmi3Error` instead, and the instance then waits
//! in FMI 2.0's step failed for a restored FMU state or a reset.
//!
//! Refused cleanly (`fmi3Error` and a logged reason, or NULL from the
//! instantiation): Scheduled Execution and clocks, Configuration Mode (no
//! structural parameters), event mode in co-simulation, early return and
//! intermediate update, the types these FMUs do not declare (Float32, the
//! other integers, String, Binary), output derivatives, adjoint
//! derivatives, per-element dependencies.
//!
//! Safety, for every exported function: the host passes arguments as the
//! FMI 3.0 standard states (an instance the instantiation returned, or NULL;
//! arrays of the stated length, or NULL). NULL and foreign instance
//! pointers are refused; a dangling pointer or a too-short array cannot be
//! detected.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use super::standard::FMI3;
use super::types::*;
use super::xml;
use crate::engine::boundary::{Component, Instantiation, TokenCache, array, array_mut, instantiate, registered_token};
use crate::engine::calls;
use crate::engine::calls::EventInfo;
use crate::engine::instance::{Instance, LogCallback, Logger};
use crate::logging::LogCategory;
use std::ffi::{CStr, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

/// The engine's booleans are C ints (non-zero is true).
const FALSE: c_int = 0;
const TRUE: c_int = 1;

mod fmu_state;
mod model_exchange;
mod values;
pub use super::unsupported::*;
pub use fmu_state::*;
pub use model_exchange::*;
pub use values::*;

fn registered_instantiation_token(index: usize) -> &'static str {
    static TOKENS: TokenCache = std::sync::OnceLock::new();
    registered_token(&TOKENS, index, xml::instantiation_token)
}

/// The instance behind `instance`, for the few checks FMI 3.0 adds before
/// the FMI 2.0 function runs; `None` for NULL or a foreign pointer (which
/// the FMI 2.0 function then refuses).
///
/// # Safety
/// `instance` must be NULL or what an instantiation returned (the host's
/// contract for every function).
pub(super) unsafe fn instance_of<'a>(instance: fmi3Instance) -> Option<&'a mut Instance> {
    // SAFETY: the caller's contract.
    unsafe { Component::new(instance) }.instance()
}

/// Refuses `function` with `reason`, logged; `fmi3Error` also for NULL or a
/// foreign pointer (no logger to tell). Nothing has changed.
///
/// # Safety
/// As [`instance_of`].
pub(super) unsafe fn refuse(instance: fmi3Instance, function: &str, reason: &str) -> fmi3Status {
    // SAFETY: the caller's contract.
    if let Some(instance) = unsafe { instance_of(instance) } {
        let _ = catch_unwind(AssertUnwindSafe(|| {
            instance.log(fmi3Error, LogCategory::Error, &format!("{function}: {reason}"));
        }));
    }
    fmi3Error
}

/// A host's string, if not NULL.
///
/// # Safety
/// `p` must be NULL or NUL-terminated.
unsafe fn text(p: fmi3String) -> Option<String> {
    // SAFETY: the caller's contract.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

// ---------------------------------------------------------------------------
// Inquiry, creation and destruction

#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// The instantiation shared by co-simulation and Model Exchange.
///
/// # Safety
/// The strings must be NULL or NUL-terminated.
unsafe fn instantiate_fmi3(
    function: &'static str,
    interface: Result<crate::Interface, String>,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // Without a logger there is no way to report anything.
    let Some(callback) = logMessage else { return ptr::null_mut() };
    // SAFETY: the standard's strings are NULL or NUL-terminated.
    let (name, token) = unsafe { (text(instanceName).unwrap_or_default(), text(instantiationToken)) };
    let arguments = format!(
        "instanceName = \"{name}\", instantiationToken = \"{}\", loggingOn = {loggingOn}",
        token.as_deref().unwrap_or("")
    );
    instantiate(Instantiation {
        standard: &FMI3,
        function,
        name,
        interface,
        token_kind: "instantiation token",
        token,
        token_of: registered_instantiation_token,
        logger: Logger { callback: LogCallback::Plain(callback), environment: instanceEnvironment },
        logging_on: loggingOn,
        arguments,
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = (resourcePath, visible); // no resources, no GUI
    // SAFETY: the standard's strings are NULL or NUL-terminated.
    unsafe {
        instantiate_fmi3(
            "fmi3InstantiateModelExchange",
            Ok(crate::Interface::ModelExchange),
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // No resources, no GUI; the steps never return early, so allowing it
    // changes nothing; intermediate update is not provided, so the callback
    // is never called.
    let _ = (resourcePath, visible, earlyReturnAllowed, requiredIntermediateVariables, intermediateUpdate);
    let interface = if eventModeUsed {
        Err("eventModeUsed = true, but this FMU has no event mode in co-simulation (hasEventMode=\"false\")".into())
    } else if nRequiredIntermediateVariables > 0 {
        Err("intermediate variables are required, but this FMU provides no intermediate update (providesIntermediateUpdate=\"false\")".into())
    } else {
        Ok(crate::Interface::CoSimulation)
    };
    // SAFETY: the standard's strings are NULL or NUL-terminated.
    unsafe {
        instantiate_fmi3(
            "fmi3InstantiateCoSimulation",
            interface,
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
        )
    }
}

/// No clocks, so no Scheduled Execution: NULL, with the reason logged.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = (resourcePath, visible, clockUpdate, lockPreemption, unlockPreemption);
    let refused =
        Err("Scheduled Execution is not provided (the FMU declares no <ScheduledExecution> and no clocks)".into());
    // SAFETY: the standard's strings are NULL or NUL-terminated.
    unsafe {
        instantiate_fmi3(
            "fmi3InstantiateScheduledExecution",
            refused,
            instanceName,
            instantiationToken,
            loggingOn,
            instanceEnvironment,
            logMessage,
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: the host's contract.
    unsafe { calls::free_instance(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: the host's contract; the arrays are the same C types.
    unsafe { calls::set_debug_logging(instance, boolean(loggingOn), nCategories, categories) }
}

fn boolean(value: bool) -> c_int {
    if value { TRUE } else { FALSE }
}

// ---------------------------------------------------------------------------
// Initialization, termination, reset

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    // FMI 2.0's setup of the experiment and entering initialization, in one:
    // the second is only reached if the first accepted the times.
    // SAFETY: the host's contract.
    let status = unsafe {
        calls::setup_experiment(
            instance,
            boolean(toleranceDefined),
            tolerance,
            startTime,
            boolean(stopTimeDefined),
            stopTime,
        )
    };
    if status != fmi3OK {
        return status;
    }
    // SAFETY: the host's contract.
    unsafe { calls::enter_initialization_mode(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::exit_initialization_mode(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::terminate(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::reset(instance) }
}

// ---------------------------------------------------------------------------
// Co-simulation

/// Writes `value` to each output pointer, after checking them all: `Err`
/// (logged) if one is NULL, before anything is written or done.
///
/// # Safety
/// As [`instance_of`]; each pointer NULL or writable.
unsafe fn check_outputs(
    instance: fmi3Instance,
    function: &str,
    outputs: &[(*mut bool, &str)],
) -> Result<(), fmi3Status> {
    match outputs.iter().find(|(p, _)| p.is_null()) {
        // SAFETY: the caller's contract.
        Some((_, name)) => Err(unsafe { refuse(instance, function, &format!("argument {name} is NULL")) }),
        None => Ok(()),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const NAME: &str = "fmi3DoStep";
    // The names of the outputs only for a refusal, off the common path.
    if eventHandlingNeeded.is_null()
        || terminateSimulation.is_null()
        || earlyReturn.is_null()
        || lastSuccessfulTime.is_null()
    {
        let flags = [
            (eventHandlingNeeded, "eventHandlingNeeded"),
            (terminateSimulation, "terminateSimulation"),
            (earlyReturn, "earlyReturn"),
            (lastSuccessfulTime as *mut bool, "lastSuccessfulTime"),
        ];
        // SAFETY: the host's contract.
        if let Err(status) = unsafe { check_outputs(instance, NAME, &flags) } {
            return status;
        }
    }
    // SAFETY: the host's contract.
    let status = unsafe {
        calls::do_step(
            instance,
            currentCommunicationPoint,
            communicationStepSize,
            boolean(noSetFMUStatePriorToCurrentPoint),
        )
    };
    // A refused call (fmi3Error: the state or the arguments, before any
    // step, or a completed step whose results are not finite; fmi3Fatal)
    // writes nothing. After fmi3OK and fmi3Discard: no
    // events in co-simulation, never a request to stop, never early, and
    // lastSuccessfulTime the time reached, which after fmi3Discard is the
    // start of the discarded step (the values there are kept).
    let stepped = matches!(status, Status::OK | Status::Warning | Status::Discard);
    // SAFETY: the host's contract.
    if let Some(me) = unsafe { instance_of(instance) }.filter(|_| stepped) {
        // SAFETY: each pointer checked non-NULL above; the host's contract.
        unsafe {
            eventHandlingNeeded.write(false);
            terminateSimulation.write(false);
            earlyReturn.write(false);
            lastSuccessfulTime.write(me.last_successful_time());
        }
    }
    status
}
