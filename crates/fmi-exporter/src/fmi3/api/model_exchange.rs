//! The exported FMI 3.0 Model Exchange functions.

use super::*;

// ---------------------------------------------------------------------------
// Model Exchange

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::enter_event_mode(instance) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { calls::enter_continuous_time_mode(instance) }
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
    let status = unsafe { crate::engine::calls::new_discrete_states(instance, &mut info) };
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
        crate::engine::calls::completed_integrator_step(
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
    unsafe { crate::engine::calls::set_time(instance, time) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::calls::set_continuous_states(instance, continuousStates, nContinuousStates) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::calls::get_derivatives(instance, derivatives, nContinuousStates) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::calls::get_event_indicators(instance, eventIndicators, nEventIndicators) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::calls::get_continuous_states(instance, continuousStates, nContinuousStates) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the host's contract.
    unsafe { crate::engine::calls::get_nominals_of_continuous_states(instance, nominals, nContinuousStates) }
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
