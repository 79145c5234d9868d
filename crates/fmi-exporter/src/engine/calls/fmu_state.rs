//! The work of the FMU state functions and directional derivatives, and
//! the refusal of a capability declared false.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::prelude::*;

// ---------------------------------------------------------------------------
// Capabilities declared false in modelDescription.xml: refused with a reason.

pub(crate) fn not_provided(c: Component, function: Function, capability: &str) -> Status {
    call(c, function, |instance| {
        instance.error(function, &format!("not provided ({capability} in modelDescription.xml)"))
    })
}

// ---------------------------------------------------------------------------
// FMU state: a snapshot is kept in its serialized form (see `snapshot`) by
// the instance that made it (`Instance::keep_fmu_state`). A handle the host
// passes in is looked up among that instance's states before anything is
// read through it, so a foreign pointer, a freed state or another
// instance's state is refused; states the host has not freed are freed
// with the instance.

/// `Some(Status::Error)`, logged, if the model declares no FMU states
/// (`Capabilities::fmu_state`): the six FMU state functions are then not
/// provided.
pub(crate) fn without_fmu_states(instance: &Instance, function: Function) -> Option<Status> {
    (!instance.spec.capabilities.fmu_state).then(|| {
        let flag = instance.standard().fmu_state_flag();
        instance.error(function, &format!("not provided ({flag}=\"false\" in modelDescription.xml)"))
    })
}

pub(crate) const NOT_OURS: &str = "is NULL or not an FMU state of this instance (a state belongs to the instance that made it; serialize it to move it to another)";

/// Stores `bytes` in `*FMUstate`: into the state already there if the host
/// passes one back (as the standard allows), else into a new one.
///
/// # Safety
/// `FMUstate` must be valid for reads and writes.
pub(crate) unsafe fn store_fmu_state(
    instance: &mut Instance,
    function: Function,
    FMUstate: *mut *mut c_void,
    bytes: Vec<u8>,
) -> Status {
    // SAFETY: the caller's contract on `FMUstate`.
    match instance.keep_fmu_state(unsafe { *FMUstate }, bytes) {
        Some(handle) => {
            // SAFETY: as above.
            unsafe { *FMUstate = handle };
            Status::OK
        }
        None => instance.error(function, "*FMUstate is neither NULL nor an FMU state of this instance"),
    }
}

/// The work of `fmi2GetFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_fmu_state(c: *mut c_void, FMUstate: *mut *mut c_void) -> Status {
    let function = Function::GetFMUstate;
    boundary!(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        let bytes = instance.save();
        // SAFETY: non-NULL, and the standard makes it a writable *mut c_void.
        unsafe { store_fmu_state(instance, function, FMUstate, bytes) }
    })
}

/// The work of `fmi2SetFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_fmu_state(c: *mut c_void, FMUstate: *mut c_void) -> Status {
    let function = Function::SetFMUstate;
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    // The handle is looked up among the instance's own states, never read.
    call(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        match instance.fmu_state(FMUstate) {
            Some(state) => {
                let bytes = state.bytes.clone();
                instance.restore(function, &bytes)
            }
            None => instance.error(function, &format!("FMUstate {NOT_OURS}")),
        }
    })
}

/// The work of `fmi2FreeFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2FreeFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn free_fmu_state(c: *mut c_void, FMUstate: *mut *mut c_void) -> Status {
    let function = Function::FreeFMUstate;
    boundary!(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        // SAFETY: non-NULL, and the standard makes it a readable and
        // writable *mut c_void.
        let state = unsafe { &mut *FMUstate };
        if state.is_null() {
            return Status::OK; // nothing to free
        }
        if instance.free_fmu_state(*state) {
            *state = ptr::null_mut();
            Status::OK
        } else {
            instance.error(function, &format!("*FMUstate {NOT_OURS}"))
        }
    })
}

/// The work of `fmi2SerializedFMUstateSize`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SerializedFMUstateSize` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn serialized_fmu_state_size(c: *mut c_void, FMUstate: *mut c_void, size: *mut usize) -> Status {
    let function = Function::SerializedFMUstateSize;
    boundary!(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if size.is_null() {
            return null_argument(instance, function, "size");
        }
        match instance.fmu_state(FMUstate) {
            Some(state) => {
                // SAFETY: non-NULL, and the standard makes it a writable size_t.
                unsafe { size.write(state.bytes.len()) };
                Status::OK
            }
            None => instance.error(function, &format!("FMUstate {NOT_OURS}")),
        }
    })
}

/// The work of `fmi2SerializeFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SerializeFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn serialize_fmu_state(
    c: *mut c_void,
    FMUstate: *mut c_void,
    serializedState: *mut c_char,
    size: usize,
) -> Status {
    let function = Function::SerializeFMUstate;
    boundary!(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        let Some(state) = instance.fmu_state(FMUstate) else {
            return instance.error(function, &format!("FMUstate {NOT_OURS}"));
        };
        let needed = state.bytes.len();
        if size < needed {
            return instance.error(
                function,
                &format!(
                    "size {size} is too small: the FMU state needs {needed} bytes ({})",
                    instance.function_name(Function::SerializedFMUstateSize)
                ),
            );
        }
        // SAFETY: the standard makes `serializedState` NULL or `size`
        // (>= needed) writable bytes.
        let Some(buffer) = (unsafe { array_mut(serializedState as *mut u8, needed) }) else {
            return null_argument(instance, function, "serializedState");
        };
        buffer.copy_from_slice(&state.bytes);
        Status::OK
    })
}

/// The work of `fmi2DeSerializeFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2DeSerializeFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn deserialize_fmu_state(
    c: *mut c_void,
    serializedState: *const c_char,
    size: usize,
    FMUstate: *mut *mut c_void,
) -> Status {
    let function = Function::DeSerializeFMUstate;
    boundary!(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        // SAFETY: the standard makes `serializedState` NULL or `size` bytes.
        let Some(bytes) = (unsafe { array(serializedState as *const u8, size) }) else {
            return null_argument(instance, function, "serializedState");
        };
        // Bytes of another model, another interface version, truncated or
        // corrupted are refused here, before anything is stored.
        if let Err(message) = instance.check_snapshot(bytes) {
            return instance.error(function, &message);
        }
        // SAFETY: non-NULL, and the standard makes it a writable *mut c_void.
        unsafe { store_fmu_state(instance, function, FMUstate, bytes.to_vec()) }
    })
}

/// The work of `fmi2GetDirectionalDerivative`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetDirectionalDerivative` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_directional_derivative(
    c: *mut c_void,
    vUnknown_ref: *const ValueReference,
    nUnknown: usize,
    vKnown_ref: *const ValueReference,
    nKnown: usize,
    dvKnown: *const f64,
    dvUnknown: *mut f64,
) -> Status {
    let function = Function::GetDirectionalDerivative;
    let arguments = |status| {
        // SAFETY: the standard makes each array NULL or of its stated length.
        let (unknowns, knowns, seeds) = unsafe {
            (
                listed(vUnknown_ref, nUnknown, |v| v.to_string()),
                listed(vKnown_ref, nKnown, |v| v.to_string()),
                listed(dvKnown, nKnown, number_text::compact),
            )
        };
        let derivatives = if status == Status::OK {
            // SAFETY: as above; on Status::OK the output array was written.
            unsafe { listed(dvUnknown, nUnknown, number_text::compact) }
        } else {
            "-".into()
        };
        format!(
            "vUnknown_ref = {unknowns}, nUnknown = {nUnknown}, vKnown_ref = {knowns}, nKnown = {nKnown}, \
             dvKnown = {seeds} -> dvUnknown = {derivatives}"
        )
    };
    boundary!(c, function, arguments, |instance| {
        if !instance.spec.capabilities.directional_derivative {
            let flag = instance.standard().directional_derivatives_flag();
            return instance.error(function, &format!("not provided ({flag}=\"false\" in modelDescription.xml)"));
        }
        // SAFETY: the standard makes each array NULL or of its stated length.
        let (unknowns, knowns, seeds, out) = unsafe {
            (
                array(vUnknown_ref, nUnknown),
                array(vKnown_ref, nKnown),
                array(dvKnown, nKnown),
                array_mut(dvUnknown, nUnknown),
            )
        };
        let Some(unknowns) = unknowns else { return null_argument(instance, function, "vUnknown_ref") };
        let Some(knowns) = knowns else { return null_argument(instance, function, "vKnown_ref") };
        let Some(seeds) = seeds else { return null_argument(instance, function, "dvKnown") };
        let Some(out) = out else { return null_argument(instance, function, "dvUnknown") };
        instance.directional_derivative(function, unknowns, knowns, seeds, out)
    })
}
