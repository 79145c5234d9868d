//! The floor of the step path, for measuring only (feature
//! `unchecked-floor`, which no FMU is built with): `fmi2GetReal`,
//! `fmi2SetReal` and `fmi2DoStep` reduced to what no FMI layer can do
//! without, copying values between the host's arrays and the store and
//! calling the model, with none of the checks (instance, state machine,
//! value references, types, ranges, finiteness, time) and no unwinding
//! guard. `scripts/bench` runs the C host's closed loop on a library built
//! with it beside the real one: what the real one costs above it is the
//! price of the checks, and what the floor costs above plain C is the price
//! of the model split into FMUs, which no check can remove.
//!
//! Undefined behaviour for any host that is not the benchmark's: a NULL
//! pointer, an unknown value reference or a wrong call order is not caught.

use super::Instance;
use crate::ValueReference;
use crate::engine::Status;
use std::ffi::c_void;

/// # Safety
/// `c` is a live co-simulation instance, `vr` and `value` hold `nvr`
/// elements, every value reference names a Real variable.
pub unsafe fn get_real(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *mut f64) -> Status {
    // SAFETY: the caller's contract.
    let (instance, vrs, out) = unsafe {
        (&mut *(c as *mut Instance), std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts_mut(value, nvr))
    };
    if instance.outputs_stale {
        instance.model.get().update_outputs(&mut instance.values, instance.time);
        instance.outputs_stale = false;
    }
    let values = instance.values.as_slice();
    for (slot, &vr) in out.iter_mut().zip(vrs) {
        // SAFETY: the caller's contract on the value references.
        *slot = unsafe { *values.get_unchecked(vr as usize) };
    }
    Status::OK
}

/// # Safety
/// As [`get_real`], and every value reference names an input.
pub unsafe fn set_real(c: *mut c_void, vr: *const ValueReference, nvr: usize, value: *const f64) -> Status {
    // SAFETY: the caller's contract.
    let (instance, vrs, incoming) = unsafe {
        (&mut *(c as *mut Instance), std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts(value, nvr))
    };
    let values = instance.values.as_mut_slice();
    for (&vr, &value) in vrs.iter().zip(incoming) {
        // SAFETY: the caller's contract on the value references.
        unsafe { *values.get_unchecked_mut(vr as usize) = value };
    }
    instance.model.inputs_set = true;
    if instance.inputs_feed_through {
        instance.outputs_stale = true;
    }
    Status::OK
}

/// # Safety
/// `c` is a live co-simulation instance after initialization.
pub unsafe fn do_step(c: *mut c_void, current_communication_point: f64, step: f64) -> Status {
    // SAFETY: the caller's contract.
    let instance = unsafe { &mut *(c as *mut Instance) };
    if instance.outputs_stale {
        instance.model.get().update_outputs(&mut instance.values, instance.time);
    }
    let outcome = instance.model.get().do_step(&mut instance.values, current_communication_point, step);
    instance.time = current_communication_point + step;
    instance.outputs_stale = !instance.outputs_current_after_step;
    if outcome.is_ok() { Status::OK } else { Status::Discard }
}
