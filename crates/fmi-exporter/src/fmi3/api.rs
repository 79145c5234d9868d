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
use crate::engine::instance::{Instance, LogCallback, Logger};
use crate::engine::work;
use crate::engine::work::EventInfo;
use crate::logging::LogCategory;
use std::ffi::{CStr, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

/// The engine's booleans are C ints (non-zero is true).
const FALSE: c_int = 0;
const TRUE: c_int = 1;

pub use super::unsupported::*;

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
    unsafe { work::free_instance(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: the host's contract; the arrays are the same C types.
    unsafe { work::set_debug_logging(instance, boolean(loggingOn), nCategories, categories) }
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
        work::setup_experiment(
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
    unsafe { work::enter_initialization_mode(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::exit_initialization_mode(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::terminate(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::reset(instance) }
}

// ---------------------------------------------------------------------------
// Getting and setting values

/// Whether `nValues` matches `nvr` (every variable is a scalar), refusing
/// the call if not.
///
/// # Safety
/// As [`instance_of`].
unsafe fn scalars(instance: fmi3Instance, function: &str, nvr: usize, nValues: usize) -> bool {
    nvr == nValues || {
        let reason = format!("nValues = {nValues} differs from nValueReferences = {nvr}: every variable is a scalar");
        // SAFETY: the caller's contract.
        unsafe { refuse(instance, function, &reason) };
        false
    }
}

/// The value references of `vr` as a slice, if it is one.
///
/// # Safety
/// `vr` must be NULL or hold `nvr` elements.
unsafe fn references<'a>(vr: *const fmi3ValueReference, nvr: usize) -> Option<&'a [fmi3ValueReference]> {
    // SAFETY: the caller's contract.
    unsafe { array(vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const NAME: &str = "fmi3GetFloat64";
    // The common case first, as fmi2GetReal's: all checks passed (a `time`
    // among the references is no variable of the store and fails them).
    if nValueReferences == nValues
        // SAFETY: the host's contract on the instance and on both arrays.
        && unsafe { work::real_read_fast_path(instance, valueReferences, nValueReferences, values) }
    {
        return fmi3OK;
    }
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, NAME, nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract on the instance and on both arrays.
    let (me, vrs, out) =
        unsafe { (instance_of(instance), references(valueReferences, nValueReferences), array_mut(values, nValues)) };
    // The independent variable `time`, which the value store does not hold:
    // the others are read by fmi2GetReal (checked before anything is
    // written), then time is filled in.
    if let (Some(me), Some(vrs), Some(out)) = (me, vrs, out) {
        let time = xml::time_value_reference(me.spec);
        if vrs.contains(&time) {
            let now = me.time();
            let others: Vec<fmi3ValueReference> = vrs.iter().copied().filter(|&v| v != time).collect();
            let mut read = vec![0.0; others.len()];
            // SAFETY: both arrays are ours and `others.len()` long.
            let status = unsafe { work::get_real(instance, others.as_ptr(), others.len(), read.as_mut_ptr()) };
            if status == fmi3OK {
                let mut read = read.into_iter();
                for (slot, &v) in out.iter_mut().zip(vrs) {
                    *slot = if v == time { now } else { read.next().unwrap_or(now) };
                }
            }
            return status;
        }
    }
    // SAFETY: the host's contract; nValues == nValueReferences.
    unsafe { work::real_read_full_path(instance, valueReferences, nValueReferences, values) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const NAME: &str = "fmi3SetFloat64";
    // The common case first, as fmi2SetReal's: all checks passed (a `time`
    // among the references is no variable of the store and fails them,
    // changing nothing).
    if nValueReferences == nValues
        // SAFETY: the host's contract on the instance and on both arrays.
        && unsafe { work::real_write_fast_path(instance, valueReferences, nValueReferences, values) }
    {
        return fmi3OK;
    }
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, NAME, nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract on the instance and on `valueReferences`.
    if let (Some(me), Some(vrs)) = unsafe { (instance_of(instance), references(valueReferences, nValueReferences)) }
        && vrs.contains(&xml::time_value_reference(me.spec))
    {
        let reason = "time is the independent variable: the host sets it through fmi3DoStep or fmi3SetTime";
        // SAFETY: the host's contract.
        return unsafe { refuse(instance, NAME, reason) };
    }
    // SAFETY: the host's contract; nValues == nValueReferences.
    unsafe { work::real_write_full_path(instance, valueReferences, nValueReferences, values) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3GetInt32", nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract; fmi3Int32 is fmi2Integer.
    unsafe { work::get_integer(instance, valueReferences, nValueReferences, values) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3SetInt32", nValueReferences, nValues) } {
        return fmi3Error;
    }
    // SAFETY: the host's contract; fmi3Int32 is fmi2Integer.
    unsafe { work::set_integer(instance, valueReferences, nValueReferences, values) }
}

/// fmi3Boolean is a one-byte C bool, fmi2Boolean an int: the values go
/// through a copy.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3GetBoolean", nValueReferences, nValues) } {
        return fmi3Error;
    }
    let mut read = vec![FALSE; nValues];
    // A NULL `values` stays NULL, for fmi2GetBoolean to refuse.
    let target = if values.is_null() && nValues > 0 { ptr::null_mut() } else { read.as_mut_ptr() };
    // SAFETY: the host's contract on `valueReferences`; `target` is ours.
    let status = unsafe { work::get_boolean(instance, valueReferences, nValueReferences, target) };
    if status == fmi3OK
        // SAFETY: the host's contract on `values`.
        && let Some(out) = unsafe { array_mut(values, nValues) }
    {
        for (slot, value) in out.iter_mut().zip(read) {
            *slot = value != FALSE;
        }
    }
    status
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    if !unsafe { scalars(instance, "fmi3SetBoolean", nValueReferences, nValues) } {
        return fmi3Error;
    }
    // Read as bytes: any non-zero byte is true.
    // SAFETY: the host's contract on `values` (one byte each).
    let copied: Option<Vec<c_int>> =
        unsafe { array(values as *const u8, nValues) }.map(|bytes| bytes.iter().map(|&b| boolean(b != 0)).collect());
    let source = copied.as_ref().map_or(ptr::null(), |v| v.as_ptr());
    // SAFETY: the host's contract on `valueReferences`; `source` is ours or NULL.
    unsafe { work::set_boolean(instance, valueReferences, nValueReferences, source) }
}

// Functions of features these FMUs do not provide, each refused with its
// reason whatever the arguments (written out for cbindgen, as above).

// ---------------------------------------------------------------------------
// FMU state: FMI 2.0's functions with FMI 3.0's names (same snapshot format
// and checks; an FMI 2.0 snapshot names the GUID, an FMI 3.0 one the
// instantiation token, so neither restores into the other).

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::get_fmu_state(instance, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::set_fmu_state(instance, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::free_fmu_state(instance, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::serialized_fmu_state_size(instance, FMUState, size) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the host's contract; bytes either way.
    unsafe { work::serialize_fmu_state(instance, FMUState, serializedState as *mut c_char, size) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the host's contract; bytes either way.
    unsafe { work::deserialize_fmu_state(instance, serializedState as *const c_char, size, FMUState) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    const NAME: &str = "fmi3GetDirectionalDerivative";
    if nSeed != nKnowns || nSensitivity != nUnknowns {
        let reason = format!(
            "nSeed = {nSeed} and nSensitivity = {nSensitivity} must equal nKnowns = {nKnowns} and nUnknowns = {nUnknowns}: every variable is a scalar"
        );
        // SAFETY: the host's contract.
        return unsafe { refuse(instance, NAME, &reason) };
    }
    // SAFETY: the host's contract.
    unsafe { work::get_directional_derivative(instance, unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity) }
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
        work::do_step(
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

// ---------------------------------------------------------------------------
// Model Exchange

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::enter_event_mode(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { work::enter_continuous_time_mode(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    const NAME: &str = "fmi3UpdateDiscreteStates";
    let flags = [
        (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
        (terminateSimulation, "terminateSimulation"),
        (nominalsOfContinuousStatesChanged, "nominalsOfContinuousStatesChanged"),
        (valuesOfContinuousStatesChanged, "valuesOfContinuousStatesChanged"),
        (nextEventTimeDefined, "nextEventTimeDefined"),
        (nextEventTime as *mut bool, "nextEventTime"),
    ];
    // SAFETY: the host's contract.
    if let Err(status) = unsafe { check_outputs(instance, NAME, &flags) } {
        return status;
    }
    let mut info = EventInfo {
        newDiscreteStatesNeeded: FALSE,
        terminateSimulation: FALSE,
        nominalsOfContinuousStatesChanged: FALSE,
        valuesOfContinuousStatesChanged: FALSE,
        nextEventTimeDefined: FALSE,
        nextEventTime: 0.0,
    };
    // SAFETY: the host's contract; `info` is ours.
    let status = unsafe { crate::engine::work::new_discrete_states(instance, &mut info) };
    if status == fmi3OK {
        // SAFETY: each pointer checked non-NULL above; the host's contract.
        unsafe {
            discreteStatesNeedUpdate.write(info.newDiscreteStatesNeeded != FALSE);
            terminateSimulation.write(info.terminateSimulation != FALSE);
            nominalsOfContinuousStatesChanged.write(info.nominalsOfContinuousStatesChanged != FALSE);
            valuesOfContinuousStatesChanged.write(info.valuesOfContinuousStatesChanged != FALSE);
            nextEventTimeDefined.write(info.nextEventTimeDefined != FALSE);
            nextEventTime.write(info.nextEventTime);
        }
    }
    status
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    let (mut enter, mut terminate) = (FALSE, FALSE);
    // NULL outputs stay NULL, for fmi2CompletedIntegratorStep to refuse.
    let enter_ptr = if enterEventMode.is_null() { ptr::null_mut() } else { &mut enter as *mut c_int };
    let terminate_ptr = if terminateSimulation.is_null() { ptr::null_mut() } else { &mut terminate as *mut c_int };
    // SAFETY: the host's contract; the output pointers are ours or NULL.
    let status = unsafe {
        crate::engine::work::completed_integrator_step(
            instance,
            boolean(noSetFMUStatePriorToCurrentPoint),
            enter_ptr,
            terminate_ptr,
        )
    };
    if status == fmi3OK {
        // SAFETY: non-NULL (else the call was refused); the host's contract.
        unsafe {
            enterEventMode.write(enter != FALSE);
            terminateSimulation.write(terminate != FALSE);
        }
    }
    status
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::work::set_time(instance, time) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::work::set_continuous_states(instance, continuousStates, nContinuousStates) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::work::get_derivatives(instance, derivatives, nContinuousStates) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::work::get_event_indicators(instance, eventIndicators, nEventIndicators) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::work::get_continuous_states(instance, continuousStates, nContinuousStates) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::work::get_nominals_of_continuous_states(instance, nominals, nContinuousStates) }
}

/// The answer of the two counts, which FMI 3.0 allows in every state but
/// fatal (they follow from the declaration).
///
/// # Safety
/// As [`instance_of`]; `out` NULL or writable.
unsafe fn count(
    instance: fmi3Instance,
    function: &str,
    out: *mut usize,
    count: impl Fn(&Instance) -> usize,
) -> fmi3Status {
    // SAFETY: the caller's contract.
    let Some(me) = (unsafe { instance_of(instance) }) else { return fmi3Error };
    if out.is_null() {
        // SAFETY: the caller's contract.
        return unsafe { refuse(instance, function, "argument is NULL") };
    }
    // SAFETY: non-NULL, and the caller's contract.
    unsafe { out.write(count(me)) };
    fmi3OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { count(instance, "fmi3GetNumberOfContinuousStates", nContinuousStates, Instance::continuous_state_count) }
}

/// The events are time events: no event indicators.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { count(instance, "fmi3GetNumberOfEventIndicators", nEventIndicators, |_| 0) }
}
