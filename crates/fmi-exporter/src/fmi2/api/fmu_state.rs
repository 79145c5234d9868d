//! The exported FMI 2.0 functions of FMU states and directional
//! derivatives, and the capabilities declared false (refused with a reason).
use super::*;

// ---------------------------------------------------------------------------
// Capabilities declared false in modelDescription.xml: refused with a reason.

pub(super) fn not_provided(c: Component, function: Function, capability: &str) -> fmi2Status {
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

/// `Some(fmi2Error)`, logged, if the model declares no FMU states
/// (`Capabilities::fmu_state`): the six FMU state functions are then not
/// provided.
pub(super) fn without_fmu_states(instance: &Instance, function: Function) -> Option<fmi2Status> {
    (!instance.spec.capabilities.fmu_state).then(|| {
        let flag = instance.standard().fmu_state_flag();
        instance.error(function, &format!("not provided ({flag}=\"false\" in modelDescription.xml)"))
    })
}

pub(super) const NOT_OURS: &str = "is NULL or not an FMU state of this instance (a state belongs to the instance that made it; serialize it to move it to another)";

/// Stores `bytes` in `*FMUstate`: into the state already there if the host
/// passes one back (as the standard allows), else into a new one.
///
/// # Safety
/// `FMUstate` must be valid for reads and writes.
pub(super) unsafe fn store_fmu_state(
    instance: &mut Instance,
    function: Function,
    FMUstate: *mut fmi2FMUstate,
    bytes: Vec<u8>,
) -> fmi2Status {
    // SAFETY: the caller's contract on `FMUstate`.
    match instance.keep_fmu_state(unsafe { *FMUstate }, bytes) {
        Some(handle) => {
            // SAFETY: as above.
            unsafe { *FMUstate = handle };
            fmi2OK
        }
        None => instance.error(function, "*FMUstate is neither NULL nor an FMU state of this instance"),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { get_fmu_state(c, FMUstate) }
}

/// The work of `fmi2GetFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_fmu_state(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    let function = Function::GetFMUstate;
    boundary!(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        let bytes = instance.save();
        // SAFETY: non-NULL, and the standard makes it a writable fmi2FMUstate.
        unsafe { store_fmu_state(instance, function, FMUstate, bytes) }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { set_fmu_state(c, FMUstate) }
}

/// The work of `fmi2SetFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SetFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn set_fmu_state(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { free_fmu_state(c, FMUstate) }
}

/// The work of `fmi2FreeFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2FreeFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn free_fmu_state(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    let function = Function::FreeFMUstate;
    boundary!(c, function, |instance| {
        if let Some(refused) = without_fmu_states(instance, function) {
            return refused;
        }
        if FMUstate.is_null() {
            return null_argument(instance, function, "FMUstate");
        }
        // SAFETY: non-NULL, and the standard makes it a readable and
        // writable fmi2FMUstate.
        let state = unsafe { &mut *FMUstate };
        if state.is_null() {
            return fmi2OK; // nothing to free
        }
        if instance.free_fmu_state(*state) {
            *state = ptr::null_mut();
            fmi2OK
        } else {
            instance.error(function, &format!("*FMUstate {NOT_OURS}"))
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { serialized_fmu_state_size(c, FMUstate, size) }
}

/// The work of `fmi2SerializedFMUstateSize`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SerializedFMUstateSize` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn serialized_fmu_state_size(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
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
                fmi2OK
            }
            None => instance.error(function, &format!("FMUstate {NOT_OURS}")),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { serialize_fmu_state(c, FMUstate, serializedState, size) }
}

/// The work of `fmi2SerializeFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2SerializeFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn serialize_fmu_state(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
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
        fmi2OK
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { deserialize_fmu_state(c, serializedState, size, FMUstate) }
}

/// The work of `fmi2DeSerializeFMUstate`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2DeSerializeFMUstate` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn deserialize_fmu_state(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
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
        // SAFETY: non-NULL, and the standard makes it a writable fmi2FMUstate.
        unsafe { store_fmu_state(instance, function, FMUstate, bytes.to_vec()) }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the host's contract, passed on.
    unsafe { get_directional_derivative(c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown) }
}

/// The work of `fmi2GetDirectionalDerivative`, which FMI 3.0's function of the same meaning runs too.
///
/// # Safety
/// The host's contract for `fmi2GetDirectionalDerivative` (FMI 2.0).
#[inline(always)]
pub(crate) unsafe fn get_directional_derivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let function = Function::GetDirectionalDerivative;
    let arguments = |status| {
        // SAFETY: the standard makes each array NULL or of its stated length.
        let (unknowns, knowns, seeds) = unsafe {
            (
                listed(vUnknown_ref, nUnknown, |v| v.to_string()),
                listed(vKnown_ref, nKnown, |v| v.to_string()),
                listed(dvKnown, nKnown, format_number),
            )
        };
        let derivatives = if status == fmi2OK {
            // SAFETY: as above; on fmi2OK the output array was written.
            unsafe { listed(dvUnknown, nUnknown, format_number) }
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    not_provided(c, Function::SetRealInputDerivatives, "canInterpolateInputs=\"false\"")
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: the host passes NULL or an instance fmi2Instantiate returned.
    let c = unsafe { Component::new(c) };
    not_provided(c, Function::GetRealOutputDerivatives, "maxOutputDerivativeOrder=\"0\"")
}
