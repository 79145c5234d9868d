//! The work of the Model Exchange functions. As in co-simulation, each
//! turns its raw arguments into safe values (refusing NULL arrays and
//! array lengths that are not the model's), asks the state machine, and
//! runs under `catch_unwind` (`call_with`).
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::prelude::*;

/// A host's array of `n` reals for a function that reads or writes the
/// state vector: `n` must be the model's nx, and the pointer non-NULL if
/// `n > 0`; otherwise the call is refused, logged.
///
/// # Safety
/// A non-NULL `data` must point to `n` writable elements.
unsafe fn state_array<'a>(
    instance: &Instance,
    function: Function,
    data: *mut f64,
    n: usize,
    name: &str,
) -> Result<&'a mut [f64], Status> {
    instance.check_state_count(function, n)?;
    // SAFETY: the caller's contract.
    unsafe { array_mut(data, n) }.ok_or_else(|| null_argument(instance, function, name))
}

/// The body of the four getters of state-sized arrays.
///
/// # Safety
/// A non-NULL `data` must point to `n` writable elements.
unsafe fn get_state_sized(
    c: *mut c_void,
    function: Function,
    data: *mut f64,
    n: usize,
    name: &'static str,
    get: impl FnOnce(&mut Instance, &mut [f64]) -> Status,
) -> Status {
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    let arguments = |status| {
        // SAFETY: after Status::OK, `data` holds `n` values written by the call.
        let shown = if status == Status::OK { unsafe { listed(data, n, number_text::compact) } } else { "-".into() };
        format!("{name} -> {shown}, n = {n}")
    };
    call_with(c, function, arguments, |instance| {
        // SAFETY: the caller's contract on `data`.
        match unsafe { state_array(instance, function, data, n, name) } {
            Ok(out) => get(instance, out),
            Err(status) => status,
        }
    })
}

/// The work of `fmi2EnterEventMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2EnterEventMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn enter_event_mode(c: *mut c_void) -> Status {
    boundary!(c, Function::EnterEventMode, Instance::enter_event_mode)
}

/// The work of `fmi2NewDiscreteStates`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2NewDiscreteStates` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn new_discrete_states(c: *mut c_void, eventInfo: *mut EventInfo) -> Status {
    let function = Function::NewDiscreteStates;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    let arguments = |status| {
        if status != Status::OK {
            return String::new();
        }
        // SAFETY: after Status::OK, `eventInfo` is non-NULL and was written.
        let info = unsafe { *eventInfo };
        format!(
            "eventInfo -> newDiscreteStatesNeeded = {}, nextEventTimeDefined = {}, nextEventTime = {}",
            info.newDiscreteStatesNeeded,
            info.nextEventTimeDefined,
            number_text::compact(info.nextEventTime)
        )
    };
    call_with(c, function, arguments, |instance| {
        if eventInfo.is_null() {
            return null_argument(instance, function, "eventInfo");
        }
        let DiscreteStatesUpdate { next_event_time } = instance.new_discrete_states();
        let info = EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: if next_event_time.is_some() { 1 } else { 0 },
            nextEventTime: next_event_time.unwrap_or(0.0),
        };
        // SAFETY: non-NULL, and the standard makes it a writable EventInfo.
        unsafe { eventInfo.write(info) };
        Status::OK
    })
}

/// The work of `fmi2EnterContinuousTimeMode`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2EnterContinuousTimeMode` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn enter_continuous_time_mode(c: *mut c_void) -> Status {
    boundary!(c, Function::EnterContinuousTimeMode, Instance::enter_continuous_time_mode)
}

/// The work of `fmi2CompletedIntegratorStep`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2CompletedIntegratorStep` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn completed_integrator_step(
    c: *mut c_void,
    noSetFMUStatePriorToCurrentPoint: c_int,
    enterEventMode: *mut c_int,
    terminateSimulation: *mut c_int,
) -> Status {
    let function = Function::CompletedIntegratorStep;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    let arguments = |_| format!("noSetFMUStatePriorToCurrentPoint = {noSetFMUStatePriorToCurrentPoint}");
    call_with(c, function, arguments, |instance| {
        if enterEventMode.is_null() {
            return null_argument(instance, function, "enterEventMode");
        }
        if terminateSimulation.is_null() {
            return null_argument(instance, function, "terminateSimulation");
        }
        // SAFETY: both non-NULL, and the standard makes them writable.
        unsafe {
            enterEventMode.write(0);
            terminateSimulation.write(0);
        }
        Status::OK
    })
}

/// The work of `fmi2SetTime`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetTime` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_time(c: *mut c_void, time: f64) -> Status {
    boundary!(c, Function::SetTime, |_| format!("time = {}", number_text::compact(time)), |instance| instance
        .set_time(time))
}

/// The work of `fmi2SetContinuousStates`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetContinuousStates` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_continuous_states(c: *mut c_void, x: *const f64, nx: usize) -> Status {
    let function = Function::SetContinuousStates;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // SAFETY: the standard makes `x` NULL or nx elements long.
    let arguments = |_| format!("x = {}, nx = {nx}", unsafe { listed(x, nx, number_text::compact) });
    call_with(c, function, arguments, |instance| {
        if let Err(status) = instance.check_state_count(function, nx) {
            return status;
        }
        // SAFETY: the standard makes `x` NULL or nx elements long.
        let Some(x) = (unsafe { array(x, nx) }) else {
            return null_argument(instance, function, "x");
        };
        instance.set_continuous_states(x)
    })
}

/// The work of `fmi2GetContinuousStates`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetContinuousStates` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_continuous_states(c: *mut c_void, x: *mut f64, nx: usize) -> Status {
    let function = Function::GetContinuousStates;
    // SAFETY: the standard makes `x` NULL or nx writable elements.
    unsafe { get_state_sized(c, function, x, nx, "x", |instance, out| instance.get_continuous_states(function, out)) }
}

/// The work of `fmi2GetDerivatives`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetDerivatives` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_derivatives(c: *mut c_void, derivatives: *mut f64, nx: usize) -> Status {
    let function = Function::GetDerivatives;
    // SAFETY: the standard makes `derivatives` NULL or nx writable elements.
    unsafe {
        get_state_sized(c, function, derivatives, nx, "derivatives", |instance, out| {
            instance.get_derivatives(function, out)
        })
    }
}

/// The work of `fmi2GetNominalsOfContinuousStates`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetNominalsOfContinuousStates` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_nominals_of_continuous_states(c: *mut c_void, x_nominal: *mut f64, nx: usize) -> Status {
    let function = Function::GetNominalsOfContinuousStates;
    // SAFETY: the standard makes `x_nominal` NULL or nx writable elements.
    unsafe {
        get_state_sized(c, function, x_nominal, nx, "x_nominal", |instance, out| {
            instance.get_nominals_of_continuous_states(function, out)
        })
    }
}

/// The work of `fmi2GetEventIndicators`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetEventIndicators` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_event_indicators(c: *mut c_void, eventIndicators: *mut f64, ni: usize) -> Status {
    let function = Function::GetEventIndicators;
    let _ = eventIndicators;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    call_with(
        c,
        function,
        |_| format!("ni = {ni}"),
        |instance| match instance.check_event_indicator_count(function, ni) {
            Ok(()) => Status::OK,
            Err(status) => status,
        },
    )
}
