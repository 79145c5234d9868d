//! The exported FMI 2.0 Model Exchange functions (FMI 2.0.4, section 3.2).
//! As in co-simulation, each turns its raw arguments into safe values
//! (refusing NULL arrays and array lengths that are not the model's),
//! asks the state machine, and runs under `catch_unwind` (`call_with`).

use super::*;

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { enter_event_mode(c) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { new_discrete_states(c, eventInfo) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { enter_continuous_time_mode(c) }
}

/// The models have no step events and never ask to end the simulation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { completed_integrator_step(c, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { set_time(c, time) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { set_continuous_states(c, x, nx) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { get_continuous_states(c, x, nx) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { get_derivatives(c, derivatives, nx) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { get_nominals_of_continuous_states(c, x_nominal, nx) }
}

/// The models declare no event indicators, so only ni = 0 is accepted
/// (with any pointer, since nothing is written).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { get_event_indicators(c, eventIndicators, ni) }
}
